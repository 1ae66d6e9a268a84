//! The exact active-set fast path against Clarabel on states of real jumps of the three
//! built-in models (the human with its compliant tendons, the ostrich and the fish with rigid
//! ones): states are sampled along a rollout driven by optimised activations, through stance,
//! takeoff and flight, and from each the same step is solved by both solvers
//! (`SolverMode::FastOnly` and `SolverMode::Clarabel`).

use jump_opt::rollout::{JumpProblem, JumpSettings};
use std::sync::Arc;
use strand_sim::{step, Model, SolverMode, State, Workspace};

/// `jump optimize human` (default settings, seed 1: the constant initial mean 0.3) on the human
/// calibrated to dynamometry (issue 12; docs/VALIDATION.md row D1): an 18 cm countermovement,
/// takeoff at 0.65 s and flight.
#[rustfmt::skip]
const HUMAN_PARAMS: [f64; 48] = [
    1.4367516124067838, -1.394687133243149, 0.2638357274166359, 0.871651382009657, 1.591549338813505, -1.391152160576506,
    -0.8985049071706412, -1.1711279921943203, 0.17916400921547124, 1.3779578811678985, 1.263472208710298, -0.34013092509216375,
    -0.05501791252119853, -0.3749594299599862, -0.7951541330225037, 1.1671425218378841, 0.5981800556830941, -0.3334179245932993,
    1.0367138377420948, 0.151202577056472, -2.590984775322121, -0.5626008306613395, -0.9554787229826007, 0.08024583453373457,
    0.3130453702654826, -0.7427011096089119, 0.28686251485989556, 1.17275269796713, 1.8761644482944895, 0.31121366678660356,
    1.976577226742596, 0.9157085928011093, -0.29390622712610764, 1.3559856991012036, 1.5815822529767445, 0.9821087726519864,
    -0.4960660504283668, -2.3525942455411335, 0.1959023876954619, 0.46859397202151054, -1.2944033720582548, -1.2153417066474868,
    0.2550864999097523, -1.3235110507217833, 2.1155217341934875, 1.5467381276021381, -2.16059926223525, -2.745009672211795,
];

/// `jump optimize ostrich` (default settings, seed 1), same engine (row N10).
#[rustfmt::skip]
const OSTRICH_PARAMS: [f64; 48] = [
    0.0872509411970836, -1.2584295810173312, 1.7354432658607122, 0.8847215150250548, 1.223561123491593, 1.2939607812532254,
    -0.7628377082280786, -1.072259989976425, 2.1880594847405663, -0.04494486785815324, 0.4209462493678675, -0.27457587273788253,
    0.39400370196273243, -0.7973654598294094, -2.324389185685361, -0.04462551642317775, 1.2950405812353947, 1.1943632144239873,
    1.6744370017487675, 0.9789018172789142, -1.6699847506333076, 1.1147080964341929, 0.25340736049245743, -0.37856888731652194,
    -0.9260790963251841, 1.4528929682345404, 2.4608173234427477, -1.1111752648353266, -0.28164925646756206, -0.865394151830956,
    0.400010971096749, -0.29768120119283215, 1.1173598164383063, 0.8804857322706847, 0.1106261357924103, 0.8764255856936083,
    -0.03117842032571927, -2.082730670995737, -1.2782251455411815, -1.1040451793865216, 0.036557240709334915, 0.61260944436334,
    -0.23579254300877459, -0.7849475496195069, -1.1035220970893662, -1.1769597319854779, 0.017401286498404722, 1.2429638694003402,
];

/// `jump optimize fish` (default settings, seed 1), same engine (row N10): it hops once, then
/// jumps and touches down before its head's apex.
#[rustfmt::skip]
const FISH_PARAMS: [f64; 36] = [
    4.401826135027857, 1.406129202803882, 1.631962673483987, -0.5143688749505815, -1.5654995595505856, -1.5520492768830543,
    -0.5660198922043456, -1.633333717090452, 2.159103332144758, -0.44797453871527704, 1.6477484227246357, 0.9494931372128478,
    -3.381583729607883, -2.295766959870145, -0.3071761640661179, 2.5011736526352695, -0.6732430243580247, 1.0202997955484656,
    1.2194697654800348, 1.5883376726934828, -0.5379192325600801, -0.2687236452745896, -0.6005370459118209, 0.0908297681108402,
    -1.2042207708764903, 4.523537339973426, -2.7992006998259, 0.8921082618105208, 2.8360152306519772, 2.585484184490796,
    2.2738850887805406, -3.9450199465553855, 1.9444440340856306, 1.3990620405203749, -1.7520156988208573, 3.0475701018915657,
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
// measured on these jumps and on earlier ones.

#[test]
fn human_jump_fast_path_agrees_with_clarabel() {
    let a = compare(
        include_str!("../../../models/human-calibrated.json"),
        &HUMAN_PARAMS,
        10,
    );
    // Measured: worst 8.5e-7 on this jump (3.5e-7 on the one before row N10).
    assert!(a.worst < 5e-6, "worst {:.2e} at {}", a.worst, a.at);
    assert!(a.with_active_rows > 50 && a.airborne > 20);
}

#[test]
fn ostrich_jump_fast_path_agrees_with_clarabel() {
    let a = compare(include_str!("../../../models/ostrich.json"), &OSTRICH_PARAMS, 5);
    // Measured: worst 2.9e-5 on this jump since the rollout goes on to the touchdown and a
    // joint limit reached inside a step splits it (issue 31): in the descent, at 0.70-0.72 s,
    // a joint touches its limit with a multiplier near zero (at 0.7075 s Clarabel counts the
    // limit row active, the fast path does not, and the fast path's solution satisfies every
    // KKT condition, so it is the QP's unique solution). 1.7e-7 before, when the rollout ended
    // at the apex (3.7e-7 on the one before row N10).
    assert!(a.worst < 1e-4, "worst {:.2e} at {}", a.worst, a.at);
    assert!(a.with_active_rows > 50 && a.airborne > 20);
}

#[test]
fn fish_jump_fast_path_agrees_with_clarabel() {
    let a = compare(include_str!("../../../models/fish.json"), &FISH_PARAMS, 5);
    // Measured: worst 1.6e-10 on this jump (8.0e-9 on the one before row N10).
    assert!(a.worst < 3e-8, "worst {:.2e} at {}", a.worst, a.at);
    assert!(a.with_active_rows > 50 && a.airborne > 20);
}
