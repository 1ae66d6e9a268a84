//! The compliant ground (`ground.hunt_crossley`): OpenSim's Hunt-Crossley spheres. A puck thrown
//! spinning and sliding onto the ground moves as in the real OpenSim 4.6 package
//! (tools/opensim/hunt_crossley_drop.py, the same puck and spheres with OpenSim's own
//! `HuntCrossleyForce` and its variable-step integrator at accuracy 1e-9); a puck at rest sinks
//! to the depth where the Hertz force carries its weight; the loader's refusals.

use serde_json::{json, Value};
use std::process::Command;
use strand_sim::{step, Model, Workspace};

/// The puck: 10 kg, two spheres (4 and 3 cm) under its ends, thrown at 0.6 m/s forward,
/// 0.5 m/s down, spinning at 1 rad/s, 6 cm above the ground.
fn case() -> Value {
    json!({
        "mass": 10.0, "inertia": 0.05, "position": [0.0, 0.10], "angle": 0.1,
        "velocity": [0.6, -0.5, 1.0],
        "stiffness": 2e6, "dissipation": 1.0, "static_friction": 0.9, "dynamic_friction": 0.8,
        "viscous_friction": 0.6, "transition_velocity": 0.1,
        "spheres": [{"centre": [-0.1, -0.05], "radius": 0.04}, {"centre": [0.1, -0.05], "radius": 0.03}],
        "duration": 0.6, "step": 0.01
    })
}

