//! The exact active-set fast path against Clarabel on states of real jumps of the three
//! built-in models (the human with its compliant tendons, the ostrich and the fish with rigid
//! ones): states are sampled along a rollout driven by optimised activations, through stance,
//! takeoff and flight, and from each the same step is solved by both solvers
//! (`SolverMode::FastOnly` and `SolverMode::Clarabel`).

use jump_opt::rollout::{JumpProblem, JumpSettings};
use std::sync::Arc;
use strand_sim::{step, Model, SolverMode, State, Workspace};

/// `jump optimize human --seed 1` (default settings), the countermovement jump of
/// docs/VALIDATION.md row 3a (the same vector as `JUMP_PARAMS` in tests/validation.rs).
#[rustfmt::skip]
const HUMAN_PARAMS: [f64; 48] = [
    -0.47533975693914754, -1.2419012566215595, 1.316117934127473, 2.984456454222883, -1.878693336853372, -0.7346771043261293,
    -1.4646220039330542, -2.0800447029747406, 0.47576757697260286, 2.5321091898368713, 0.000955836794140047, -1.7468681416402332,
    -2.3537021438802146, -0.6685414865406992, 2.160372980249968, 0.2758233039333977, 2.571167690759546, 0.11178812227466217,
    1.2303631337070033, 2.833749068301303, -1.5697351604355554, -1.262759419867016, -0.4430082313812862, 0.526499225789816,
    -1.436879126284333, -3.2468980252859785, 5.168416903285465, 0.15297604852288682, -1.0300903712735439, 1.4714054048306928,
    -0.6045840908007768, -0.014810173076675981, 3.232409732940273, 1.9144187710005167, 1.878448237449371, 1.6807256467792677,
    -3.018792331371057, -1.2581712781008405, -0.7635390328311663, -1.084672681775444, -0.9447814587989753, 0.20798991233356418,
    0.3251160769164697, -3.4679277423984103, 3.0353620286787457, 2.6100433092255093, -1.384938688583013, -1.3918893741002527,
];

/// `jump optimize ostrich --generations 30 --population 20 --seed 1` (before the momentum-form
/// step): takeoff at 0.19 s, apex 0.33 s, CoM rise 0.25 m then.
#[rustfmt::skip]
const OSTRICH_PARAMS: [f64; 48] = [
    -3.977874914510547, 3.7508222874329333, 3.0383107361814177, 1.4785620128839083, 0.19516017193388258, 2.4805695973581257,
    -0.5298740304307414, -0.5680704009699431, -1.0302978614075826, -0.2502783375905836, -1.8122462109881214, -0.24552467963071267,
    -1.4431399286714242, 0.6868017187627777, -0.9537276619818214, 0.41101727686594247, -0.9009657773183545, 0.6597125790980611,
    0.20966109686779963, -1.1451594467305546, -0.7307890840627417, -0.8129760080238447, -0.4193873307047167, 0.4570701471444345,
    1.2796255064746216, 1.077904701485355, -4.475614147230924, 2.215294269804331, -0.6527547671814907, -2.955527438319331,
    2.3064287800810783, 0.8001650239358828, -0.5884810613592265, 1.3315220831570096, -0.8057499605484151, -0.29909466477350555,
    -2.5259364980310846, -2.6387505086762135, 0.03483288285505387, 0.21754685806789073, -1.3349556717815354, 1.2132692446629925,
    -0.7917654757631688, -1.784518077368236, -0.47973614324979036, 0.4987532598660892, -1.6055019985364258, -0.28183492522537223,
];

/// `jump optimize fish --generations 10 --population 12 --seed 1` (before the momentum-form
/// step): takeoff at 0.09 s, apex 0.20 s, CoM rise 0.10 m then.
#[rustfmt::skip]
const FISH_PARAMS: [f64; 36] = [
    -0.7569468169600129, -0.7061590406516431, 0.1745650067037046, 0.17714375830011284, 0.39497970660379866, 1.1883879108632867,
    0.4928218430541913, -1.2922727971712749, 0.24880458128887578, 0.5963962291029423, -0.21329200958292138, -0.13315442296246127,
    -0.32081675914680874, 0.2673847739173647, 0.16270032238190918, 1.1593189939262234, 1.2863253489375734, 0.5855469014846348,
    -0.34752888940936477, 0.07953690046818765, 0.8185352410961367, 0.6610697179997828, -1.05534381594205, 0.158494975198016,
    0.9595079102657091, 1.7061828582897738, 0.3970428637442083, 0.4269414972432297, 1.2830188608168498, 0.5631858029621885,
    -0.43863992131742446, -0.5615982886767564, 0.632856887080486, 0.7307542479834437, 0.3173249797018019, -0.12493981963714407,
];

