//! Typed errors: model loading (user input) and step outcomes (numerics).

use crate::qp::QpStatus;
use std::path::PathBuf;
use thiserror::Error;

/// Why a model could not be loaded. Every variant names where the problem is and what would fix
/// it; the display string is meant to be shown to the user as is, on one line (no variant has a
/// [`std::error::Error::source`], so a printer of the error chain shows each fact once).
#[derive(Debug, Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("cannot read model file {}: {}; {}", .path.display(), .error, io_fix(.error))]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error (part of the message, not a separate cause).
        error: std::io::Error,
    },
    /// The JSON is malformed, has an unknown field or a wrong type.
    #[error("{origin}: {failure}")]
    Json {
        /// File path or `<model>`.
        origin: String,
        /// Where (line, column, JSON path) and what.
        failure: JsonFailure,
    },
    /// A value is out of range or a name does not refer to anything.
    #[error("{origin}: {location}: {problem}; {fix}")]
    Invalid {
        /// File path or `<model>`.
        origin: String,
        /// JSON path of the item, e.g. `muscles[4] "VAS" .nodes[1].body`.
        location: String,
        /// What is wrong.
        problem: String,
        /// What would fix it.
        fix: String,
    },
}

fn io_fix(e: &std::io::Error) -> &'static str {
    match e.kind() {
        std::io::ErrorKind::InvalidData => "a model file is UTF-8 JSON text: is this a model file?",
        std::io::ErrorKind::PermissionDenied => "check the file's permissions",
        _ => "check the path, or use a built-in model name (human, human-calibrated, human-full, ostrich, fish)",
    }
}

impl ModelError {
    /// Replace the origin (file name) of a JSON or validation error.
    pub fn with_origin(self, new_origin: &str) -> Self {
        match self {
            ModelError::Json { failure, .. } => ModelError::Json {
                origin: one_line(new_origin),
                failure,
            },
            ModelError::Invalid {
                location,
                problem,
                fix,
                ..
            } => ModelError::Invalid {
                origin: one_line(new_origin),
                location,
                problem,
                fix,
            },
            other => other,
        }
    }
}

/// Why a JSON document could not be read into a typed value: where (line, column and the JSON
/// path of the offending value), what serde reported, and what would fix it. Displayed as e.g.
/// `line 3, column 25: muscles[2] "M3".max_force: invalid type: string "strong", expected f64;
/// give a value of the expected type`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JsonFailure {
    /// 1-based line (0 if unknown).
    pub line: usize,
    /// 1-based column (0 at the very start of a line, as serde_json counts).
    pub column: usize,
    /// JSON path of the offending value, items of a list named by their `name` field where they
    /// have one, e.g. `muscles[2] "M3".max_force`; empty for the document as a whole.
    pub path: String,
    /// serde's message, without its position (which is in `line` and `column`).
    pub message: String,
    /// What would fix it.
    pub fix: String,
}

impl std::fmt::Display for JsonFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}, column {}: ", self.line, self.column)?;
        if !self.path.is_empty() {
            write!(f, "{}: ", self.path)?;
        }
        write!(f, "{}; {}", self.message, self.fix)
    }
}

impl std::error::Error for JsonFailure {}

impl JsonFailure {
    fn new(e: &serde_json::Error, path: String) -> JsonFailure {
        use serde_json::error::Category;
        let full = e.to_string();
        let suffix = format!(" at line {} column {}", e.line(), e.column());
        let message = one_line(full.strip_suffix(&suffix).unwrap_or(&full));
        let fix = match e.classify() {
            Category::Eof => {
                "the document ends in the middle of a value: complete it (a missing closing bracket or \
                 brace?) or restore the file"
            }
            Category::Syntax if message.contains("number out of range") => {
                "use a finite number in range (JSON has no NaN or infinity)"
            }
            Category::Syntax => {
                "fix the JSON syntax here (a missing or extra comma, quote, bracket or brace?)"
            }
            Category::Data if message.starts_with("unknown field") => {
                "remove the field or correct its spelling"
            }
            Category::Data if message.starts_with("missing field") => "add the field",
            Category::Data if message.starts_with("duplicate field") => "give the field only once",
            Category::Data if message.starts_with("unknown variant") => "use one of the listed values",
            Category::Data => type_fix(&message),
            Category::Io => "check that the file can be read",
        };
        JsonFailure {
            line: e.line(),
            column: e.column(),
            path,
            message,
            fix: fix.to_string(),
        }
    }
}

