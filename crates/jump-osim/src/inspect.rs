//! A pose => each muscle's path length, moment arms about every coordinate and isometric
//! force, by our engine's kinematics and muscle law: what OpenSim's plotter shows, so a model
//! can be checked against OpenSim's reading of its export.
//!
//! The coordinates are the export's ([`crate::Tree`]); a moment arm is `-dL/dq`, OpenSim's
//! definition (m for a rotation, dimensionless for a translation), by central differences
//! of the path length of `strand_sim::observe::muscle_length` over the coordinate; the
//! isometric force is the tendon force at full activation and zero fibre velocity (the
//! compliant tendon's fibre at its static equilibrium).
//!
//! ```
//! let model = strand_sim::Model::from_json_str(r#"{ "name": "arm", "bodies": [
//!     { "name": "upper", "mass": 1, "inertia": 0.01, "size": [0.3, 0.05], "position": [0, 1] },
//!     { "name": "fore", "mass": 1, "inertia": 0.01, "size": [0.3, 0.05] } ],
//!   "joints": [ { "name": "elbow", "parent": "upper", "child": "fore",
//!     "parent_anchor": [0.15, 0], "child_anchor": [-0.15, 0] } ],
//!   "muscles": [ { "name": "flexor", "max_force": 100, "optimal_length": 0.2,
//!     "slack_length": 0.05, "nodes": [ { "body": "upper", "point": [0, 0.03] },
//!     { "body": "fore", "point": [0, 0.03] } ] } ] }"#).unwrap();
//! let tree = jump_osim::Tree::of(&model).unwrap();
//! let pose = jump_osim::parse_pose(&tree, "elbow=0").unwrap();
//! let report = jump_osim::inspect(&model, &tree, &pose).unwrap();
//! assert!((report[0].length_m - 0.3).abs() < 1e-12);
//! // Flexing the straight elbow shortens the flexor: a moment arm of its 3 cm offset.
//! assert_eq!(report[0].moment_arms_m[3].0, "elbow");
//! assert!((report[0].moment_arms_m[3].1 - 0.03).abs() < 1e-9);
//! ```

use crate::{Error, Tree};
use serde::Serialize;
use strand_sim::spec::NodeKind;
use strand_sim::Model;

/// One muscle at a pose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MuscleReport {
    /// The muscle's name.
    pub name: String,
    /// Path length (origin to insertion through every node), m.
    pub length_m: f64,
    /// `(coordinate name, -dL/dq)` for every coordinate, in the tree's order.
    pub moment_arms_m: Vec<(String, f64)>,
    /// Tendon force at full activation, isometric, N.
    pub isometric_force_n: f64,
}

/// Step of the central differences (rad or m): the truncation error is about
/// `h^2 L''' / 6` (1e-13 m), the rounding error `1e-16 L / h` (1e-10 m).
const DIFF_STEP: f64 = 1e-6;

/// Coordinate values from `NAME=VALUE,...` (rad for angles, m for lengths); coordinates not
/// named keep their value of the model's initial pose. An empty text is the initial pose.
pub fn parse_pose(tree: &Tree, text: &str) -> Result<Vec<f64>, Error> {
    let mut values = tree.defaults();
    for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let Some((name, value)) = item.split_once('=') else {
            return Err(Error::Pose {
                text: text.into(),
                why: format!("{item:?} is not NAME=VALUE (write e.g. knee=0.5,hip=-0.2; rad and m)"),
            });
        };
        let i = tree.index(name.trim())?;
        let v: f64 = value.trim().parse().map_err(|_| Error::Pose {
            text: text.into(),
            why: format!(
                "{:?} is not a number (rad for angles, m for lengths)",
                value.trim()
            ),
        })?;
        if !v.is_finite() {
            return Err(Error::Pose {
                text: text.into(),
                why: format!("{name} = {v} is not finite"),
            });
        }
        values[i] = v;
    }
    Ok(values)
}

/// Refuse a model whose muscle paths are not fixed to bodies (a free node is a degree of
/// freedom of its own: neither a path point of OpenSim nor a function of the coordinates).
pub fn check_paths(model: &Model) -> Result<(), Error> {
    for (i, m) in model.muscles.iter().enumerate() {
        if let Some(k) = m.nodes.iter().position(|n| n.kind == NodeKind::Free) {
            return Err(Error::Unsupported {
                element: format!("muscles[{i}].nodes[{k}]"),
                name: m.name.clone(),
                why: "a free node moves on its own, so the path is not a function of the joint coordinates (OpenSim has no such path point); make it attached or sliding".into(),
            });
        }
    }
    Ok(())
}

/// Each muscle's length, moment arms and isometric force at coordinate values `values`.
pub fn inspect(model: &Model, tree: &Tree, values: &[f64]) -> Result<Vec<MuscleReport>, Error> {
    check_paths(model)?;
    let mut state = model.initial_state();
    let mut length_at = |vals: &[f64], m: usize| {
        state.q = tree.q(model, vals);
        strand_sim::observe::muscle_length(model, &state, m)
    };
    let mut out = Vec::with_capacity(model.muscles.len());
    for (m, muscle) in model.muscles.iter().enumerate() {
        let length = length_at(values, m);
        let mut arms = Vec::with_capacity(tree.coordinates.len());
        for (i, c) in tree.coordinates.iter().enumerate() {
            let mut plus = values.to_vec();
            let mut minus = values.to_vec();
            plus[i] += DIFF_STEP;
            minus[i] -= DIFF_STEP;
            let arm = -(length_at(&plus, m) - length_at(&minus, m)) / (2.0 * DIFF_STEP);
            arms.push((c.name.clone(), arm));
        }
        out.push(MuscleReport {
            name: muscle.name.clone(),
            length_m: length,
            moment_arms_m: arms,
            isometric_force_n: isometric_force(&muscle.params, length),
        });
    }
    Ok(out)
}

/// The tendon force (N) of a muscle-tendon unit of length `length` (m) at full activation
/// and zero fibre velocity: `F_max (f_L + f_P) cos alpha` of the fibre whose length along the
/// tendon is `L - L_slack` for a rigid tendon (alpha the pennation angle, 0 without
/// pennation); `F_max f_T` at the fibre's static equilibrium for a compliant one.
pub fn isometric_force(p: &strand_sim::MuscleParams, length: f64) -> f64 {
    if p.compliant_tendon() {
        let fibre = p.equilibrium_fibre_length(length, 1.0);
        p.max_force * p.tendon_force_with_slope(p.tendon_strain_at(length, fibre)).0
    } else {
        p.tension(length / p.rest_length - 1.0, 0.0, 1.0).force
    }
}
