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

const HUMAN: &str = include_str!("../models/human-calibrated.json");

/// Best parameters of `jump optimize human --seed 2` (default settings) on the calibrated human
/// (issue 12), as reported after the half-step check: muscle-major in model order SOL, GAS,
/// OPF, TA, VAS, RF, HAMS, GMAX. Any jump would do for the convergence tests; this one sinks
/// 0.198 m (CoM) and takes off at 0.762 s at 1.07 m/s (H 1.90908 m; 1.91026 m at h = 0.25 ms).
#[rustfmt::skip]
const JUMP_PARAMS: [f64; 48] = [
    -1.020562639729941, -2.0428381915595564, -0.4719437044349477, 1.2774326160642937, 3.5093770661447663, -0.7376001430674829,
    0.738538507675436, -1.5448338590036546, -0.2975217068049719, 0.7507339553890356, 2.503887943969824, 0.729193666094136,
    -1.4804817844704847, -1.6005950201157557, -0.6317714294519581, 0.36776569078123017, 2.748888930152698, 2.0722507497475515,
    -0.026665582026793977, 1.8846911878640782, 0.135175884863048, -0.47363056003284515, -1.7538128157865083, -1.3435480784314575,
    0.661184176112409, -1.0355620048647611, -1.2874350594355433, 2.1176522230715107, 3.618732419807737, 1.810556791001449,
    0.15282665352872243, 1.1613066746461196, -0.6692254834287141, 0.8889184506852095, 1.8727116328919364, 1.093267957483639,
    1.3510408284653628, 0.5107965273362781, 2.814723857441458, -0.636407922933264, -1.6172543723807133, -0.7526561021735927,
    0.42190930300513685, 1.2904208175457308, -0.019112468424309914, 1.1097239012624263, -0.5926426036074405, -0.8800118711458577,
];

/// Best parameters of `jump optimize human --seed 1` (default settings) of the model before the
/// strength calibration, at the time of docs/VALIDATION.md, muscle-major in model order SOL, GAS, OPF, TA, VAS, RF, HAMS, GMAX.
/// Any jump would do for the convergence tests; this one (compliant tendons, 2026-12-14)
/// squatted 0.18 m and took off at 0.458 s on the model before the strength calibration
/// (docs/VALIDATION.md row 3a); on the calibrated human it still jumps (H 1.915 m, apex).
#[rustfmt::skip]
const OLD_OPTIMUM_PARAMS: [f64; 48] = [
    -0.47533975693914754, -1.2419012566215595, 1.316117934127473, 2.984456454222883, -1.878693336853372, -0.7346771043261293,
    -1.4646220039330542, -2.0800447029747406, 0.47576757697260286, 2.5321091898368713, 0.000955836794140047, -1.7468681416402332,
    -2.3537021438802146, -0.6685414865406992, 2.160372980249968, 0.2758233039333977, 2.571167690759546, 0.11178812227466217,
    1.2303631337070033, 2.833749068301303, -1.5697351604355554, -1.262759419867016, -0.4430082313812862, 0.526499225789816,
    -1.436879126284333, -3.2468980252859785, 5.168416903285465, 0.15297604852288682, -1.0300903712735439, 1.4714054048306928,
    -0.6045840908007768, -0.014810173076675981, 3.232409732940273, 1.9144187710005167, 1.878448237449371, 1.6807256467792677,
    -3.018792331371057, -1.2581712781008405, -0.7635390328311663, -1.084672681775444, -0.9447814587989753, 0.20798991233356418,
    0.3251160769164697, -3.4679277423984103, 3.0353620286787457, 2.6100433092255093, -1.384938688583013, -1.3918893741002527,
];

fn human() -> Model {
    Model::from_json_str(HUMAN).expect("models/human-calibrated.json")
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
    // the calibrated human: measured max CoM |dy| 0.8 mm, |dx| 2.2 mm over 1 s.
    let u = [0.0847, 0.3650, 0.0674, 0.0000, 0.8196, 1.0000, 0.0000, 0.5427];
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

/// With the controls of the old optimum (a smooth stance phase at 0.3 s on the calibrated
/// human). The calibrated human's seed-2 optimum (JUMP_PARAMS) is not monotone there: its CoM
/// at 0.3 s moves 1.73, 0.73 and 0.54 mm from h = 2 ms down to 0.25 ms and then 0.55 mm back
/// at 0.125 ms (`validate convergence`; docs/VALIDATION.md, issue 12, "What is open").
#[test]
fn a_fixed_time_state_converges_when_the_step_is_halved() {
    let base = human();
    let p = JumpProblem::new(Arc::new(base.clone()), JumpSettings::default()).expect("problem");
    let controls = p.controls(&OLD_OPTIMUM_PARAMS).expect("controls");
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
/// the 1 g `strand_mass_floor` default): with every muscle mass set to 0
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
    let mut spec = human().spec.clone();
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
