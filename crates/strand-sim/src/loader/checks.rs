//! The loader's value checks and its error: each names the item and the field and says what
//! would fix it.

use crate::error::ModelError;
use crate::model::Joint;

/// A validation error; its texts quote names from the file, so control characters are escaped
/// to keep the message one line.
pub(super) fn invalid(
    location: impl Into<String>,
    problem: impl Into<String>,
    fix: impl Into<String>,
) -> ModelError {
    use crate::error::one_line;
    ModelError::Invalid {
        origin: "<model>".into(),
        location: one_line(&location.into()),
        problem: one_line(&problem.into()),
        fix: one_line(&fix.into()),
    }
}

pub(super) fn check_positive(loc: &str, field: &str, x: f64) -> Result<(), ModelError> {
    if !(x.is_finite() && x > 0.0) {
        return Err(invalid(
            format!("{loc}.{field}"),
            format!("must be a finite number > 0, got {x}"),
            format!("set {field} to a positive value in SI units"),
        ));
    }
    Ok(())
}

pub(super) fn check_nonneg(loc: &str, field: &str, x: f64) -> Result<(), ModelError> {
    if !(x.is_finite() && x >= 0.0) {
        return Err(invalid(
            format!("{loc}.{field}"),
            format!("must be a finite number >= 0, got {x}"),
            format!("set {field} to zero or a positive value"),
        ));
    }
    Ok(())
}

pub(super) fn check_finite(loc: &str, field: &str, xs: &[f64]) -> Result<(), ModelError> {
    if xs.iter().any(|x| !x.is_finite()) {
        return Err(invalid(
            format!("{loc}.{field}"),
            format!("must be finite, got {xs:?}"),
            "replace NaN/inf with a finite number",
        ));
    }
    Ok(())
}

pub(super) fn find(names: &[&str], name: &str, loc: String, what: &str) -> Result<usize, ModelError> {
    names.iter().position(|n| *n == name).ok_or_else(|| {
        invalid(
            loc,
            format!("no {what} named \"{name}\""),
            format!("use one of: {}", names.join(", ")),
        )
    })
}

/// The bodies on the chain of joints from body `from` to body `to`, both included, in order
/// (just the two when no chain of joints connects them).
pub(super) fn body_chain(nb: usize, joints: &[Joint], from: usize, to: usize) -> Vec<usize> {
    let mut prev: Vec<Option<usize>> = vec![None; nb];
    let mut seen = vec![false; nb];
    let mut queue = std::collections::VecDeque::from([from]);
    seen[from] = true;
    while let Some(b) = queue.pop_front() {
        if b == to {
            break;
        }
        for j in joints {
            for (a, c) in [(j.parent, j.child), (j.child, j.parent)] {
                if a == b && !seen[c] {
                    seen[c] = true;
                    prev[c] = Some(b);
                    queue.push_back(c);
                }
            }
        }
    }
    if !seen[to] {
        return if from == to { vec![from] } else { vec![from, to] };
    }
    let mut chain = vec![to];
    let mut b = to;
    while let Some(p) = prev[b] {
        chain.push(p);
        b = p;
    }
    chain.reverse();
    chain
}
