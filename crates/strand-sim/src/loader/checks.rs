//! The loader's value checks and its error: each names the item and the field and says what
//! would fix it.

use crate::error::ModelError;
use crate::model::{Joint, ANIMAL_DENSITY_RANGE, MAX_ANIMAL_LENGTH};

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

/// An angle (rad) beyond 2 pi in magnitude is refused: such a value is almost always degrees.
pub(super) fn check_angle(loc: &str, field: &str, x: f64) -> Result<(), ModelError> {
    if x.abs() > std::f64::consts::TAU + 1e-9 {
        return Err(invalid(
            format!("{loc}.{field}"),
            format!(
                "{x} is beyond 2 pi (6.283) in magnitude: radians? (as degrees, {x} would be {:.4} rad)",
                x.to_radians()
            ),
            "give angles in radians (SI units), between -2 pi and 2 pi",
        ));
    }
    Ok(())
}

/// A body's size and mass must be those of an animal's segment in m and kg: no side longer
/// than [`MAX_ANIMAL_LENGTH`] (lengths in millimetres?) and a density within
/// [`ANIMAL_DENSITY_RANGE`] (masses in grams, lengths in millimetres?).
pub(super) fn check_body_units(loc: &str, mass: f64, size: [f64; 2]) -> Result<(), ModelError> {
    for (k, l) in size.iter().enumerate() {
        if *l > MAX_ANIMAL_LENGTH {
            return Err(invalid(
                format!("{loc}.size[{k}]"),
                format!(
                    "{l} m is longer than any animal's segment (at most {MAX_ANIMAL_LENGTH} m): lengths in millimetres?"
                ),
                "give every length in metres (size, position, anchors, points, muscle lengths)",
            ));
        }
    }
    let [lo, hi] = ANIMAL_DENSITY_RANGE;
    let area = size[0] * size[1];
    let densest = mass / (area * size[0].min(size[1]));
    let lightest = mass / (area * size[0].max(size[1]));
    if lightest > hi {
        return Err(invalid(
            format!("{loc}.mass"),
            format!(
                "{mass} kg in a {} x {} m box is at least {lightest:.3e} kg/m^3, denser than any tissue (at most {hi:e} kg/m^3): masses in grams?",
                size[0], size[1]
            ),
            "give masses in kg and lengths in metres (a human thigh is about 10 kg and 0.45 m)",
        ));
    }
    if densest < lo {
        return Err(invalid(
            format!("{loc}.mass"),
            format!(
                "{mass} kg in a {} x {} m box is at most {densest:.3e} kg/m^3, lighter than air (at least {lo} kg/m^3): lengths in millimetres?",
                size[0], size[1]
            ),
            "give lengths in metres and masses in kg (a human thigh is 0.45 m and about 10 kg)",
        ));
    }
    Ok(())
}

/// A muscle length (`optimal_length`, `slack_length`) must be one of an animal's muscle in m.
pub(super) fn check_muscle_length(loc: &str, field: &str, x: f64) -> Result<(), ModelError> {
    if x > MAX_ANIMAL_LENGTH {
        return Err(invalid(
            format!("{loc}.{field}"),
            format!(
                "{x} m is longer than any animal's muscle (at most {MAX_ANIMAL_LENGTH} m): lengths in millimetres?"
            ),
            "give lengths in metres (a human muscle's optimal fibre length is about 0.05-0.25 m)",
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
