//! A small indented XML writer: elements, leaves with escaped text, numbers in Rust's
//! shortest round-trip form. Written by hand rather than with an XML crate: the export only
//! writes, its layout is fixed (the same bytes for the same model), and escaping text is the
//! one thing a writer must get right.

/// Escape `&`, `<`, `>`, `"` and `'` for text and attribute values.
pub(crate) fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Numbers separated by spaces (OpenSim's vector text), each in round-trip form.
pub(crate) fn numbers(xs: &[f64]) -> String {
    xs.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(" ")
}

/// The document being written.
pub(crate) struct XmlWriter {
    out: String,
    open: Vec<String>,
}

impl XmlWriter {
    /// A document with the XML declaration.
    pub(crate) fn new() -> Self {
        Self {
            out: "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n".into(),
            open: Vec::new(),
        }
    }

    fn indent(&mut self) {
        for _ in 0..self.open.len() {
            self.out.push('\t');
        }
    }

    /// Open `<tag name="...">` (no name attribute if `name` is `None`).
    pub(crate) fn open(&mut self, tag: &str, name: Option<&str>) {
        self.indent();
        match name {
            Some(n) => self.out.push_str(&format!("<{tag} name=\"{}\">\n", escape(n))),
            None => self.out.push_str(&format!("<{tag}>\n")),
        }
        self.open.push(tag.into());
    }

    /// Open an element with arbitrary attributes.
    pub(crate) fn open_attrs(&mut self, tag: &str, attrs: &[(&str, &str)]) {
        self.indent();
        self.out.push('<');
        self.out.push_str(tag);
        for (k, v) in attrs {
            self.out.push_str(&format!(" {k}=\"{}\"", escape(v)));
        }
        self.out.push_str(">\n");
        self.open.push(tag.into());
    }

    /// Close the innermost open element.
    pub(crate) fn close(&mut self) {
        let tag = self.open.pop().expect("an element is open");
        self.indent();
        self.out.push_str(&format!("</{tag}>\n"));
    }

    /// `<tag>text</tag>` with the text escaped.
    pub(crate) fn leaf(&mut self, tag: &str, text: &str) {
        self.indent();
        self.out.push_str(&format!("<{tag}>{}</{tag}>\n", escape(text)));
    }

    /// `<tag>x y z</tag>`.
    pub(crate) fn leaf_numbers(&mut self, tag: &str, xs: &[f64]) {
        self.leaf(tag, &numbers(xs));
    }

    /// The finished document.
    pub(crate) fn finish(self) -> String {
        assert!(self.open.is_empty(), "every element closed");
        self.out
    }
}
