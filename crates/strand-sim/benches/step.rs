//! Step-time benchmarks of strand-sim (criterion).
//!
//! `cargo bench -p strand-sim` runs, at h = 0.5 ms:
//! * `human/step`: one step of `models/human-calibrated.json` from a mid-motion state (0.2 s under 0.3
//!   excitation on every muscle, so ground contacts and the friction joint are active); the state
//!   is cloned before every iteration (outside the timing) so each sample times the same step;
//! * `human/rollout_1s`: 2000 steps from the initial state under the same excitation;
//! * `human/step_clarabel`: the step of `human/step` with the reference solver only;
//! * `ostrich/step`, `ostrich/rollout_1s`, `fish/step`, `fish/rollout_1s`: the same for the
//!   other built-in models;
//! * `scaling_muscles/{8,16,32,64}`: one step of a generated 4-body planar chain with that many
//!   muscles; `scaling_bodies/{2,4,8,16,32}`: chains of that many bodies, 2 muscles per joint;
//! * `scaling_fish/{4,8,16,32}`: a many-segment fish lying on the ground (`fish_chain`), two
//!   muscles with a sliding node per joint;
//! * `kkt_{chain,fish}_{range,sparse}/{4,8,16,32}`: the chains and fish of those sizes with the
//!   range-space and the sparse KKT method each (the `scaling_*` groups use the model's
//!   default, `KktMethod::for_dofs`).
//!
//! Before the timings each case prints one line to stderr with its size and what the solver did
//! (fast path / Clarabel fallback counts), which docs/PERFORMANCE.md quotes. With
//! `STRAND_BENCH_DUMP=<dir>` the generated chain models are also written there as JSON (to profile
//! them with `cargo run --release -p strand-sim --example run_model -- <file> 1.0 0.3`).
//! `tools/perf/plot_scaling.py` turns `target/criterion/scaling_*` into docs/perf_scaling.svg.

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion};
use serde_json::{json, Value};
use std::f64::consts::FRAC_PI_2;
use std::hint::black_box;
use std::time::Duration;
use strand_sim::{observe, step, KktMethod, Model, ModelSpec, SolverMode, State, Workspace};

const HUMAN_JSON: &str = include_str!("../../../models/human-calibrated.json");
const OSTRICH_JSON: &str = include_str!("../../../models/ostrich.json");
const FISH_JSON: &str = include_str!("../../../models/fish.json");
/// Excitation on every muscle, all benchmarks.
const EXCITATION: f64 = 0.3;
/// Simulated warm-up before a single-step benchmark, s.
const WARMUP: f64 = 0.2;

/// Step `state` for `seconds` under a constant excitation; panics on a step error.
fn advance(model: &Model, state: &mut State, ws: &mut Workspace, u: &[f64], seconds: f64) {
    let n = (seconds / model.timestep).round() as usize;
    for k in 0..n {
        if let Err(e) = step(model, state, ws, u) {
            panic!("model \"{}\": step {k} failed: {e}", model.name());
        }
    }
}

/// One line of solver statistics for stderr.
fn describe(ws: &Workspace) -> String {
    let s = ws.stats();
    format!(
        "{} steps, fast {} / fallback {} ({:.2}% fallback), {:.2} active-set iterations per fast step, \
         {:.1}% of steps projected (post-stabilisation)",
        s.steps,
        s.fast_path,
        s.fallbacks,
        100.0 * s.fallbacks as f64 / s.steps.max(1) as f64,
        s.active_set_iterations as f64 / s.fast_path.max(1) as f64,
        100.0 * s.projections as f64 / s.steps.max(1) as f64
    )
}

/// The mid-motion state: `WARMUP` seconds from the initial state.
fn mid_motion(model: &Model, u: &[f64]) -> State {
    let mut state = model.initial_state();
    let mut ws = Workspace::new(model);
    advance(model, &mut state, &mut ws, u, WARMUP);
    state
}

