//! Forward dynamics against OpenSim 4.6: every built-in model, and SCONE's Human0914 as
//! imported (translating knees, moving and conditional path points), with its pelvis (trunk) welded
//! to the ground and its joints mid-range, no ground contact, no joint limits (ours are hard
//! constraints, the export's CoordinateLimitForces: they differ by design), massless strands
//! and Millard's curves, under fixed
//! excitations for 0.5 s, in our engine and in OpenSim's forward simulation of its export
//! (`tools/osim/forward.py`): every coordinate within 1 degree of OpenSim's at half the
//! models' time step while OpenSim's motion stays inside the model's joint ranges, and over
//! the whole run (which swings far beyond them) within 1 degree and closer than at their time
//! step (the difference is our first-order integrator's discretisation error), except where a
//! path folds beyond the ranges (`FOLDS_BEYOND_RANGE`: reported, not held).
//!
//! The Python is `JUMP_OPENSIM_PYTHON` (else `python3`). Without the `opensim` package the
//! test says so and passes, unless `JUMP_REQUIRE_OPENSIM=1`, where it fails.

mod common;

use common::{builtin, repo};
use jump_osim::{export, CoordinateKind, Tree};
use jump_tests::opensim_python;
use jump_tests::TempDir;
use serde_json::Value;
use std::process::Command;
use std::sync::Arc;
use strand_sim::spec::ModelSpec;
use strand_sim::{Model, Simulator};

/// Coordinate tolerance, degrees.
const ANGLE_TOL_DEG: f64 = 1.0;
/// Simulated time, s.
const T_END: f64 = 0.5;
/// Comparison interval, s.
const SAMPLE: f64 = 0.01;
/// Our time step for the comparison, s: half the built-in models' 0.5 ms.
const FINE_STEP: f64 = 0.00025;

/// Our run of `model` at time step `h` under excitations `u` against OpenSim's coordinates
/// `theirs` (per coordinate, every `SAMPLE` s): at each sample the largest difference
/// (degrees) and where.
fn differences(
    name: &str,
    model: &Model,
    tree: &Tree,
    u: &[f64],
    h: f64,
    theirs: &[Vec<f64>],
) -> Vec<(f64, String)> {
    let mut spec = model.spec.clone();
    spec.timestep = h;
    let model = Arc::new(Model::from_spec(spec).unwrap());
    let mut sim = Simulator::new(model.clone());
    let steps_per_sample = (SAMPLE / h).round() as usize;
    let samples = (T_END / SAMPLE).round() as usize;
    let mut out = Vec::with_capacity(samples + 1);
    for s in 0..=samples {
        if s > 0 {
            for _ in 0..steps_per_sample {
                sim.step(u)
                    .unwrap_or_else(|e| panic!("{name} at {} s: {e}", sim.state().time));
            }
        }
        let q = &sim.state().q;
        let (mut worst, mut worst_at) = (0.0f64, String::new());
        for (c, t) in tree.coordinates.iter().zip(theirs) {
            let CoordinateKind::Hinge(j) = c.kind else {
                panic!(
                    "{name}: a welded model has hinge coordinates only, not {}",
                    c.name
                )
            };
            let joint = &model.joints[j];
            let ours = q[3 * joint.child + 2] - q[3 * joint.parent + 2];
            let d = (ours - t[s]).abs().to_degrees();
            if d > worst {
                worst = d;
                worst_at = format!(
                    "{} at {:.2} s: ours {:.2} deg, OpenSim {:.2} deg",
                    c.name,
                    s as f64 * SAMPLE,
                    ours.to_degrees(),
                    t[s].to_degrees()
                );
            }
        }
        out.push((worst, worst_at));
    }
    out
}

/// The largest of `differences` (the first where it is largest).
fn largest(differences: &[(f64, String)]) -> (f64, String) {
    differences
        .iter()
        .fold((0.0, String::new()), |w, d| if d.0 > w.0 { d.clone() } else { w })
}