struct Agreement {
    compared: usize,
    fast_failed: usize,
    with_active_rows: usize,
    airborne: usize,
    worst: f64,
    /// Where the worst difference was.
    at: String,
}

/// Roll out `params` on `model`, take every `every`-th state (with the excitation of the step
/// that produced it), and step each once with either solver.
fn compare(json: &str, params: &[f64], every: u64) -> Agreement {
    let model = Arc::new(Model::from_json_str(json).unwrap());
    let problem = JumpProblem::new(model.clone(), JumpSettings::default()).unwrap();
    let mut samples: Vec<(State, Vec<f64>)> = Vec::new();
    let mut ws = Workspace::new(&model);
    let report = problem
        .rollout_with(params, &mut ws, |f| {
            if f.state.steps % every == 0 {
                samples.push((f.state.clone(), f.excitation.to_vec()));
            }
        })
        .unwrap();
    assert!(
        report.takeoff_time_s.is_some(),
        "{}: no takeoff ({:?})",
        model.name(),
        report.stop_reason
    );
    let mut a = Agreement {
        compared: 0,
        fast_failed: 0,
        with_active_rows: 0,
        airborne: 0,
        worst: 0.0,
        at: String::new(),
    };
    let (mut wf, mut wc) = (Workspace::new(&model), Workspace::new(&model));
    wf.set_solver_mode(SolverMode::FastOnly);
    wc.set_solver_mode(SolverMode::Clarabel);
    for (s, u) in &samples {
        let (mut fast, mut clarabel) = (s.clone(), s.clone());
        let info = step(&model, &mut clarabel, &mut wc, u).expect("Clarabel solves every state");
        assert!(!info.fast_path);
        if step(&model, &mut fast, &mut wf, u).is_err() {
            a.fast_failed += 1;
            continue;
        }
        if !clarabel.active_rows.is_empty() {
            a.with_active_rows += 1;
        }
        if !s.contact.on_ground {
            a.airborne += 1;
        }
        let scale = 1.0 + clarabel.v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let err = fast
            .v
            .iter()
            .zip(&clarabel.v)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / scale;
        if err > a.worst {
            a.at = format!(
                "t = {:.4} s, active rows fast {:?} / Clarabel {:?}",
                s.time, fast.active_rows, clarabel.active_rows
            );
        }
        a.worst = a.worst.max(err);
        a.compared += 1;
    }
    eprintln!(
        "{}: {} states, compared {}, fast path failed {}, {} with active rows, {} airborne, worst {:.2e} at {}",
        model.name(),
        samples.len(),
        a.compared,
        a.fast_failed,
        a.with_active_rows,
        a.airborne,
        a.worst,
        a.at
    );
    assert!(
        a.compared as f64 >= 0.95 * samples.len() as f64,
        "the fast path failed too often"
    );
    a
}

// The difference is measured as max |v_fast - v_Clarabel| / (1 + max |v_Clarabel|) over the
// sampled states. Where the two differ most, a constraint is weakly active (a contact corner or
// a limit touching with a multiplier near zero; e.g. the human at t = 0.35 s before the
// momentum-form step, where Clarabel counted heel row 7 active and the fast path did not):
// there strict complementarity fails and an interior-point solution is accurate only to about
// the square root of its tolerance (1e-12 here), while the fast path's solution is exact on its
// active set. Elsewhere they agree to 1e-8 or better. The tolerances are a few times the worst
// measured, with the momentum-form step (main at 161ce93) and before it (128db7d).

#[test]
fn human_jump_fast_path_agrees_with_clarabel() {
    let a = compare(include_str!("../../../models/human.json"), &HUMAN_PARAMS, 10);
    // Measured: worst 3.5e-7 (4.3e-6 before the momentum-form step).
    assert!(a.worst < 1e-5, "worst {:.2e} at {}", a.worst, a.at);
    assert!(a.with_active_rows > 50 && a.airborne > 20);
}

#[test]
fn ostrich_jump_fast_path_agrees_with_clarabel() {
    let a = compare(include_str!("../../../models/ostrich.json"), &OSTRICH_PARAMS, 5);
    // Measured: worst 3.7e-7 (1.1e-6 before the momentum-form step).
    assert!(a.worst < 5e-6, "worst {:.2e} at {}", a.worst, a.at);
    assert!(a.with_active_rows > 50 && a.airborne > 20);
}

#[test]
fn fish_jump_fast_path_agrees_with_clarabel() {
    let a = compare(include_str!("../../../models/fish.json"), &FISH_PARAMS, 5);
    // Measured: worst 8.0e-9 (2.7e-9 before the momentum-form step).
    assert!(a.worst < 3e-8, "worst {:.2e} at {}", a.worst, a.at);
    assert!(a.with_active_rows > 50 && a.airborne > 20);
}