/// Time one step from `state` (cloned per iteration, outside the timing) with `ws`.
fn bench_step(b: &mut criterion::Bencher<'_>, model: &Model, state: &State, ws: &mut Workspace, u: &[f64]) {
    b.iter_batched_ref(
        || state.clone(),
        |s| step(model, black_box(s), ws, black_box(u)).expect("step"),
        BatchSize::SmallInput,
    );
}

fn human(c: &mut Criterion) {
    builtin(c, "human-calibrated", HUMAN_JSON, true);
}

fn ostrich(c: &mut Criterion) {
    builtin(c, "ostrich", OSTRICH_JSON, false);
}

fn fish(c: &mut Criterion) {
    builtin(c, "fish", FISH_JSON, false);
}

/// The group `name` of a built-in model: `step` from the mid-motion state, `rollout_1s` from
/// the initial state, and with `clarabel` also `step_clarabel`.
fn builtin(c: &mut Criterion, name: &str, json: &str, clarabel: bool) {
    let model = Model::from_json_str(json).unwrap_or_else(|e| panic!("models/{name}.json: {e}"));
    let u = vec![EXCITATION; model.muscles.len()];
    let h = model.timestep;
    let steps_1s = (1.0 / h).round() as usize;

    // One-off statistics of the 1 s rollout (the benchmark below repeats exactly this).
    {
        let mut state = model.initial_state();
        let mut ws = Workspace::new(&model);
        advance(&model, &mut state, &mut ws, &u, 1.0);
        let com = observe::center_of_mass(&model, &state);
        eprintln!(
            "[{name}] n_dof {}, {} muscles; 1 s rollout at h = {} ms, u = {EXCITATION}: {}; \
             on ground {}, com ({:.3}, {:.3}) m",
            model.n_dof(),
            model.muscles.len(),
            1e3 * h,
            describe(&ws),
            state.contact.on_ground,
            com[0],
            com[1]
        );
    }
    let mid = mid_motion(&model, &u);
    eprintln!(
        "[{name}] mid-motion state at t = {:.3} s: {} active inequality rows {:?}, friction pin {}",
        mid.time,
        mid.active_rows.len(),
        mid.active_rows,
        mid.contact.pin_x.is_some()
    );

    let mut g = c.benchmark_group(name);
    g.warm_up_time(Duration::from_secs(1));

    g.sample_size(100).measurement_time(Duration::from_secs(5));
    let mut ws = Workspace::new(&model);
    g.bench_function("step", |b| bench_step(b, &model, &mid, &mut ws, &u));
    if ws.stats().steps > 0 {
        eprintln!("[{name}/step] {}", describe(&ws));
    }

    g.sample_size(20).measurement_time(Duration::from_secs(5));
    let s0 = model.initial_state();
    let mut ws = Workspace::new(&model);
    g.bench_function("rollout_1s", |b| {
        b.iter_batched_ref(
            || s0.clone(),
            |s| {
                for _ in 0..steps_1s {
                    step(&model, s, &mut ws, black_box(&u)).expect("step");
                }
                s.q[1]
            },
            BatchSize::SmallInput,
        )
    });
    if ws.stats().steps > 0 {
        eprintln!("[{name}/rollout_1s] {}", describe(&ws));
    }

    if clarabel {
        g.sample_size(20).measurement_time(Duration::from_secs(3));
        let mut ws = Workspace::new(&model);
        ws.set_solver_mode(SolverMode::Clarabel);
        g.bench_function("step_clarabel", |b| bench_step(b, &model, &mid, &mut ws, &u));
        if ws.stats().steps > 0 {
            eprintln!("[{name}/step_clarabel] {}", describe(&ws));
        }
    }
    g.finish();
}

