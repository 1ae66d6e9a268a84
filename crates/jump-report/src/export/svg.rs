//! The small SVG element writer shared by the line plots ([`super::svg_plot`]) and the
//! filmstrip ([`super::filmstrip`]): elements with escaped attribute values and text, pixel
//! numbers that can never be `NaN`, and the document frame. It knows nothing about layout;
//! the exporters compute where things go first and then write them through it.

/// The font of every exported SVG.
pub(crate) const FONT: &str = "DejaVu Sans, Helvetica, Arial, sans-serif";

/// Escapes `&`, `<`, `>`, `"` and `'` for SVG text and attribute values, and drops control
/// characters XML does not allow.
pub(crate) fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' && c != '\r' => {}
            c => out.push(c),
        }
    }
    out
}

/// A pixel coordinate: two decimals, and `0` for anything non-finite so that no `NaN` or `inf`
/// can reach the SVG.
pub(crate) fn px(x: f64) -> String {
    if x.is_finite() {
        let s = format!("{x:.2}");
        if s == "-0.00" {
            "0.00".to_string()
        } else {
            s
        }
    } else {
        "0".to_string()
    }
}

/// Rough width of `s` in pixels at `font_px` in a sans-serif font.
pub(crate) fn text_width(s: &str, font_px: f64) -> f64 {
    s.chars().count() as f64 * font_px * 0.55
}

/// `x1,y1 x2,y2 ...` of pixel points, for `points` attributes.
pub(crate) fn points(pts: &[(f64, f64)]) -> String {
    let pts: Vec<String> = pts
        .iter()
        .map(|(x, y)| format!("{},{}", px(*x), px(*y)))
        .collect();
    pts.join(" ")
}

/// Attribute name and (unescaped) value, in output order.
pub(crate) type Attrs<'a> = [(&'a str, &'a str)];

/// Writes an SVG document element by element. Nothing is written between elements unless
/// asked for ([`SvgWriter::newline`]), so the exporters decide the line structure.
pub(crate) struct SvgWriter {
    out: String,
}

impl SvgWriter {
    /// Starts a document of `width` x `height` pixels (also its view box) with the default
    /// [`FONT`] at `font_px`: the XML declaration and the root element, each on its own line.
    pub(crate) fn document(width: f64, height: f64, font_px: f64) -> Self {
        let mut w = SvgWriter {
            out: String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"),
        };
        let (wd, ht) = (px(width), px(height));
        w.open(
            "svg",
            &[
                ("xmlns", "http://www.w3.org/2000/svg"),
                ("width", &wd),
                ("height", &ht),
                ("viewBox", &format!("0 0 {wd} {ht}")),
                ("font-family", FONT),
                ("font-size", &font_px.to_string()),
            ],
        );
        w.newline();
        w
    }

    fn start_tag(&mut self, name: &str, attrs: &Attrs<'_>) {
        self.out.push('<');
        self.out.push_str(name);
        for (k, v) in attrs {
            self.out.push(' ');
            self.out.push_str(k);
            self.out.push_str("=\"");
            self.out.push_str(&xml_escape(v));
            self.out.push('"');
        }
    }

    /// `<name a="v" ...>`.
    pub(crate) fn open(&mut self, name: &str, attrs: &Attrs<'_>) {
        self.start_tag(name, attrs);
        self.out.push('>');
    }

    /// `</name>`.
    pub(crate) fn close(&mut self, name: &str) {
        self.out.push_str("</");
        self.out.push_str(name);
        self.out.push('>');
    }

    /// `<name a="v" .../>`.
    pub(crate) fn leaf(&mut self, name: &str, attrs: &Attrs<'_>) {
        self.start_tag(name, attrs);
        self.out.push_str("/>");
    }

    /// `<rect x=".." y=".." width=".." height=".." extra/>`, the numbers as [`px`].
    pub(crate) fn rect(&mut self, x: f64, y: f64, width: f64, height: f64, extra: &Attrs<'_>) {
        let (x, y, w, h) = (px(x), px(y), px(width), px(height));
        let mut attrs = vec![("x", x.as_str()), ("y", &y), ("width", &w), ("height", &h)];
        attrs.extend_from_slice(extra);
        self.leaf("rect", &attrs);
    }

    /// `<line x1=".." y1=".." x2=".." y2=".." extra/>` from `a` to `b`, the numbers as [`px`].
    pub(crate) fn line(&mut self, a: (f64, f64), b: (f64, f64), extra: &Attrs<'_>) {
        let (x1, y1, x2, y2) = (px(a.0), px(a.1), px(b.0), px(b.1));
        let mut attrs = vec![("x1", x1.as_str()), ("y1", &y1), ("x2", &x2), ("y2", &y2)];
        attrs.extend_from_slice(extra);
        self.leaf("line", &attrs);
    }

    /// `<circle cx=".." cy=".." r="r" extra/>`, the centre as [`px`].
    pub(crate) fn circle(&mut self, cx: f64, cy: f64, r: &str, extra: &Attrs<'_>) {
        let (cx, cy) = (px(cx), px(cy));
        let mut attrs = vec![("cx", cx.as_str()), ("cy", &cy), ("r", r)];
        attrs.extend_from_slice(extra);
        self.leaf("circle", &attrs);
    }

    /// Escaped character data.
    pub(crate) fn content(&mut self, text: &str) {
        self.out.push_str(&xml_escape(text));
    }

    /// `<text a="v" ...>text</text>`, the text escaped.
    pub(crate) fn text(&mut self, attrs: &Attrs<'_>, text: &str) {
        self.open("text", attrs);
        self.content(text);
        self.close("text");
    }

    /// A line break.
    pub(crate) fn newline(&mut self) {
        self.out.push('\n');
    }

    /// Closes the root element and returns the document.
    pub(crate) fn finish(mut self) -> String {
        self.close("svg");
        self.newline();
        self.out
    }
}

/// Test helper of the exporters: `svg` parses as XML (through roxmltree), has an `svg` root
/// and holds no `NaN` or `inf`.
#[cfg(test)]
pub(crate) fn assert_good(svg: &str) {
    match roxmltree::Document::parse(svg) {
        Ok(doc) => assert_eq!(doc.root_element().tag_name().name(), "svg", "root element"),
        Err(e) => panic!("malformed SVG: {e}\n{svg}"),
    }
    assert!(!svg.contains("NaN"), "NaN in output");
    assert!(!svg.contains("inf"), "inf in output");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_escape_values_and_text() {
        let mut w = SvgWriter::document(10.0, 20.0, 12.0);
        w.leaf("rect", &[("x", &px(f64::NAN)), ("fill", "a\"b")]);
        w.newline();
        w.text(&[("x", "1")], "<a & b>");
        let svg = w.finish();
        assert!(svg.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg "));
        assert!(svg.contains(r#"viewBox="0 0 10.00 20.00""#));
        assert!(svg.contains(r#"<rect x="0" fill="a&quot;b"/>"#));
        assert!(svg.contains("<text x=\"1\">&lt;a &amp; b&gt;</text></svg>\n"));
        assert_good(&svg);
    }

    #[test]
    fn pixels_never_leak_nan_or_negative_zero() {
        assert_eq!(px(-0.001), "0.00");
        assert_eq!(px(f64::INFINITY), "0");
        assert_eq!(px(1.005), "1.00");
        assert_eq!(points(&[(1.0, 2.0), (f64::NAN, 3.0)]), "1.00,2.00 0,3.00");
    }
}
