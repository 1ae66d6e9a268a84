//! Reading the JSON files a user gives (`run.json`, params files, `result.json`): every error is
//! an [`Error::Input`] naming the file, the line and column, the JSON path of the value at fault
//! (`M2[3]`, `settings.cmaes.seed`) and what would fix it.

use crate::Error;
use serde::de::DeserializeOwned;
use std::path::Path;

/// Parse `text`, the contents of `path`, as a `T`. `shape`, if given, is appended to a parse
/// error as a reminder of the expected layout, e.g. `{"<MUSCLE>": [knot values], ...}`.
pub fn parse<T: DeserializeOwned>(path: &Path, text: &str, shape: Option<&str>) -> Result<T, Error> {
    strand_sim::error::parse_json(text).map_err(|mut failure| {
        if let Some(word) = strand_sim::error::non_finite_literal(text, failure.line, failure.column) {
            failure.message = format!("`{word}` is not a number in JSON");
            failure.fix = "write a finite number (JSON has no NaN or infinity)".into();
        }
        let mut msg = format!("{}: {failure}", path.display());
        if let Some(s) = shape {
            msg.push_str(&format!(" (expected {s})"));
        }
        Error::Input(msg)
    })
}

/// Read `path` as text; `what` names the file in the message (e.g. `params file`) and `hint`
/// says what to check when it cannot be read.
pub fn read_text(path: &Path, what: &str, hint: &str) -> Result<String, Error> {
    std::fs::read_to_string(path)
        .map_err(|e| Error::Input(format!("cannot read {what} {}: {e}; {hint}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_nan_in_a_params_file_is_named_as_nan() {
        let text = "{\"M1\": [0.1, NaN, 0.2]}";
        let e = parse::<std::collections::BTreeMap<String, Vec<f64>>>(Path::new("p.json"), text, None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("M1[1]") && e.contains("`NaN` is not a number in JSON"),
            "{e}"
        );
        let e = parse::<std::collections::BTreeMap<String, Vec<f64>>>(
            Path::new("p.json"),
            "{\"M1\": [-Infinity]}",
            None,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("`-Infinity` is not a number"), "{e}");
    }

    /// A flattened struct is a level serde does not name: the path goes on without a `?`.
    #[test]
    fn json_paths_through_a_flattened_struct_have_no_question_mark() {
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct Inner {
            distance_m: f64,
        }
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct Outer {
            model: String,
            #[serde(flatten)]
            inner: Inner,
        }
        let text = "{\"model\": \"fish\", \"distance_m\": \"far\"}";
        let e = parse::<Outer>(Path::new("result.json"), text, None)
            .unwrap_err()
            .to_string();
        assert!(!e.contains('?'), "{e}");
    }
}
