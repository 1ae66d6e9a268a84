//! Property tests of the step over random valid models and random states: `step()` never
//! panics, and either returns `Ok` with a finite state or an error that leaves the state exactly
//! as it was (the invariant of `ARCHITECTURE.md`).
//!
//! A model is drawn as a recipe (bodies, a joint tree, strands with attached, sliding and free
//! nodes, optional limits, a fixed body, ground contact) and built as a JSON model file, so the
//! whole path file => `Model` => `step` is exercised. Excitations are drawn per step in
//! [-0.2, 1.2] with an occasional NaN (the step clamps them and counts NaN as 0).
//!
//! `PROPTEST_CASES` sets the number of cases (default 96 per property here), `PROPTEST_RNG_SEED`
//! the seed (default: a fixed one, so every run checks the same cases).

use proptest::prelude::*;
use serde_json::{json, Value};
use strand_sim::{step, Model, State, Workspace};

#[derive(Debug, Clone)]
struct BodyR {
    mass: f64,
    inertia: f64,
    size: [f64; 2],
    angle: f64,
}

#[derive(Debug, Clone)]
struct JointR {
    parent: prop::sample::Index,
    parent_anchor: [f64; 2],
    child_anchor: [f64; 2],
    limits: Option<(f64, f64)>,
}

#[derive(Debug, Clone)]
struct NodeR {
    body: prop::sample::Index,
    point: [f64; 2],
    kind: u8,
}

#[derive(Debug, Clone)]
struct MuscleR {
    max_force: f64,
    optimal_length: f64,
    slack_length: f64,
    mass: f64,
    dynamics: bool,
    initial_activation: f64,
    nodes: Vec<NodeR>,
}

#[derive(Debug, Clone)]
struct Recipe {
    bodies: Vec<BodyR>,
    joints: Vec<JointR>,
    muscles: Vec<MuscleR>,
    ground: Option<(prop::sample::Index, usize)>,
    fixed_root: bool,
    lift: f64,
    timestep: f64,
    implicit_strands: bool,
    post_stabilization: bool,
}

fn body() -> impl Strategy<Value = BodyR> {
    (
        0.05..50.0f64,
        1e-4..2.0f64,
        0.02..0.8f64,
        0.01..0.3f64,
        -3.1..3.1f64,
    )
        .prop_map(|(mass, inertia, l, w, angle)| BodyR {
            // Within the loader's plausible densities (strand_sim::model::ANIMAL_DENSITY_RANGE).
            mass: mass.clamp(1.01 * l * w * l.min(w), 4.99e4 * l * w * l.max(w)),
            inertia,
            size: [l, w],
            angle,
        })
}

/// A point of a body as fractions of its size in [-0.5, 0.5].
fn frac() -> impl Strategy<Value = [f64; 2]> {
    [-0.5..0.5f64, -0.5..0.5f64]
}

fn joint() -> impl Strategy<Value = JointR> {
    (
        any::<prop::sample::Index>(),
        frac(),
        frac(),
        prop::option::weighted(0.5, (0.0..1.5f64, 0.0..1.5f64)),
    )
        .prop_map(|(parent, parent_anchor, child_anchor, limits)| JointR {
            parent,
            parent_anchor,
            child_anchor,
            limits,
        })
}

fn muscle() -> impl Strategy<Value = MuscleR> {
    (
        1.0..5000.0f64,
        0.02..0.5f64,
        0.0..0.5f64,
        prop_oneof![Just(0.0), 0.0..0.5f64],
        any::<bool>(),
        0.0..=1.0f64,
        prop::collection::vec(
            (any::<prop::sample::Index>(), frac(), 0u8..3).prop_map(|(body, point, kind)| NodeR {
                body,
                point,
                kind,
            }),
            2..5,
        ),
    )
        .prop_map(
            |(max_force, optimal_length, slack_length, mass, dynamics, initial_activation, nodes)| MuscleR {
                max_force,
                optimal_length,
                slack_length,
                mass,
                dynamics,
                initial_activation,
                nodes,
            },
        )
}

fn recipe() -> impl Strategy<Value = Recipe> {
    (1usize..5).prop_flat_map(|nb| {
        (
            prop::collection::vec(body(), nb),
            prop::collection::vec(joint(), nb - 1),
            prop::collection::vec(muscle(), 0..4),
            prop::option::weighted(0.8, (any::<prop::sample::Index>(), 0usize..5)),
            prop::bool::weighted(0.15),
            0.0..0.05f64,
            prop_oneof![Just(0.0005), 0.0002..0.004f64],
            prop::bool::weighted(0.8),
            prop::bool::weighted(0.8),
        )
            .prop_map(
                |(bodies, joints, muscles, ground, fixed_root, lift, timestep, implicit, stab)| Recipe {
                    bodies,
                    joints,
                    muscles,
                    ground,
                    fixed_root,
                    lift,
                    timestep,
                    implicit_strands: implicit,
                    post_stabilization: stab,
                },
            )
    })
}