/// `spec` with the tree re-rooted at body `root`, which is welded to the ground where it
/// starts, every joint in the middle of its range: the bodies in breadth-first order from it (the others placed by their joints), a
/// joint met from its child reversed (parent and child, anchors swapped, limits negated: its
/// angle is minus the original's).
fn welded_at(spec: &ModelSpec, root: &str) -> ModelSpec {
    let model = Model::from_spec(spec.clone()).unwrap();
    let q0 = model.initial_state().q;
    let r = model.body_index(root).unwrap();
    let mut order = vec![r];
    let mut joints = Vec::new();
    let mut k = 0;
    while k < order.len() {
        let b = &spec.bodies[order[k]].name;
        for j in &spec.joints {
            let (near, far) = (j.parent == *b, j.child == *b);
            let other = if near { &j.child } else { &j.parent };
            let oi = model.body_index(other).unwrap();
            if !(near || far) || order.contains(&oi) {
                continue;
            }
            let mut j = j.clone();
            if far {
                std::mem::swap(&mut j.parent, &mut j.child);
                std::mem::swap(&mut j.parent_anchor, &mut j.child_anchor);
                j.limits = j.limits.map(|[lo, hi]| [-hi, -lo]);
            }
            joints.push(j);
            order.push(oi);
        }
        k += 1;
    }
    // Every joint in the middle of its range (far from the limits, which differ by design:
    // hard constraints here, CoordinateLimitForces there).
    let mut angle: Vec<f64> = (0..spec.bodies.len()).map(|b| q0[3 * b + 2]).collect();
    for j in &joints {
        let (p, c) = (
            model.body_index(&j.parent).unwrap(),
            model.body_index(&j.child).unwrap(),
        );
        let [lo, hi] = j.limits.unwrap_or([0.0, 0.0]);
        angle[c] = angle[p] + 0.5 * (lo + hi);
    }
    let mut out = spec.clone();
    out.bodies = order
        .iter()
        .map(|&b| {
            let mut body = spec.bodies[b].clone();
            body.angle = angle[b];
            body.position = (b == r).then(|| [q0[3 * b], q0[3 * b + 1]]);
            body.fixed = b == r;
            body
        })
        .collect();
    out.joints = joints;
    out
}

/// The variant compared: welded at `root` with every joint mid-range, no ground, no joint
/// limits, massless strands with Millard's curves, each muscle starting at its excitation.
fn variant(name: &str, source: &ModelSpec, root: &str, excitation: &[f64]) -> Model {
    let mut spec = welded_at(source, root);
    spec.ground = None;
    // Welded, it stands on nothing: not a standing jump (human-full is one).
    spec.standing = false;
    // No joint limits: ours are hard constraints, the export's CoordinateLimitForces.
    for j in &mut spec.joints {
        j.limits = None;
    }
    for (m, u) in spec.muscles.iter_mut().zip(excitation) {
        m.mass = 0.0;
        m.curves = "millard2012".into();
        m.initial_activation = *u;
    }
    Model::from_spec(spec).unwrap_or_else(|e| panic!("{name} welded at {root}: {e}"))
}

/// How far a hinge may leave its joint range in OpenSim's run and still count as inside it,
/// degrees.
const RANGE_SLACK_DEG: f64 = 1.0;
/// The shortest stretch inside the joint ranges a comparison may have, s.
const MIN_IN_RANGE: f64 = 0.1;
/// Models whose full run is reported, not held to the tolerance: beyond their joint ranges
/// (the comparison has no joint limits) a strand's path folds where the model is not meant
/// to go. The built-in human's vasti (and so the human-full's) pass over a sliding node at the
/// femoral condyles; with the knee hyperextended by 15-37 deg, far past its 3 deg limit, their
/// insertion comes within 2 mm of that node, the short side reaches its material floor
/// (`min_segment_fraction`) and goes slack, while OpenSim's via point at the same place keeps
/// pulling (docs/VALIDATION.md, issue 28, "forward dynamics"). Inside the ranges they are held
/// to the tolerance as every model is.
const FOLDS_BEYOND_RANGE: [&str; 2] = ["human", "human-full"];

/// The last sample at which every hinge of OpenSim's run `theirs` is inside its joint range
/// in `welded` (the variant's joints, ordered from the welded body out, with their limits),
/// give or take `RANGE_SLACK_DEG`.
fn in_range_until(welded: &ModelSpec, tree: &Tree, theirs: &[Vec<f64>]) -> usize {
    let samples = theirs[0].len();
    let out = |k: usize| {
        tree.coordinates.iter().zip(theirs).any(|(c, t)| {
            let CoordinateKind::Hinge(j) = c.kind else {
                return false;
            };
            welded.joints[j]
                .limits
                .is_some_and(|[lo, hi]| (lo - t[k]).max(t[k] - hi).to_degrees() > RANGE_SLACK_DEG)
        })
    };
    (0..samples)
        .find(|&k| out(k))
        .map_or(samples - 1, |k| k.saturating_sub(1))
}