/// A generated planar chain standing on the ground: a foot (0.2 x 0.05 m box, friction joint at
/// its toe) and `n_bodies - 1` links stacked on hinges (zig-zag +-0.1 rad about vertical, total
/// height 1.8 m, 60 kg), every body a contact body, joint limits on every hinge. Muscle `i`
/// spans joint `i % n_joints` on the front (even rounds) or back (odd rounds) with attachment
/// offsets from a golden-ratio sequence; every third round is biarticular (spans two joints)
/// where possible, and every fourth muscle has a sliding node just past its (first) joint.
/// Tendon slack and optimal fibre lengths give l~ = 1 in the initial pose; F_max = 8000 N
/// times joints / muscles; 8 kg of muscle in total.
fn chain(n_bodies: usize, n_muscles: usize) -> Model {
    assert!(n_bodies >= 2 && n_muscles >= 1);
    let nl = n_bodies - 1;
    let nj = nl;
    let len = 1.8 / nl as f64;
    let thick = 0.08;
    let link_mass = 60.0 / nl as f64;
    let foot_anchor = [-0.04, 0.025];
    let mut bodies = vec![json!({
        "name": "b0", "mass": 2.0, "inertia": 2.0 * (0.2f64.powi(2) + 0.05f64.powi(2)) / 12.0,
        "size": [0.2, 0.05], "angle": 0.0, "position": [0.0, 0.025]
    })];
    let mut joints = Vec::new();
    for k in 1..n_bodies {
        let sign = [1.0, -1.0][k % 2];
        bodies.push(json!({
            "name": format!("b{k}"), "mass": link_mass,
            "inertia": link_mass * (len * len + thick * thick) / 12.0,
            "size": [len, thick], "angle": FRAC_PI_2 + 0.1 * sign
        }));
        let (parent_anchor, limits) = if k == 1 {
            (foot_anchor, [FRAC_PI_2 - 0.9, FRAC_PI_2 + 0.9])
        } else {
            ([0.5 * len, 0.0], [-1.2, 1.2])
        };
        joints.push(json!({
            "name": format!("j{}", k - 1), "parent": format!("b{}", k - 1), "child": format!("b{k}"),
            "parent_anchor": parent_anchor, "child_anchor": [-0.5 * len, 0.0], "limits": limits
        }));
    }
    // Attachment point on body `b`, `along` metres from the joint end (`distal`: the end that
    // is the parent side of the next joint), on `side` (+1 front, -1 back), `lift` m further out.
    let point = |b: usize, distal: bool, along: f64, side: f64, lift: f64| -> [f64; 2] {
        if b == 0 {
            [foot_anchor[0] + side * (0.02 + along), 0.02 + lift]
        } else if distal {
            [0.5 * len - along, side * (0.5 * thick + lift)]
        } else {
            [-0.5 * len + along, side * (0.5 * thick + lift)]
        }
    };
    let golden = 0.618_033_988_749_894_9_f64;
    let mut muscles = Vec::new();
    for i in 0..n_muscles {
        let j = i % nj;
        let round = i / nj;
        let side = [1.0, -1.0][round % 2];
        let f1 = (golden * (i as f64 + 1.0)).fract();
        let f2 = (golden * (i as f64 + 1.0) * 1.7).fract();
        let biarticular = round % 3 == 2 && j + 1 < nj;
        let (p, c) = (j, if biarticular { j + 2 } else { j + 1 });
        let origin = point(
            p,
            true,
            if p == 0 {
                0.04 * f1
            } else {
                (0.25 + 0.5 * f1) * len
            },
            side,
            0.0,
        );
        let insertion = point(c, false, (0.2 + 0.3 * f2) * len, side, 0.0);
        let mut nodes = vec![json!({ "body": format!("b{p}"), "point": origin })];
        if i % 4 == 3 {
            let pulley = point(j + 1, false, 0.1 * len, side, 0.02);
            nodes.push(json!({ "body": format!("b{}", j + 1), "point": pulley, "kind": "sliding" }));
        }
        nodes.push(json!({ "body": format!("b{c}"), "point": insertion }));
        muscles.push(json!({
            "name": format!("m{i}"), "max_force": 8000.0 * nj as f64 / n_muscles as f64,
            "optimal_length": 0.1, "slack_length": 0.1, "mass": 8.0 / n_muscles as f64,
            "nodes": nodes
        }));
    }
    let names: Vec<String> = (0..n_bodies).map(|k| format!("b{k}")).collect();
    fitted(json!({
        "name": format!("chain_{n_bodies}b_{n_muscles}m"),
        "source": "generated by crates/strand-sim/benches/step.rs (benchmark only)",
        "bodies": bodies, "joints": joints,
        "ground": { "friction_body": "b0", "friction_point": [0.1, -0.025], "contact_bodies": names },
        "muscles": muscles
    }))
}

