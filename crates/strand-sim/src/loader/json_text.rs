//! JSON text => where a validation error's location is (line and column), which literal a
//! syntax error stopped at; and reading a model file as text.

use crate::error::ModelError;
use crate::model::MAX_MODEL_FILE_BYTES;
use std::path::Path;

/// The literal `NaN`, `Infinity` (or a spelling of them) that a JSON syntax error at `line`,
/// `column` (1-based, as serde_json reports) stopped at, if it is one.
pub(crate) fn non_finite_literal(text: &str, line: usize, column: usize) -> Option<String> {
    let l = text.lines().nth(line.checked_sub(1)?)?;
    let chars: Vec<char> = l.chars().collect();
    // serde_json points at (or just after) the first character it could not take.
    let mut start = column.saturating_sub(1).min(chars.len());
    while start > 0
        && (chars[start - 1].is_ascii_alphabetic() || chars[start - 1] == '-' || chars[start - 1] == '+')
    {
        start -= 1;
    }
    let word: String = chars[start..]
        .iter()
        .take_while(|c| c.is_ascii_alphabetic() || **c == '-' || **c == '+')
        .collect();
    let bare = word.trim_start_matches(['-', '+']).to_ascii_lowercase();
    matches!(bare.as_str(), "nan" | "inf" | "infinity").then_some(word)
}

/// Line and column (1-based) of the value a validation error's location names
/// (`muscles[2] "M3".nodes[1].body`, `ground.contact_bodies[0]`, `timestep`), found by walking
/// the JSON text; the innermost item present when the field itself is absent (a default).
pub(super) fn locate(text: &str, location: &str) -> Option<(usize, usize)> {
    // Drop the quoted item names (`bodies[1] "leg"`), which may hold dots.
    let mut plain = String::new();
    let mut in_name = false;
    let mut escaped = false;
    for c in location.chars() {
        if in_name {
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_name = false;
            }
        } else if c == '"' {
            in_name = true;
        } else if c != ' ' {
            plain.push(c);
        }
    }
    let mut segments: Vec<Result<String, usize>> = Vec::new();
    for part in plain.split('.') {
        let part = part.split('/').next().unwrap_or(part);
        let mut pieces = part.split('[');
        let key = pieces.next().unwrap_or("");
        let leading_model = segments.is_empty() && key == "model";
        if !key.is_empty() && !leading_model {
            segments.push(Ok(key.to_string()));
        }
        for idx in pieces {
            segments.push(Err(idx.trim_end_matches(']').parse().ok()?));
        }
    }
    let b = text.as_bytes();
    let mut pos = skip_ws(b, 0);
    for seg in &segments {
        let found = match seg {
            Ok(key) => object_member(b, pos, key),
            Err(i) => array_item(b, pos, *i),
        };
        match found {
            Some(p) => pos = p,
            None => break,
        }
    }
    let before = text.get(..pos.min(text.len()))?;
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Some((line, column))
}

fn skip_ws(b: &[u8], mut i: usize) -> usize {
    while i < b.len() && b[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// End (exclusive) of the JSON string starting at `i` (a quote).
fn skip_string(b: &[u8], mut i: usize) -> usize {
    i += 1;
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            b'"' => return i + 1,
            _ => i += 1,
        }
    }
    i
}

/// End (exclusive) of the JSON value starting at `i`.
fn skip_value(b: &[u8], i: usize) -> usize {
    match b.get(i) {
        Some(b'"') => skip_string(b, i),
        Some(b'{') | Some(b'[') => {
            let mut depth = 0usize;
            let mut j = i;
            while j < b.len() {
                match b[j] {
                    b'"' => {
                        j = skip_string(b, j);
                        continue;
                    }
                    b'{' | b'[' => depth += 1,
                    b'}' | b']' => {
                        depth -= 1;
                        if depth == 0 {
                            return j + 1;
                        }
                    }
                    _ => {}
                }
                j += 1;
            }
            j
        }
        _ => {
            let mut j = i;
            while j < b.len() && !matches!(b[j], b',' | b'}' | b']') && !b[j].is_ascii_whitespace() {
                j += 1;
            }
            j
        }
    }
}

/// Start of the value of member `key` of the object at `i`.
fn object_member(b: &[u8], i: usize, key: &str) -> Option<usize> {
    if b.get(i) != Some(&b'{') {
        return None;
    }
    let mut j = skip_ws(b, i + 1);
    while b.get(j) == Some(&b'"') {
        let end = skip_string(b, j);
        let name = std::str::from_utf8(&b[j + 1..end.saturating_sub(1)]).ok()?;
        j = skip_ws(b, end);
        if b.get(j) != Some(&b':') {
            return None;
        }
        j = skip_ws(b, j + 1);
        if name == key {
            return Some(j);
        }
        j = skip_ws(b, skip_value(b, j));
        if b.get(j) == Some(&b',') {
            j = skip_ws(b, j + 1);
        }
    }
    None
}

/// Start of item `index` of the array at `i`.
fn array_item(b: &[u8], i: usize, index: usize) -> Option<usize> {
    if b.get(i) != Some(&b'[') {
        return None;
    }
    let mut j = skip_ws(b, i + 1);
    for _ in 0..index {
        if matches!(b.get(j), None | Some(b']')) {
            return None;
        }
        j = skip_ws(b, skip_value(b, j));
        if b.get(j) != Some(&b',') {
            return None;
        }
        j = skip_ws(b, j + 1);
    }
    (!matches!(b.get(j), None | Some(b']'))).then_some(j)
}

/// Read a model file as UTF-8 text, at most [`MAX_MODEL_FILE_BYTES`] (so that a device such as
/// `/dev/zero` given by mistake ends in an error, not an endless read).
pub(super) fn read_model_text(path: &Path) -> Result<String, ModelError> {
    use std::io::Read;
    let io = |error| ModelError::Io {
        path: path.to_path_buf(),
        error,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    if file.metadata().map_err(io)?.is_dir() {
        return Err(io(std::io::Error::other("it is a folder, not a file")));
    }
    let mut bytes = Vec::new();
    file.take(MAX_MODEL_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_MODEL_FILE_BYTES {
        return Err(io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("larger than {} MiB", MAX_MODEL_FILE_BYTES >> 20),
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        ))
    })
}
