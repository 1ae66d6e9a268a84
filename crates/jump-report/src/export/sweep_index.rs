//! `index.html` of a sweep folder: the sweep's plots, then every case with its figures, its
//! filmstrip and links to its viewer and files. The images are the files beside it (relative
//! links, so the folder can be moved or served as it is); nothing else is loaded, and a
//! content security policy forbids any other request.

use super::atomic::write_atomic;
use super::svg::xml_escape;
use crate::result_json::ResultJson;
use std::fmt::Write as _;
use std::path::Path;

/// One case of the sweep as the index shows it.
#[derive(Debug)]
pub struct IndexCase<'a> {
    /// Its folder's name, `case-001`.
    pub name: String,
    /// The swept values, `PATH=VALUE ...`.
    pub description: String,
    /// Its result, or why it has none (`failed: ...`, `unfinished`, `not run`), shown as it is.
    pub result: Result<&'a ResultJson, String>,
}

/// `s` as one path segment of a relative URL: letters, digits, `.`, `-`, `_` as they are,
/// everything else percent-encoded.
fn url_segment(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for b in s.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'.' | b'-' | b'_') {
            out.push(b as char);
        } else {
            let _ = write!(out, "%{b:02X}");
        }
    }
    out
}

/// The page for `cases` in `dir`; `plots` are file names in `dir` shown on top, and a case's
/// links are those of its files that exist in `dir/<case>/`.
pub fn sweep_index_html(dir: &Path, title: &str, cases: &[IndexCase<'_>], plots: &[String]) -> String {
    let t = xml_escape(title);
    let mut h = String::new();
    let failed = cases.iter().filter(|c| c.result.is_err()).count();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src 'self' file: data:; \
         style-src 'unsafe-inline'; form-action 'none'; base-uri 'none'\">\n\
         <title>{t}</title>\n<style>\n\
         body {{ font-family: \"DejaVu Sans\", Helvetica, Arial, sans-serif; font-size: 13px; margin: 12px 16px; color: #222; }}\n\
         h1 {{ font-size: 17px; }} h2 {{ font-size: 14px; margin: 18px 0 4px 0; }}\n\
         img {{ max-width: 100%; border: 1px solid #ddd; }}\n\
         table {{ border-collapse: collapse; margin: 8px 0; }}\n\
         td, th {{ border: 1px solid #ccc; padding: 2px 8px; text-align: right; font-variant-numeric: tabular-nums; }}\n\
         td.l, th.l {{ text-align: left; }} .failed {{ color: #b00; }}\n\
         </style>\n</head>\n<body>\n<h1>{t}</h1>\n<p>{} case{}, {failed} without a result; every figure is in <a href=\"sweep.csv\">sweep.csv</a>.</p>\n",
        cases.len(),
        if cases.len() == 1 { "" } else { "s" }
    );
    for p in plots {
        let _ = writeln!(
            h,
            "<p><img src=\"{}\" alt=\"{}\"></p>",
            url_segment(p),
            xml_escape(p)
        );
    }
    // A distance column when some case was scored by the distance.
    let distance = |r: &ResultJson| r.distance.as_ref().map(|d| d.distance_m);
    let with_distance = cases
        .iter()
        .any(|c| c.result.as_ref().is_ok_and(|r| distance(r).is_some()));
    let num = |x: f64| crate::format::fixed(x, 3);
    let distance_cell = |r: &ResultJson| match distance(r) {
        _ if !with_distance => String::new(),
        Some(Some(d)) => format!("<td>{}</td>", num(d)),
        _ => "<td>-</td>".to_string(),
    };
    h.push_str(&format!(
        "<table>\n<tr><th class=\"l\">case</th><th class=\"l\">values</th><th>height (m)</th>{}\
         <th>CoM rise (m)</th><th>objective</th><th>takeoff (s)</th><th class=\"l\">stop</th></tr>\n",
        if with_distance {
            "<th>distance (m)</th>"
        } else {
            ""
        }
    ));
    for c in cases {
        let (name, what) = (xml_escape(&c.name), xml_escape(&c.description));
        let link = url_segment(&c.name);
        match &c.result {
            Ok(r) => {
                let _ = writeln!(
                    h,
                    "<tr><td class=\"l\"><a href=\"#{link}\">{name}</a></td><td class=\"l\">{what}</td>\
                     <td>{}</td>{}<td>{}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td></tr>",
                    num(r.height_m),
                    distance_cell(r),
                    num(r.com_rise_m),
                    crate::format::fixed(r.objective, 4),
                    r.takeoff_time_s.map_or("-".to_string(), num),
                    xml_escape(&r.stop_reason)
                );
            }
            Err(e) => {
                let _ = writeln!(
                    h,
                    "<tr><td class=\"l\"><a href=\"#{link}\">{name}</a></td><td class=\"l\">{what}</td>\
                     <td colspan=\"{}\" class=\"l failed\">{}</td></tr>",
                    if with_distance { 6 } else { 5 },
                    xml_escape(e)
                );
            }
        }
    }
    h.push_str("</table>\n");
    for c in cases {
        let (name, what) = (xml_escape(&c.name), xml_escape(&c.description));
        let link = url_segment(&c.name);
        let _ = writeln!(h, "<h2 id=\"{link}\">{name}: {what}</h2>");
        match &c.result {
            Ok(r) => {
                let _ = write!(
                    h,
                    "<p>{}{}, objective {}, {} evaluations, stop {}",
                    match distance(r) {
                        Some(Some(d)) => format!("distance {} m, ", num(d)),
                        _ => String::new(),
                    },
                    xml_escape(&r.figures().caption()),
                    crate::format::fixed(r.objective, 4),
                    r.evaluations,
                    xml_escape(&r.stop_reason)
                );
            }
            Err(e) => {
                let _ = write!(h, "<p class=\"failed\">{}", xml_escape(e));
            }
        }
        let files = [
            ("viewer.html", "viewer"),
            ("filmstrip.svg", "filmstrip"),
            ("convergence.svg", "convergence"),
            ("result.json", "result.json"),
            ("trajectory.csv", "trajectory.csv"),
            ("trajectory.sto", "trajectory.sto"),
        ];
        for (file, label) in files {
            if dir.join(&c.name).join(file).is_file() {
                let _ = write!(h, " &middot; <a href=\"{link}/{file}\">{label}</a>");
            }
        }
        h.push_str("</p>\n");
        if dir.join(&c.name).join("filmstrip.svg").is_file() {
            let _ = writeln!(
                h,
                "<p><a href=\"{link}/viewer.html\"><img src=\"{link}/filmstrip.svg\" alt=\"filmstrip of {name}\"></a></p>"
            );
        }
    }
    h.push_str("</body>\n</html>\n");
    h
}