/// `s` with control characters (a newline in a field name, a terminal escape) escaped, so that
/// a message built from file contents stays one plain line.
pub(crate) fn one_line(s: &str) -> String {
    if !s.chars().any(char::is_control) {
        return s.to_string();
    }
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// A fix for serde's "invalid type ..., expected X" in words a user knows.
fn type_fix(message: &str) -> &'static str {
    let expected = message.rsplit_once("expected ").map_or("", |(_, e)| e);
    match expected {
        "f64" | "f32" => "give a number, e.g. 0.5 (JSON has no NaN or infinity)",
        "usize" | "u64" | "u32" | "u16" | "u8" => "give a whole number >= 0",
        "i64" | "i32" => "give a whole number",
        "a boolean" => "give true or false",
        "a string" => "give a text in double quotes",
        "a sequence" => "give a list in square brackets [...]",
        "a map" => "give an object in braces {...}",
        e if e.starts_with("struct ") => "give an object in braces {...} with the documented fields",
        e if e.contains("array of length") || e.starts_with("an array") => {
            "give a list with the stated number of values"
        }
        _ => "give a value of the expected type",
    }
}

/// Parse `text` as JSON into a `T`, and on failure say where: line, column and the JSON path of
/// the value that did not fit (via `serde_path_to_error`), with a suggested fix. Trailing
/// characters after the value are an error, as with `serde_json::from_str`.
///
/// ```
/// #[derive(Debug, serde::Deserialize)]
/// struct Item { name: String, mass: f64 }
/// let e = strand_sim::error::parse_json::<Vec<Item>>(r#"[{"name": "a", "mass": 1},
///     {"name": "b", "mass": "heavy"}]"#).unwrap_err();
/// assert_eq!(e.path, r#"[1] "b".mass"#);
/// assert_eq!(e.line, 2);
/// assert!(e.to_string().contains(r#"invalid type: string "heavy", expected f64"#));
/// ```
pub fn parse_json<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, JsonFailure> {
    let mut de = serde_json::Deserializer::from_str(text);
    match serde_path_to_error::deserialize::<_, T>(&mut de) {
        Ok(value) => match de.end() {
            Ok(()) => Ok(value),
            Err(e) => Err(JsonFailure::new(&e, String::new())),
        },
        Err(e) => {
            let path = named_path(e.path(), text);
            Err(JsonFailure::new(e.inner(), path))
        }
    }
}

/// The literal `NaN` or `Infinity` (or a spelling of them: `nan`, `-inf`) at which a JSON
/// syntax error at `line`, `column` (1-based, as [`JsonFailure`] has them) in `text` stopped,
/// if it is one: JSON has no such numbers, and a reader names them instead of a bare syntax
/// error.
///
/// ```
/// let text = "{\"a\": [1, NaN]}";
/// let e = strand_sim::error::parse_json::<serde_json::Value>(text).unwrap_err();
/// assert_eq!(strand_sim::error::non_finite_literal(text, e.line, e.column).as_deref(), Some("NaN"));
/// ```
pub fn non_finite_literal(text: &str, line: usize, column: usize) -> Option<String> {
    crate::loader::json_text::non_finite_literal(text, line, column)
}

/// Render a serde path as `a.b[2] "name".c`, naming list items by their `name` field when the
/// document is well-formed enough to look them up.
fn named_path(path: &serde_path_to_error::Path, text: &str) -> String {
    use serde_path_to_error::Segment;
    let doc: Option<serde_json::Value> = serde_json::from_str(text).ok();
    let mut cur = doc.as_ref();
    let mut out = String::new();
    for seg in path.iter() {
        match seg {
            Segment::Seq { index } => {
                out.push_str(&format!("[{index}]"));
                cur = cur.and_then(|v| v.get(*index));
                if let Some(name) = cur.and_then(|v| v.get("name")).and_then(|n| n.as_str()) {
                    out.push_str(&format!(" {name:?}"));
                }
            }
            Segment::Map { key } => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(&one_line(key));
                cur = cur.and_then(|v| v.get(key.as_str()));
            }
            Segment::Enum { .. } => {}
            // A level serde does not name: a `#[serde(flatten)]` struct, whose fields are the
            // enclosing object's, so the path goes on from where it is (no `?` in it).
            Segment::Unknown => {}
        }
    }
    out
}