fn scaled(b: &BodyR, f: [f64; 2]) -> [f64; 2] {
    [f[0] * b.size[0], f[1] * b.size[1]]
}

/// The model file of a recipe, with the root at height `root_y` and with or without ground.
fn model_json(r: &Recipe, root_y: f64, with_ground: bool) -> Value {
    let nb = r.bodies.len();
    let bodies: Vec<Value> = r
        .bodies
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let mut v = json!({
                "name": format!("b{i}"), "mass": b.mass, "inertia": b.inertia,
                "size": b.size, "angle": b.angle,
            });
            if i == 0 {
                v["position"] = json!([0.0, root_y]);
                if r.fixed_root {
                    v["fixed"] = json!(true);
                }
            }
            v
        })
        .collect();
    let joints: Vec<Value> = r
        .joints
        .iter()
        .enumerate()
        .map(|(k, j)| {
            let child = k + 1;
            let parent = j.parent.index(child);
            let mut v = json!({
                "name": format!("j{child}"), "parent": format!("b{parent}"), "child": format!("b{child}"),
                "parent_anchor": scaled(&r.bodies[parent], j.parent_anchor),
                "child_anchor": scaled(&r.bodies[child], j.child_anchor),
            });
            if let Some((below, above)) = j.limits {
                let rel = r.bodies[child].angle - r.bodies[parent].angle;
                // Within the loader's +-2 pi (rel is within +-6.2: body angles within +-3.1).
                let tau = std::f64::consts::TAU;
                v["limits"] = json!([(rel - below).max(-tau), (rel + above).min(tau)]);
            }
            v
        })
        .collect();
    // Parent of every body in the joint tree (body k + 1 is the child of joint k).
    let parents: Vec<Option<usize>> = (0..nb)
        .map(|b| (b > 0).then(|| r.joints[b - 1].parent.index(b)))
        .collect();
    // The bodies on the chain of joints between bodies a and b (a sliding node elsewhere is
    // refused by the loader: the strand does not cross that body).
    let chain = |a: usize, b: usize| -> Vec<usize> {
        let up = |mut x: usize| {
            let mut v = vec![x];
            while let Some(p) = parents[x] {
                v.push(p);
                x = p;
            }
            v
        };
        let (ua, ub) = (up(a), up(b));
        let common = ua.iter().copied().find(|x| ub.contains(x)).unwrap_or(a);
        ua.iter()
            .copied()
            .take_while(|&x| x != common)
            .chain(ub.iter().copied().take_while(|&x| x != common))
            .chain([common])
            .collect()
    };
    let muscles: Vec<Value> = r
        .muscles
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let n = m.nodes.len();
            let crossed = chain(m.nodes[0].body.index(nb), m.nodes[n - 1].body.index(nb));
            let nodes: Vec<Value> = m
                .nodes
                .iter()
                .enumerate()
                .map(|(k, node)| {
                    let b = node.body.index(nb);
                    let kind = if k == 0 || k + 1 == n {
                        "attached"
                    } else {
                        match ["attached", "sliding", "free"][node.kind as usize] {
                            "sliding" if !crossed.contains(&b) => "attached",
                            kind => kind,
                        }
                    };
                    json!({ "body": format!("b{b}"), "point": scaled(&r.bodies[b], node.point), "kind": kind })
                })
                .collect();
            let mut v = json!({
                "name": format!("m{i}"), "max_force": m.max_force, "optimal_length": m.optimal_length,
                "slack_length": m.slack_length, "mass": m.mass,
                "initial_activation": m.initial_activation, "nodes": nodes,
            });
            if m.dynamics {
                v["activation_dynamics"] = json!({ "tau_act": 0.01, "tau_deact": 0.04 });
            }
            v
        })
        .collect();
    let mut spec = json!({
        "name": "random", "timestep": r.timestep, "bodies": bodies, "joints": joints,
        "muscles": muscles,
        "measures": [ { "name": "top", "body": format!("b{}", nb - 1), "point": [0.0, 0.0] } ],
        "solver": { "implicit_strands": r.implicit_strands, "post_stabilization": r.post_stabilization },
    });
    if let (true, Some((b, corner))) = (with_ground, r.ground) {
        let b = b.index(nb);
        let (hx, hy) = (0.5 * r.bodies[b].size[0], 0.5 * r.bodies[b].size[1]);
        let point = [[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy], [0.0, -hy]][corner];
        spec["ground"] = json!({ "friction_body": format!("b{b}"), "friction_point": point });
        // Lifted by `lift`: the friction body may start in the air.
        spec["starts_airborne"] = json!(true);
    }
    spec
}