/// Writes `dir/index.html` for `cases`, with the sweep plots (`sweep_*.svg`) found in `dir`
/// on top, in name order.
pub fn write_sweep_index(dir: &Path, title: &str, cases: &[IndexCase<'_>]) -> std::io::Result<()> {
    let mut plots: Vec<String> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.starts_with("sweep_") && n.ends_with(".svg"))
        .collect();
    plots.sort();
    write_atomic(
        dir.join("index.html"),
        sweep_index_html(dir, title, cases, &plots),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn url_segments_are_encoded() {
        assert_eq!(url_segment("case-001"), "case-001");
        assert_eq!(url_segment("sweep_a b.svg"), "sweep_a%20b.svg");
        assert_eq!(url_segment("x\"<"), "x%22%3C");
    }

    #[test]
    fn failed_cases_are_listed_escaped() {
        let dir = std::env::temp_dir();
        let cases = [IndexCase {
            name: "case-001".into(),
            description: "a=<1>".into(),
            result: Err("failed: no & good".into()),
        }];
        let h = sweep_index_html(
            &dir.join("no-such-sweep"),
            "sweep <x>",
            &cases,
            &["sweep_a.svg".into()],
        );
        assert!(h.contains("<title>sweep &lt;x&gt;</title>"));
        assert!(h.contains("failed: no &amp; good"));
        assert!(h.contains("case-001: a=&lt;1&gt;"));
        assert!(h.contains("<img src=\"sweep_a.svg\""));
        assert!(h.contains("1 case, 1 without a result"));
        // A case without files gets no links.
        assert!(!h.contains("case-001/viewer.html"));
    }
}