/// A many-segment fish lying on its side on the ground: `n_bodies` boxes in a row along x
/// (0.5 m and 2 kg in all, 6 cm wide), hinges limited to +-60 degrees, and on each joint an
/// upper and a lower muscle from the parent's flank over a sliding node at the parent's flank
/// corner to the child's flank (as `models/fish.json`'s M1/M2), every body a contact body, the
/// friction joint at the tail's bottom-left corner: the long chain of issue 15's scaling target.
fn fish_chain(n_bodies: usize) -> Model {
    assert!(n_bodies >= 2);
    let len = 0.5 / n_bodies as f64;
    let (w, mass) = (0.06, 2.0 / n_bodies as f64);
    let y = 0.5 * w;
    let bodies: Vec<Value> = (0..n_bodies)
        .map(|k| {
            let mut b = json!({
                "name": format!("s{k}"), "mass": mass, "inertia": mass * (len * len + w * w) / 12.0,
                "size": [len, w], "angle": 0.0
            });
            if k == 0 {
                b["position"] = json!([0.0, y]);
            }
            b
        })
        .collect();
    let joints: Vec<Value> = (1..n_bodies)
        .map(|k| {
            json!({
                "name": format!("j{}", k - 1), "parent": format!("s{}", k - 1), "child": format!("s{k}"),
                "parent_anchor": [0.5 * len, 0.0], "child_anchor": [-0.5 * len, 0.0], "limits": [-1.05, 1.05]
            })
        })
        .collect();
    let mut muscles = Vec::new();
    for j in 0..n_bodies - 1 {
        for (side, sgn) in [("up", 1.0), ("low", -1.0)] {
            let nodes = json!([
                { "body": format!("s{j}"), "point": [-0.1 * len, sgn * y] },
                { "body": format!("s{j}"), "point": [0.5 * len, sgn * y], "kind": "sliding" },
                { "body": format!("s{}", j + 1), "point": [0.1 * len, sgn * y] }
            ]);
            muscles.push(json!({
                "name": format!("m{j}_{side}"), "max_force": 400.0, "optimal_length": 0.1,
                "slack_length": 0.1, "mass": 0.2 / n_bodies as f64, "nodes": nodes
            }));
        }
    }
    let names: Vec<String> = (0..n_bodies).map(|k| format!("s{k}")).collect();
    fitted(json!({
        "name": format!("fish_{n_bodies}s"),
        "source": "generated by crates/strand-sim/benches/step.rs (benchmark only)",
        "bodies": bodies, "joints": joints,
        "ground": { "friction_body": "s0", "friction_point": [-0.5 * len, -y], "contact_bodies": names },
        "muscles": muscles
    }))
}

