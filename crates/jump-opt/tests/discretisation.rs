//! Optima that lived in the discretisation error stay fixed: replayed at half the time step,
//! their jump height moves by less than 2 mm.

use jump_opt::rollout::{JumpProblem, JumpSettings};
use std::sync::Arc;
use strand_sim::{observe, Model, ModelSpec};

fn model_at(name: &str, h: f64) -> Model {
    let path = format!("{}/../../models/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let mut spec: ModelSpec = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    spec.timestep = h;
    Model::from_spec(spec).unwrap()
}

fn fixture(file: &str) -> (JumpSettings, serde_json::Value) {
    let path = format!("{}/tests/fixtures/{file}", env!("CARGO_MANIFEST_DIR"));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    (
        serde_json::from_value(v["settings"].clone()).unwrap(),
        v["best_params"].clone(),
    )
}

fn params(model: &Model, best: &serde_json::Value) -> Vec<f64> {
    model
        .muscles
        .iter()
        .flat_map(|m| {
            best[&m.name]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
        })
        .collect()
}

/// The ostrich optimum of the engine before the force-velocity re-linearisation: its
/// gastrocnemius rang over its sliding node at h = 0.5 ms (one side near 300 N, the other
/// near 12 kN) and the jump was 62 mm higher than at 1 ms.
#[test]
fn ostrich_optimum_that_rode_a_ringing_strand_converges_in_h() {
    let (settings, best) = fixture("ostrich_gas_ringing.json");
    let mut heights = Vec::new();
    let mut worst_gap = 0.0f64;
    for h in [5e-4, 2.5e-4] {
        let model = Arc::new(model_at("ostrich", h));
        let gas = model.muscle_index("GAS").unwrap();
        let fmax = model.muscles[gas].params.max_force;
        let x = params(&model, &best);
        let p = JumpProblem::new(model.clone(), settings.clone()).unwrap();
        let mut ws = strand_sim::Workspace::new(&model);
        let mut seg_ws = strand_sim::Workspace::new(&model);
        let r = p
            .rollout_with(&x, &mut ws, |f| {
                if h == 5e-4 {
                    let s = observe::segments(&model, f.state, &mut seg_ws);
                    let g: Vec<_> = s.iter().filter(|s| s.muscle == gas).collect();
                    worst_gap = worst_gap.max((g[0].tension - g[1].tension).abs() / fmax);
                }
            })
            .unwrap();
        heights.push(r.height_m);
    }
    // Measured: H 1.93636 / 1.93783 m (1.47 mm apart), largest gap 0.18 max_force (during the
    // landing's impact). With one linearisation per step: 1.99725 / 1.93795 m (59 mm) and a gap
    // of 1.40 max_force.
    let dh = (heights[0] - heights[1]).abs();
    assert!(
        dh < 2e-3,
        "H {heights:?}: moves {:.2} mm when h is halved",
        dh * 1e3
    );
    assert!(
        worst_gap < 0.5,
        "tension gap across GAS's node reached {worst_gap} x max_force"
    );
}
