//! OpenSim Storage (`.sto`) text, version 1, as OpenSim and SCONE read it (`trajectory.sto`).
//!
//! Layout: the table's name on the first line, then `version=1`, `nRows=<rows>`,
//! `nColumns=<columns, time included>`, `inDegrees=no` and `endheader`; then one
//! tab-separated line of column names, `time` first, and one tab-separated line per row.
//! Numbers use the round-trip formatting of [`super::csv::format_f64`], so they parse back
//! bitwise.

use super::csv::format_f64;
use std::fmt;

/// A column name or a row that does not fit the table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StoError(pub String);

impl fmt::Display for StoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "storage file: {}", self.0)
    }
}

impl std::error::Error for StoError {}

/// The Storage text of a table named `name` whose first column is `time`, followed by
/// `columns`; each row holds the time and then one value per column. Angles are radians
/// (`inDegrees=no`).
pub fn storage(name: &str, columns: &[String], rows: &[Vec<f64>]) -> Result<String, StoError> {
    let bad = |s: &str| s.is_empty() || s.contains(['\t', '\n', '\r']);
    if bad(name) {
        return Err(StoError(format!(
            "table name {name:?} is empty or holds a tab or a line break"
        )));
    }
    if let Some(c) = columns.iter().find(|c| bad(c) || c.contains(' ')) {
        return Err(StoError(format!(
            "column name {c:?} is empty or holds a space, a tab or a line break"
        )));
    }
    let mut out = format!(
        "{name}\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader\ntime",
        rows.len(),
        columns.len() + 1
    );
    for c in columns {
        out.push('\t');
        out.push_str(c);
    }
    out.push('\n');
    for (i, row) in rows.iter().enumerate() {
        if row.len() != columns.len() + 1 {
            return Err(StoError(format!(
                "row {} has {} values, expected {} (time and {} columns)",
                i + 1,
                row.len(),
                columns.len() + 1,
                columns.len()
            )));
        }
        for (j, v) in row.iter().enumerate() {
            if j > 0 {
                out.push('\t');
            }
            out.push_str(&format_f64(*v));
        }
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_then_tab_separated_rows() {
        let cols = vec!["a_x".to_string(), "M.activation".to_string()];
        let text = storage(
            "trajectory",
            &cols,
            &[vec![0.0, 1.5, 0.25], vec![0.0005, -2.0, 1e-7]],
        )
        .expect("a valid table");
        assert_eq!(
            text,
            "trajectory\nversion=1\nnRows=2\nnColumns=3\ninDegrees=no\nendheader\n\
             time\ta_x\tM.activation\n0\t1.5\t0.25\n0.0005\t-2\t1e-7\n"
        );
    }

    #[test]
    fn refuses_ragged_rows_and_bad_names() {
        let cols = vec!["a".to_string()];
        let e = storage("t", &cols, &[vec![0.0]]).unwrap_err();
        assert!(e.to_string().contains("row 1 has 1 values, expected 2"), "{e}");
        let e = storage("t", &["a b".to_string()], &[]).unwrap_err();
        assert!(e.to_string().contains("\"a b\""), "{e}");
        assert!(storage("a\tb", &cols, &[]).is_err());
    }
}