/// Our model of `case` with time step `h`.
fn puck(case: &Value, h: f64) -> Model {
    let spheres: Vec<Value> = case["spheres"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
        .map(|(k, s)| json!({"name": format!("sphere{k}"), "body": "puck", "centre": s["centre"], "radius": s["radius"]}))
        .collect();
    let model = json!({
        "name": "puck", "timestep": h, "starts_airborne": true, "gravity": [0.0, -9.80665],
        "bodies": [{"name": "puck", "mass": case["mass"], "inertia": case["inertia"], "size": [0.2, 0.02],
                    "position": case["position"], "angle": case["angle"], "velocity": case["velocity"]}],
        "ground": {"friction_body": "puck", "friction_point": [0.0, -0.01], "hunt_crossley": {
            "stiffness": case["stiffness"], "dissipation": case["dissipation"],
            "static_friction": case["static_friction"], "dynamic_friction": case["dynamic_friction"],
            "viscous_friction": case["viscous_friction"], "transition_velocity": case["transition_velocity"],
            "spheres": spheres}}
    });
    Model::from_json_str(&model.to_string()).unwrap()
}

/// `(t, x, y, angle)` every `every` s over `duration` s.
fn simulate(model: &Model, duration: f64, every: f64) -> Vec<[f64; 4]> {
    let mut state = model.initial_state();
    let mut ws = Workspace::new(model);
    let per = (every / model.timestep).round() as usize;
    let n = (duration / every).round() as usize;
    let mut out = vec![[0.0, state.q[0], state.q[1], state.q[2]]];
    for i in 1..=n {
        for _ in 0..per {
            step(model, &mut state, &mut ws, &[]).unwrap();
        }
        out.push([i as f64 * every, state.q[0], state.q[1], state.q[2]]);
    }
    out
}

/// Against OpenSim, at every 0.01 s for 0.6 s (the fall, the impacts of both spheres, sliding to
/// a stop, settling). Measured: at h = 0.5 ms (the imported SCONE models' step) 0.24 mm in x,
/// 0.30 mm in y, 0.0044 rad; at 0.1 ms 0.050 mm, 0.063 mm, 0.0009 rad: first order in h,
/// towards OpenSim's.
#[test]
fn a_puck_thrown_onto_the_ground_moves_as_in_opensim() {
    let Some(python) = super::opensim_curves::opensim_python() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("strand_sim_compliant_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (case_path, out_path) = (dir.join("case.json"), dir.join("opensim.json"));
    std::fs::write(&case_path, case().to_string()).unwrap();
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tools/opensim/hunt_crossley_drop.py"
    );
    let o = Command::new(&python)
        .arg(script)
        .arg(&case_path)
        .arg(&out_path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let theirs: Value = serde_json::from_str(&std::fs::read_to_string(&out_path).unwrap()).unwrap();
    let col = |k: &str| -> Vec<f64> {
        theirs[k]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let (x, y, a) = (col("x"), col("y"), col("angle"));
    for h in [5e-4, 1e-4] {
        let ours = simulate(&puck(&case(), h), 0.6, 0.01);
        assert_eq!(ours.len(), x.len());
        let mut worst = [0.0f64; 3];
        for (i, r) in ours.iter().enumerate() {
            worst[0] = worst[0].max((r[1] - x[i]).abs());
            worst[1] = worst[1].max((r[2] - y[i]).abs());
            worst[2] = worst[2].max((r[3] - a[i]).abs());
        }
        eprintln!(
            "h {h}: worst |dx| {:.6} m, |dy| {:.6} m, |dangle| {:.6} rad",
            worst[0], worst[1], worst[2]
        );
        // 1 mm and 0.01 rad at 0.5 ms, a fifth of that at 0.1 ms (first order).
        let scale = h / 5e-4;
        assert!(
            worst[0] < 1e-3 * scale && worst[1] < 1e-3 * scale,
            "h {h}: {worst:?}"
        );
        assert!(worst[2] < 1e-2 * scale, "h {h}: {worst:?}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// At rest on one sphere the puck sinks until the Hertz force carries its weight:
/// `4/3 k^{3/2} sqrt(R) d^{3/2} = m g`, k = stiffness^{2/3} / 2; no slide, no spin.
#[test]
fn a_puck_at_rest_sinks_to_its_hertz_depth() {
    let mut c = case();
    c["velocity"] = json!([0.0, 0.0, 0.0]);
    c["angle"] = json!(0.0);
    c["spheres"] = json!([{"centre": [0.0, -0.05], "radius": 0.04}]);
    c["position"] = json!([0.0, 0.09]); // the sphere touching the ground
    let model = puck(&c, 5e-4);
    let end = *simulate(&model, 2.0, 0.1).last().unwrap();
    let k = 0.5 * 2e6f64.powf(2.0 / 3.0);
    let weight = 10.0 * 9.80665;
    let depth = (weight / (4.0 / 3.0 * k.powf(1.5) * 0.04f64.sqrt())).powf(2.0 / 3.0);
    let sunk = 0.09 - end[2];
    assert!(
        (sunk - depth).abs() < 1e-6,
        "sank {sunk} m, Hertz depth {depth} m"
    );
    assert!(end[1].abs() < 1e-9 && end[3].abs() < 1e-9, "{end:?}");
}

/// Bad contact parameters are refused, naming the field.
#[test]
fn bad_hunt_crossley_parameters_are_refused_by_name() {
    let base = serde_json::to_value(&puck(&case(), 5e-4).spec).unwrap();
    for (path, value, named) in [
        ("stiffness", json!(0.0), "ground.hunt_crossley.stiffness"),
        (
            "transition_velocity",
            json!(-1.0),
            "ground.hunt_crossley.transition_velocity",
        ),
        ("dissipation", json!(-0.5), "ground.hunt_crossley.dissipation"),
        ("spheres", json!([]), "ground.hunt_crossley.spheres"),
        (
            "spheres",
            json!([{"name": "s", "body": "nobody", "centre": [0, 0], "radius": 0.04}]),
            "ground.hunt_crossley.spheres[0].body",
        ),
        (
            "spheres",
            json!([{"name": "s", "body": "puck", "centre": [0, 0], "radius": 0.0}]),
            "ground.hunt_crossley.spheres[0].radius",
        ),
    ] {
        let mut m = base.clone();
        m["ground"]["hunt_crossley"][path] = value;
        let e = Model::from_json_str(&m.to_string()).unwrap_err().to_string();
        assert!(e.contains(named), "{path}: {e}");
    }
}

/// Takeoff and touchdown on a compliant ground: a puck resting on its sphere is on the ground
/// at the start; thrown up at 1 m/s it takes off at the first step, lands after a flight of
/// 2 v / g (within 10 ms), bounces (the sphere's restitution at c = 1 s/m) and comes to rest
/// on the ground, every takeoff with its touchdown.
#[test]
fn a_puck_thrown_up_takes_off_and_lands() {
    let mut c = case();
    c["angle"] = json!(0.0);
    c["spheres"] = json!([{"centre": [0.0, -0.05], "radius": 0.04}]);
    c["position"] = json!([0.0, 0.09]);
    c["velocity"] = json!([0.0, 1.0, 0.0]);
    let model = puck(&c, 5e-4);
    let mut state = model.initial_state();
    assert!(state.contact.on_ground, "resting on its sphere at the start");
    let mut ws = Workspace::new(&model);
    let mut first_touchdown = None;
    for _ in 0..(1.0 / 5e-4) as usize {
        step(&model, &mut state, &mut ws, &[]).unwrap();
        if state.contact.touchdowns == 1 && first_touchdown.is_none() {
            first_touchdown = state.contact.last_touchdown_time;
        }
    }
    let ct = &state.contact;
    assert_eq!(ct.first_takeoff_time, Some(5e-4), "{ct:?}");
    let flight = first_touchdown.unwrap() - ct.first_takeoff_time.unwrap();
    assert!((flight - 2.0 / 9.80665).abs() < 0.01, "flight {flight} s");
    assert!(
        ct.on_ground && ct.takeoffs == ct.touchdowns && ct.takeoffs >= 1,
        "{ct:?}"
    );
}

/// The loader's start checks of a compliant ground: a sphere on the friction body is required,
/// no sphere may start deeper than half its radius, names are each sphere's own.
#[test]
fn a_compliant_ground_without_a_foot_sphere_or_sunk_is_refused() {
    let base = serde_json::to_value(&puck(&case(), 5e-4).spec).unwrap();
    let two =
        json!({"name": "wall", "mass": 1.0, "inertia": 0.01, "size": [0.1, 0.1], "position": [1.0, 0.5]});
    let mut m = base.clone();
    m["bodies"].as_array_mut().unwrap().push(two);
    m["ground"]["hunt_crossley"]["spheres"] =
        json!([{"name": "s", "body": "wall", "centre": [0, 0], "radius": 0.04}]);
    let e = Model::from_json_str(&m.to_string()).unwrap_err().to_string();
    assert!(
        e.contains("ground.hunt_crossley.spheres") && e.contains("friction body"),
        "{e}"
    );
    let mut m = base.clone();
    m["bodies"][0]["position"] = json!([0.0, 0.06]); // the first sphere 3 cm deep
    m["starts_airborne"] = json!(false);
    let e = Model::from_json_str(&m.to_string()).unwrap_err().to_string();
    assert!(
        e.contains("ground.hunt_crossley.spheres[0]") && e.contains("deep"),
        "{e}"
    );
    let mut m = base;
    m["ground"]["hunt_crossley"]["spheres"][1]["name"] = json!("sphere0");
    let e = Model::from_json_str(&m.to_string()).unwrap_err().to_string();
    assert!(e.contains("ground.hunt_crossley.spheres[1].name"), "{e}");
}
