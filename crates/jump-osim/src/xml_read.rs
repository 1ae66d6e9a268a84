//! OpenSim's XML read with roxmltree. OpenSim writes element names such as
//! `HuntCrossleyForce::ContactParameters`, which are not XML names (a name holds at most one
//! colon, a namespace prefix's); [`parse`] reads them as `HuntCrossleyForce__ContactParameters`
//! (the same number of bytes, so a line and column still point into the original text).

use crate::Error;

/// The tag name [`parse`] gives an OpenSim element named `name`: `::` written as `__`.
pub fn tag(name: &str) -> String {
    name.replace("::", "__")
}

/// `text` with every `::` inside an element name (after `<` or `</`) written as `__`.
pub fn sanitize(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = bytes.to_vec();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'<' {
            let mut k = i + 1;
            if k < bytes.len() && bytes[k] == b'/' {
                k += 1;
            }
            while k < bytes.len()
                && (bytes[k].is_ascii_alphanumeric() || matches!(bytes[k], b'_' | b'-' | b'.' | b':'))
            {
                if bytes[k] == b':' && k + 1 < bytes.len() && bytes[k + 1] == b':' {
                    out[k] = b'_';
                    out[k + 1] = b'_';
                    k += 1;
                }
                k += 1;
            }
            i = k;
        } else {
            i += 1;
        }
    }
    String::from_utf8(out).expect("only ASCII bytes were replaced by ASCII bytes")
}

/// Parse OpenSim XML (`origin` names the file in errors); a malformed document is
/// [`Error::Xml`] with its line and column.
pub fn parse<'a>(origin: &str, sanitized: &'a str) -> Result<roxmltree::Document<'a>, Error> {
    let options = roxmltree::ParsingOptions {
        allow_dtd: false,
        ..roxmltree::ParsingOptions::default()
    };
    roxmltree::Document::parse_with_options(sanitized, options).map_err(|e| {
        let pos = e.pos();
        Error::Xml {
            origin: origin.into(),
            line: pos.row,
            column: pos.col,
            message: e.to_string(),
        }
    })
}
