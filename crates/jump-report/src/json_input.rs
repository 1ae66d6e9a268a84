//! Reading the JSON files a user gives (`run.json`, params files, `result.json`): every error is
//! an [`Error::Input`] naming the file, the line and column, the JSON path of the value at fault
//! (`M2[3]`, `settings.cmaes.seed`) and what would fix it.

use crate::Error;
use serde::de::DeserializeOwned;
use std::path::Path;

/// Parse `text`, the contents of `path`, as a `T`. `shape`, if given, is appended to a parse
/// error as a reminder of the expected layout, e.g. `{"<MUSCLE>": [knot values], ...}`.
pub fn parse<T: DeserializeOwned>(path: &Path, text: &str, shape: Option<&str>) -> Result<T, Error> {
    strand_sim::error::parse_json(text).map_err(|failure| {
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