#[test]
fn welded_models_under_fixed_excitations_move_as_in_opensims_forward_simulation() {
    let Some(python) = opensim_python() else {
        return;
    };
    let dir = TempDir::new("osim_forward");
    let mut table = Vec::new();
    let mut failures = Vec::new();
    // SCONE's Human0914 as `jump import` reads it (OpenSim 4.6's conversion of the tutorial's
    // model): its knees translate with their angle (CustomJoints of SimmSplines), its vasti
    // insert through MovingPathPoints and three muscles pass ConditionalPathPoints.
    let human0914 = jump_osim::import::import_osim_file(&common::human0914_fixture())
        .unwrap()
        .spec;
    for (name, root) in [
        ("human", "trunk"),
        ("human-calibrated", "trunk"),
        ("human-full", "pelvis"),
        ("ostrich", "trunk"),
        ("fish", "body"),
        ("Human0914", "pelvis"),
    ] {
        let source = if name == "Human0914" {
            human0914.clone()
        } else {
            builtin(name).spec.clone()
        };
        let n = source.muscles.len();
        // Fixed excitations spread over [0.02, 0.12].
        let u: Vec<f64> = (0..n)
            .map(|i| 0.02 + 0.1 * ((i as f64 * 0.618_034) % 1.0))
            .collect();
        let model = Arc::new(variant(name, &source, root, &u));
        let tree = Tree::of(&model).unwrap();
        let osim = dir.join(&format!("{name}.osim"));
        std::fs::write(&osim, export(&model).unwrap().xml).unwrap();
        let excitations: serde_json::Map<String, Value> = model
            .muscles
            .iter()
            .zip(&u)
            .map(|(m, x)| (m.name.clone(), Value::from(*x)))
            .collect();
        let u_file = dir.join(&format!("{name}-excitations.json"));
        std::fs::write(&u_file, Value::Object(excitations).to_string()).unwrap();
        let out_file = dir.join(&format!("{name}-forward.json"));
        let o = Command::new(&python)
            .arg(repo().join("tools/osim/forward.py"))
            .arg(&osim)
            .arg(&u_file)
            .args([T_END.to_string(), SAMPLE.to_string()])
            .arg(&out_file)
            .output()
            .expect("running tools/osim/forward.py");
        assert!(
            o.status.success(),
            "forward.py on {name} failed:\n{}\n{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        let os: Value = serde_json::from_str(&std::fs::read_to_string(&out_file).unwrap()).unwrap();
        let theirs: Vec<Vec<f64>> = tree
            .coordinates
            .iter()
            .map(|c| {
                os["coordinates"][&c.name]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect();
        let travel = theirs
            .iter()
            .zip(&tree.coordinates)
            .flat_map(|(t, c)| t.iter().map(move |x| (x - c.default).abs().to_degrees()))
            .fold(0.0, f64::max);
        // At the model's time step and at half of it: the difference is our first-order
        // integrator's discretisation error, which halves with the step. Over the whole run
        // and over its stretch inside the joint ranges.
        let in_range = in_range_until(&welded_at(&source, root), &tree, &theirs);
        let (coarse, _) = largest(&differences(name, &model, &tree, &u, model.timestep, &theirs));
        let fine_run = differences(name, &model, &tree, &u, FINE_STEP, &theirs);
        let (fine, fine_at) = largest(&fine_run);
        let (inside, inside_at) = largest(&fine_run[..=in_range]);
        let t_in = in_range as f64 * SAMPLE;
        let folds = FOLDS_BEYOND_RANGE.contains(&name);
        if inside >= ANGLE_TOL_DEG {
            failures.push(format!(
                "{name}: inside the joint ranges (to {t_in:.2} s) the largest difference at h = {FINE_STEP} s is {inside:.3} deg ({inside_at})"
            ));
        }
        if folds {
            if t_in < MIN_IN_RANGE {
                failures.push(format!(
                    "{name}: OpenSim's run leaves the joint ranges at {t_in:.2} s, before {MIN_IN_RANGE} s: too short a comparison"
                ));
            }
        } else {
            if fine >= ANGLE_TOL_DEG {
                failures.push(format!(
                    "{name}: at h = {FINE_STEP} s the largest difference is {fine:.3} deg ({fine_at})"
                ));
            }
            if fine >= 0.75 * coarse {
                failures.push(format!(
                    "{name}: halving the step should shrink the difference, {coarse:.3} -> {fine:.3} deg"
                ));
            }
        }
        table.push(format!(
            "{name} (welded at {root}): {} coordinates over {T_END} s, largest excursion {travel:.1} deg: largest difference {fine:.3} deg at h = {FINE_STEP} s ({fine_at}; tolerance {ANGLE_TOL_DEG} deg{}), {coarse:.3} deg at h = {} s; inside the joint ranges (to {t_in:.2} s) {inside:.3} deg ({inside_at})",
            tree.coordinates.len(),
            if folds { ", reported: its path folds beyond its joint ranges" } else { "" },
            model.timestep
        ));
    }
    for line in &table {
        println!("{line}");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
