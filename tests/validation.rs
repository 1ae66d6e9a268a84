//! Physics regression tests on the built-in human model (docs/VALIDATION.md): moment arms in
//! literature bands, a passive collapse that neither penetrates the ground nor creates energy,
//! a co-contraction that holds the model standing, step-size convergence of a fixed jump, a
//! ballistic flight, and the massless-strand blow-up that a 1 e-6 kg mass floor allowed.
//!
//! The measurements behind the bands and the fixed parameter vectors come from
//! `cargo run --release -p jump-report --example validate -- ...` (see docs/VALIDATION.md).

use jump_opt::rollout::{JumpProblem, JumpSettings, RolloutStopReason};
use std::sync::Arc;
use strand_sim::{observe, Model, Simulator, State};

const HUMAN: &str = include_str!("../models/human.json");

/// Best parameters of `jump optimize human --seed 1` (default settings) on the human of
/// gait10dof18musc's muscles (issue 29), as reported after the half-step check: muscle-major in
/// model order SOL, GAS, TA, VAS, RF, HAMS, BFSH, GMAX, ILPSO. Any jump would do for the
/// convergence tests; this one dips 0.013 m (CoM) and takes off at 0.263 s at 0.72 m/s
/// (H 1.91926 m).
#[rustfmt::skip]
const JUMP_PARAMS: [f64; 54] = [
    -2.5577116463456626, 1.567883345950949, -0.37150068113316964, -0.5818704854644812, 0.5602457168239063, -0.43602073720870804,
    -1.0481605101523035, 2.2350438107782176, 0.23294332491786887, 1.854712764134871, -0.5351457812182823, -0.34458624890986994,
    -1.703725926008926, -0.5994204742601146, -0.26455737890706654, 0.06952844612857467, 0.8371199113680429, 2.4054503364675957,
    -1.5161101064458073, 1.0101749167872733, 0.8953059854549121, 1.6943532181804515, -0.28221623037987653, -2.088082889467995,
    -0.8067583634947756, 0.598944971129259, 0.8893498988812585, -1.0612415993293394, -0.08324306255167058, -1.0579081572916604,
    3.3033492318617044, -2.1542035373403254, 0.027914532620230248, 1.2257590189432541, 0.8767806607304256, -0.02737088505493579,
    1.289379013967377, -1.6680218697775644, -0.6206827349587881, -0.995567486334688, 0.28487141464041776, 0.817704038770402,
    -0.05103564987445064, -0.17900472663188444, 1.047460653432156, 1.3423396148051425, 1.5063719663514843, 2.433257645757251,
    -1.8196321871882328, 1.547823281859064, 1.0917560787584053, 1.2412008055021027, 0.2271766391319402, 1.3681998425498416,
];

/// The human calibrated to dynamometry (issue 12), the built-in human before issue 29: the
/// massless-strand regression below replays controls found on it.
const CALIBRATED_HUMAN: &str = include_str!("../crates/jump-opt/tests/fixtures/human_calibrated.json");

fn human() -> Model {
    Model::from_json_str(HUMAN).expect("models/human.json")
}

fn with_timestep(model: &Model, h: f64) -> Model {
    let mut spec = model.spec.clone();
    spec.timestep = h;
    Model::from_spec(spec).expect("timestep")
}

fn muscle(model: &Model, name: &str) -> usize {
    model
        .muscle_index(name)
        .unwrap_or_else(|| panic!("muscle {name}"))
}

fn joint(model: &Model, name: &str) -> usize {
    model
        .joints
        .iter()
        .position(|j| j.name == name)
        .unwrap_or_else(|| panic!("joint {name}"))
}

fn min_corner_y(model: &Model, s: &State) -> f64 {
    (0..model.bodies.len())
        .flat_map(|b| observe::body_corners(model, s, b))
        .map(|c| c[1])
        .fold(f64::MAX, f64::min)
}