/// Lowest corner of any body in the initial pose of `m`.
fn lowest_corner(m: &Model) -> f64 {
    let s = m.initial_state();
    let mut low = f64::INFINITY;
    for (i, b) in m.bodies.iter().enumerate() {
        let [x, y, th] = s.body_pose(i);
        let _ = x;
        let (sn, c) = th.sin_cos();
        for r in b.corners {
            low = low.min(y + sn * r[0] + c * r[1]);
        }
    }
    low
}

/// Build the recipe's model: placed without ground first, then lifted so that the lowest
/// corner is `lift` above the ground.
fn build(r: &Recipe) -> Result<Model, String> {
    let probe = Model::from_json_str(&model_json(r, 0.0, false).to_string()).map_err(|e| e.to_string())?;
    let y = -lowest_corner(&probe) + r.lift + 1e-9;
    let text = model_json(r, y, r.ground.is_some()).to_string();
    Model::from_json_str(&text).map_err(|e| format!("{e}\n{text}"))
}

/// SplitMix64 in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// Step `steps` times under random excitations; check the invariant after every step.
fn run_steps(model: &Model, state: &mut State, seed: u64, steps: usize) -> Result<(), TestCaseError> {
    let mut ws = Workspace::new(model);
    let mut rng = Rng(seed);
    let nm = model.muscles.len();
    for k in 0..steps {
        let exc: Vec<f64> = (0..nm)
            .map(|_| {
                if rng.next() < 0.01 {
                    f64::NAN
                } else {
                    rng.range(-0.2, 1.2)
                }
            })
            .collect();
        let before = state.clone();
        match step(model, state, &mut ws, &exc) {
            Ok(_) => {
                prop_assert!(state.is_finite(), "step {k}: non-finite state {state:?}");
                prop_assert!(state.time.is_finite() && state.time > before.time);
                prop_assert!(state.activation.iter().all(|a| (0.0..=1.0).contains(a)));
            }
            Err(e) => {
                prop_assert_eq!(
                    &*state,
                    &before,
                    "step {} failed ({}) and changed the state",
                    k,
                    e
                );
                return Ok(());
            }
        }
    }
    Ok(())
}

fn cases(default: u32) -> ProptestConfig {
    let n = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default);
    let base = ProptestConfig::default();
    ProptestConfig {
        cases: n,
        max_shrink_iters: 200,
        // The same cases on every run (CI included) unless PROPTEST_RNG_SEED asks for others;
        // the cargo-fuzz targets explore beyond them.
        rng_seed: if std::env::var_os("PROPTEST_RNG_SEED").is_some() {
            base.rng_seed
        } else {
            proptest::test_runner::RngSeed::Fixed(1)
        },
        ..base
    }
}

proptest! {
    #![proptest_config(cases(96))]

    /// Random valid models from their initial state.
    #[test]
    fn step_keeps_random_models_finite_or_fails_cleanly(r in recipe(), seed in any::<u64>()) {
        let model = build(&r).map_err(|e| TestCaseError::fail(format!("generator made an invalid model: {e}")))?;
        let mut state = model.initial_state();
        prop_assert!(state.is_finite());
        run_steps(&model, &mut state, seed, 80)?;
    }

    /// Random states of random models: velocities up to 3 m/s and 20 rad/s, coordinates off the
    /// constraints by up to 5 mm, random activations.
    #[test]
    fn step_keeps_random_states_finite_or_fails_cleanly(
        r in recipe(),
        seed in any::<u64>(),
        v_scale in prop_oneof![Just(0.0), 0.0..1.0f64, Just(1.0)],
        q_noise in prop_oneof![Just(0.0), 0.0..0.005f64],
    ) {
        let model = build(&r).map_err(|e| TestCaseError::fail(format!("generator made an invalid model: {e}")))?;
        let mut state = model.initial_state();
        let mut rng = Rng(seed ^ 0x5eed);
        let nb = model.bodies.len();
        for i in 0..model.n_dof() {
            let (vmax, qmax) = if i < 3 * nb && i % 3 == 2 { (20.0, 0.02) } else { (3.0, 1.0) };
            state.v[i] = v_scale * rng.range(-vmax, vmax);
            if i < 3 * nb && model.bodies[i / 3].fixed.is_none() {
                state.q[i] += q_noise * qmax * rng.range(-1.0, 1.0);
            }
        }
        for a in state.activation.iter_mut() {
            *a = rng.next();
        }
        run_steps(&model, &mut state, seed, 40)?;
    }
}