/// Largest hinge gap or ground penetration (m) a step may leave: above it the step fails with
/// [`StepError::ConstraintViolated`]. Post-stabilisation keeps both below 1e-10 m in a healthy
/// simulation, so 1 mm is reached only by a violent or broken one (a body spinning by a large
/// angle per step, a pose off an over-constrained loop, post-stabilisation switched off).
pub const MAX_CONSTRAINT_ERROR_M: f64 = 1e-3;

/// Why a step failed. The state is left exactly as it was before the step.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StepError {
    /// The excitation slice has the wrong length.
    #[error("excitation has {got} values but the model has {expected} muscles")]
    ExcitationLength {
        /// Number of muscles.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// The state does not belong to the model (its vectors have other lengths).
    #[error("the state does not fit model \"{model}\": {what} (start from `Model::initial_state`)")]
    StateShape {
        /// Model name.
        model: String,
        /// Which vector has which length.
        what: String,
    },
    /// The velocity QP was not solved: Clarabel failed after the fast path (or alone, in
    /// [`crate::SolverMode::Clarabel`]), or the fast path failed in
    /// [`crate::SolverMode::FastOnly`].
    #[error("velocity QP not solved at t = {} s: {status}", Seconds(*.time))]
    SolverFailed {
        /// Simulated time, s.
        time: f64,
        /// What became of the last solve: Clarabel's status, or the fast path's.
        status: QpStatus,
    },
    /// A non-finite or exploding value appeared (diverging simulation).
    #[error("simulation diverged at t = {} s: {what}", Seconds(*.time))]
    Diverged {
        /// Simulated time, s.
        time: f64,
        /// What went non-finite or out of bounds.
        what: String,
    },
    /// Post-stabilisation could not project the positions onto the constraints: dependent
    /// constraint rows (an over-constrained pose, e.g. a closed loop of hinges) ask for
    /// inconsistent corrections, or the correction is not finite.
    #[error("post-stabilisation failed at t = {} s: {what} ({status})", Seconds(*.time))]
    StabilizationFailed {
        /// Simulated time, s.
        time: f64,
        /// Which check failed, with the values seen.
        what: String,
        /// The projection's status: [`QpStatus::InconsistentRows`] or [`QpStatus::NonFinite`].
        status: QpStatus,
    },
    /// A hinge gap or a ground penetration larger than the limit
    /// ([`MAX_CONSTRAINT_ERROR_M`]) remained at the end of the step.
    #[error(
        "constraint violated after the step at t = {} s: {what} is {error_m:.3e} m (limit {limit_m:e} m)",
        Seconds(*.time)
    )]
    ConstraintViolated {
        /// Simulated time, s.
        time: f64,
        /// Which constraint: `hinge "<joint>" gap` or `ground penetration of <point>`.
        what: String,
        /// The gap or penetration, m.
        error_m: f64,
        /// The limit it exceeds, m.
        limit_m: f64,
    },
}

/// A simulated time in a message: to the microsecond, without the float noise of summed time
/// steps (`0.0115`, not `0.011500000000000007`).
struct Seconds(f64);

impl std::fmt::Display for Seconds {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let rounded = (self.0 * 1e6).round() / 1e6;
        if rounded.is_finite() {
            write!(f, "{rounded}")
        } else {
            write!(f, "{}", self.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_in_messages_are_rounded_to_the_microsecond() {
        let e = StepError::Diverged {
            time: 0.011500000000000007,
            what: "x".into(),
        };
        assert_eq!(e.to_string(), "simulation diverged at t = 0.0115 s: x");
        assert_eq!(Seconds(0.0).to_string(), "0");
        assert_eq!(Seconds(1.2345674).to_string(), "1.234567");
        assert_eq!(Seconds(f64::NAN).to_string(), "NaN");
    }
}