fn max_hinge_gap(model: &Model, s: &State) -> f64 {
    model
        .joints
        .iter()
        .map(|j| {
            let a = observe::point_position(s, j.parent, j.parent_anchor);
            let b = observe::point_position(s, j.child, j.child_anchor);
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
        })
        .fold(0.0, f64::max)
}

#[test]
fn moment_arms_at_the_initial_pose_are_in_literature_bands() {
    let model = human();
    let s = model.initial_state();
    // (muscle, joint, lo, hi) in the engine's sign convention r = -dL/dq, q = angle(child) -
    // angle(parent): + plantarflexion at the ankle, + flexion at the knee, + extension at the hip.
    // Loose bands around Maganaris 2000 (Achilles 4.3-5.6 cm), Maganaris 2000 J Biomech (TA
    // 2.9-4.5 cm), Krevolin 2004 (patellar tendon 4-6 cm peak), hip extensors 5-8 cm.
    let bands = [
        ("SOL", "ankle", 0.03, 0.06),
        ("GAS", "ankle", 0.03, 0.06),
        ("TA", "ankle", -0.05, -0.025),
        ("VAS", "knee", -0.06, -0.03),
        ("HAMS", "hip", 0.04, 0.09),
        ("GMAX", "hip", 0.04, 0.09),
        ("GAS", "knee", 0.01, 0.035),
    ];
    for (m, j, lo, hi) in bands {
        let r = observe::moment_arm(&model, &s, muscle(&model, m), joint(&model, j));
        assert!(
            r >= lo && r <= hi,
            "{m} about the {j}: {:.2} cm outside [{:.1}, {:.1}] cm",
            100.0 * r,
            100.0 * lo,
            100.0 * hi
        );
    }
    // a uniarticular muscle has no moment arm about a joint it does not span
    let r = observe::moment_arm(&model, &s, muscle(&model, "SOL"), joint(&model, "knee"));
    assert!(r.abs() < 1e-9, "SOL about the knee: {r}");
}

#[test]
fn passive_collapse_neither_penetrates_nor_creates_energy() {
    let model = Arc::new(human());
    let mut sim = Simulator::new(model.clone());
    let e0 = sim.energy().total();
    let zeros = vec![0.0; model.muscles.len()];
    let c0 = observe::center_of_mass(&model, sim.state())[1];
    let (mut low, mut e_rise) = (f64::MAX, f64::MIN);
    for _ in 0..(1.0 / model.timestep).round() as usize {
        sim.step(&zeros).expect("step");
        low = low.min(min_corner_y(&model, sim.state()));
        e_rise = e_rise.max(sim.energy().total() - e0);
        assert!(max_hinge_gap(&model, sim.state()) < 1e-6);
    }
    let c1 = observe::center_of_mass(&model, sim.state())[1];
    assert!(
        c0 - c1 > 0.3,
        "without activation the model should collapse: CoM {c0:.3} -> {c1:.3} m"
    );
    assert!(low >= -1e-4, "a corner went {low:.2e} m below the ground");
    // measured +0.02 J (of 942 J) at commit 0265e97
    assert!(
        e_rise < 0.2,
        "energy rose by {e_rise:.3} J during a passive collapse"
    );
}

#[test]
fn co_contraction_holds_the_model_standing_for_one_second() {
    // Found by `validate static` (a 12 x 30 CMA-ES over one constant per muscle, model order) on
    // the human of issue 29: measured max CoM |dy| 18.4 mm, |dx| 20.9 mm over 1 s (on the
    // calibrated human of issue 12: 0.8 and 2.2 mm).
    let u = [
        0.4396, 0.1654, 0.7287, 0.8966, 1.0000, 0.7362, 0.0000, 0.2579, 0.0000,
    ];
    let model = Arc::new(human());
    let mut sim = Simulator::new(model.clone());
    let c0 = observe::center_of_mass(&model, sim.state());
    let mut worst = 0.0f64;
    for _ in 0..(1.0 / model.timestep).round() as usize {
        sim.step(&u).expect("step");
        let c = observe::center_of_mass(&model, sim.state());
        worst = worst.max((c[1] - c0[1]).abs()).max((c[0] - c0[0]).abs());
    }
    assert!(worst < 0.03, "the CoM moved {worst:.4} m while co-contracting");
}