/// The model of a generated spec with L_opt and L_slack fitted to the initial path length P0
/// (l~ = (P0 - L_slack) / L_opt = 1); with `STRAND_BENCH_DUMP` set, also written there as JSON.
fn fitted(spec: Value) -> Model {
    let mut spec: ModelSpec = serde_json::from_value(spec).expect("generated spec");
    let model = Model::from_spec(spec.clone()).expect("generated model");
    let s0 = model.initial_state();
    for (i, m) in spec.muscles.iter_mut().enumerate() {
        let p0 = observe::muscle_length(&model, &s0, i);
        m.optimal_length = 0.35 * p0;
        m.slack_length = 0.65 * p0;
    }
    let model = Model::from_spec(spec).expect("generated model");
    if let Some(dir) = std::env::var_os("STRAND_BENCH_DUMP") {
        // For profiling with the run_model example: write the generated model as JSON.
        let path = std::path::Path::new(&dir).join(format!("{}.json", model.name()));
        let json = serde_json::to_string_pretty(&model.spec).expect("serialise generated spec");
        std::fs::write(&path, json).unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
    }
    model
}

fn scaling_case(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    param: usize,
    model: &Model,
) {
    scaling_case_with(g, param, model, KktMethod::for_dofs(model.n_dof()));
}

/// [`scaling_case`] with the KKT method `kkt` (the model's default: `KktMethod::for_dofs`).
fn scaling_case_with(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    param: usize,
    model: &Model,
    kkt: KktMethod,
) {
    let u = vec![EXCITATION; model.muscles.len()];
    let mut ws = Workspace::new(model);
    ws.set_kkt_method(model, kkt);
    // The warm-up runs lazily, on the first call (criterion calls the closure once per sample,
    // and not at all when the benchmark is filtered out).
    let mut mid: Option<State> = None;
    g.bench_function(BenchmarkId::from_parameter(param), |b| {
        let state = mid.get_or_insert_with(|| {
            let mut state = model.initial_state();
            let mut warm_ws = Workspace::new(model);
            advance(model, &mut state, &mut warm_ws, &u, WARMUP);
            eprintln!(
                "[{}] n_dof {}, {} bodies, {} muscles, {} segments, KKT {kkt:?}; warm-up {} s: {}; active rows at t: {}",
                model.name(),
                model.n_dof(),
                model.bodies.len(),
                model.muscles.len(),
                model.n_segments(),
                WARMUP,
                describe(&warm_ws),
                state.active_rows.len()
            );
            state
        });
        bench_step(b, model, state, &mut ws, &u)
    });
    if ws.stats().steps > 0 {
        eprintln!("[{} benched step] {}", model.name(), describe(&ws));
    }
}

fn scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("scaling_muscles");
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .sample_size(40);
    for nm in [8, 16, 32, 64] {
        scaling_case(&mut g, nm, &chain(4, nm));
    }
    g.finish();
    let mut g = c.benchmark_group("scaling_bodies");
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .sample_size(40);
    for nb in [2, 4, 8, 16, 32] {
        scaling_case(&mut g, nb, &chain(nb, 2 * (nb - 1)));
    }
    g.finish();
    let mut g = c.benchmark_group("scaling_fish");
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .sample_size(40);
    for nb in [4, 8, 16, 32] {
        scaling_case(&mut g, nb, &fish_chain(nb));
    }
    g.finish();
    // Both KKT methods on every size (the default groups above take the faster one).
    for (name, sizes, make) in [
        (
            "kkt_chain",
            [4, 8, 16, 32],
            (|nb| chain(nb, 2 * (nb - 1))) as fn(usize) -> Model,
        ),
        ("kkt_fish", [4, 8, 16, 32], fish_chain as fn(usize) -> Model),
    ] {
        for (method, tag) in [(KktMethod::RangeSpace, "range"), (KktMethod::SparseLdl, "sparse")] {
            let mut g = c.benchmark_group(format!("{name}_{tag}"));
            g.warm_up_time(Duration::from_millis(500))
                .measurement_time(Duration::from_secs(3))
                .sample_size(40);
            for nb in sizes {
                scaling_case_with(&mut g, nb, &make(nb), method);
            }
            g.finish();
        }
    }
}

criterion_group!(benches, human, ostrich, fish, scaling);
criterion_main!(benches);