fn jump_height(h: f64) -> (f64, jump_opt::rollout::RolloutReport) {
    let model = Arc::new(with_timestep(&human(), h));
    let p = JumpProblem::new(model, JumpSettings::default()).expect("problem");
    let r = p.rollout(&JUMP_PARAMS).expect("rollout");
    (r.height_m, r)
}

/// Measured: H 1.90908 / 1.91026 m at 0.5 / 0.25 ms (1.18 mm).
#[test]
fn halving_the_step_changes_the_jump_height_by_less_than_2_mm() {
    let (h1, r1) = jump_height(0.5e-3);
    let (h2, r2) = jump_height(0.25e-3);
    assert!(r1.took_off && r2.took_off, "{r1:?} {r2:?}");
    assert_eq!(r1.stop_reason, RolloutStopReason::Landing);
    assert_eq!(r2.stop_reason, RolloutStopReason::Landing);
    assert!(
        (h1 - h2).abs() < 2e-3,
        "H(0.5 ms) = {h1:.5} m, H(0.25 ms) = {h2:.5} m"
    );
}

/// With the controls of JUMP_PARAMS, at 0.3 s (just after its takeoff at 0.263 s). (On the
/// calibrated human of issue 12 its seed-2 optimum was not monotone at a fixed time: see
/// docs/VALIDATION.md, issue 12, "What is open".)
#[test]
fn a_fixed_time_state_converges_when_the_step_is_halved() {
    let base = human();
    let p = JumpProblem::new(Arc::new(base.clone()), JumpSettings::default()).expect("problem");
    let controls = p.controls(&JUMP_PARAMS).expect("controls");
    let state_at = |h: f64| {
        let m = Arc::new(with_timestep(&base, h));
        let mut sim = Simulator::new(m.clone());
        let mut u = vec![0.0; m.muscles.len()];
        for _ in 0..(0.3 / h).round() as usize {
            controls.excitations_into(sim.state().time, &mut u);
            sim.step(&u).expect("step");
        }
        observe::center_of_mass(&m, sim.state())
    };
    let (a, b, c) = (state_at(0.5e-3), state_at(0.25e-3), state_at(0.125e-3));
    let d = |p: [f64; 2], q: [f64; 2]| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
    let (d1, d2) = (d(a, b), d(b, c));
    // measured 2.2 mm and 0.5 mm at commit 0265e97 (about second order)
    assert!(
        d1 < 4e-3,
        "CoM at 0.3 s moved {:.2} mm from h = 0.5 to 0.25 ms",
        1e3 * d1
    );
    // First order where contacts, limits and activation switch (measured 2.21 mm then 1.30 mm
    // after the literature fibre speeds went in); it must still converge.
    assert!(
        d2 < 0.75 * d1,
        "no convergence: {:.2} mm then {:.2} mm",
        1e3 * d1,
        1e3 * d2
    );
}

#[test]
fn the_flight_is_ballistic() {
    let model = Arc::new(human());
    let p = JumpProblem::new(model.clone(), JumpSettings::default()).expect("problem");
    let mut ws = strand_sim::Workspace::new(&model);
    let mut max_com = f64::MIN;
    let r = p
        .rollout_with(&JUMP_PARAMS, &mut ws, |f| {
            max_com = max_com.max(observe::center_of_mass(f.model, f.state)[1]);
        })
        .expect("rollout");
    let (y0, vy) = (
        r.takeoff_com_y_m.expect("takeoff"),
        r.takeoff_com_vy_m_s.expect("takeoff"),
    );
    let flight = max_com - y0;
    let ballistic = vy * vy / (2.0 * 9.81);
    // measured 0.2576 m against 0.2605 m on the model before the calibration (strand momentum
    // is not in the body CoM)
    assert!(
        (flight - ballistic).abs() < 6e-3,
        "flight {flight:.4} m, v^2/2g {ballistic:.4} m"
    );
}

/// Regression test for a fixed engine bug (docs/VALIDATION.md, "Massless strands"; fixed by
/// the 1 g `strand_mass_floor` default), on the calibrated human (CALIBRATED_HUMAN), where it
/// was found: with every muscle mass set to 0
/// (so the RF, VAS and GMAX sliding nodes carry only the 1e-6 kg `strand_mass_floor`), the
/// optimiser found a control under which step 151 sends the RF sliding node's material speed to
/// ~114 m/s, into its material-length floor. At commit 0265e97 + the working tree of 22:53 the
/// post-stabilisation then left 0.23 m hinge gaps and a corner 0.17 m below the ground (scored
/// as a 2.17 m "jump"); at 23:10 the bodies stayed on their hinges but the projection moved the
/// RF node to s = -0.39 m (a negative material length). Either way the state is not physical.
#[test]
fn massless_strands_do_not_blow_up() {
    #[rustfmt::skip]
    const MASSLESS_PARAMS: [f64; 48] = [
        -0.4654595681205783, 0.8606148644236857, 0.22084768450322434, 0.7803349770709743, -0.5576916384561115, 0.8024829162280169,
        0.1788886263996966, 0.917758691130016, -0.12200712686487775, 0.4683237556388289, 0.18327880494889764, 0.8842568451038558,
        0.22444534167047092, 0.736298235219403, 0.3551338627609059, 1.2324162093879425, 0.9106930676045621, 0.13088084551226387,
        0.02345227181366026, -0.2088757234656886, 0.5139867305012369, 0.336126404674826, 0.776773948328972, 1.1117628145547827,
        -0.04917591405394002, 0.49616119122391533, 1.2717586744225815, 0.9140933612666683, 0.6167253398843654, 0.6416081705281222,
        -0.2163461214240015, 0.15470884317577083, 0.3908829619745785, 1.2563037015289698, 0.3429529808524106, 1.1358775372554972,
        -0.42242645423338177, -0.6865178618269093, -0.053085116270976784, 0.3390390890690051, 0.4861046614698364, -0.06325246592580931,
        0.1498339616888772, -0.9542012383903062, -0.00905153023414662, 1.4237071116527478, 0.35354794753064345, 0.09278909748983652,
    ];
    let calibrated = Model::from_json_str(CALIBRATED_HUMAN).expect("calibrated human");
    let mut spec = calibrated.spec.clone();
    for m in &mut spec.muscles {
        m.mass = 0.0;
    }
    let model = Arc::new(Model::from_spec(spec).expect("massless"));
    let p = JumpProblem::new(model.clone(), JumpSettings::default()).expect("problem");
    let mut ws = strand_sim::Workspace::new(&model);
    let (mut gap, mut low, mut ds_min, mut v_max) = (0.0f64, f64::MAX, f64::MAX, 0.0f64);
    let mut scratch = strand_sim::Workspace::new(&model);
    p.rollout_with(&MASSLESS_PARAMS, &mut ws, |f| {
        gap = gap.max(max_hinge_gap(f.model, f.state));
        low = low.min(min_corner_y(f.model, f.state));
        v_max = f.state.v.iter().fold(v_max, |m, v| m.max(v.abs()));
        for seg in observe::segments(f.model, f.state, &mut scratch) {
            ds_min = ds_min.min(seg.material_length);
        }
    })
    .expect("rollout");
    assert!(
        gap < 1e-3 && low > -1e-3 && ds_min > 0.0 && v_max < 50.0,
        "hinge gap {gap:.3e} m, lowest corner {low:.3e} m, shortest material length {ds_min:.3e} m, \
         fastest coordinate {v_max:.1} (m/s or rad/s)"
    );
}
