//! SCONE's parametrisation through the binary, on SCONE's H0914M (imported from its `.osim`):
//! `jump simulate --scone-par` replays a `.par` file with piecewise-constant controls held for
//! 1 ms, the side-free names shared by both legs, SCONE's initial state and its jump measure
//! (objective = -score / 100); a `.par` naming no muscle, or leaving one out, is exit 2 naming
//! the parameter and the line; `jump optimize --controls piecewise-constant:2 --objective
//! peak-com` resumes bit for bit; and the replay is held against OpenSim 4.6's replay of the
//! same file as SCONE makes it (`tools/opensim/scone_replay.py`, the real `opensim` package:
//! with `JUMP_REQUIRE_OPENSIM=1` a missing package fails the test).

use crate::common;

use common::{assert_same_bits, read_csv, read_json, run, run_ok, TempDir};
use std::path::{Path, PathBuf};
use std::process::Command;

/// SCONE's H0914M: 14 muscles, 7 pairs.
fn h0914m() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../jump-osim/tests/fixtures/scone/H0914M_osim4.osim")
}

/// A push: every muscle at 0.3 until 0.15 s (vasti until 0.1503 s: from 0.151 s, the next
/// whole millisecond), then the extensors at 1, iliopsoas 0.05, tibialis anterior 0.01.
fn push_par() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scone/h0914m_push.par")
}

/// `osim` imported into `dir` on the rigid ground (`jump import --contact hard`): the model
/// file's path and the import's run (its notes on stderr).
fn hard_import(dir: &Path, osim: &Path) -> (String, common::Run) {
    let stem = osim.file_stem().unwrap().to_string_lossy();
    let out = dir.join(format!("{stem}-hard.json")).display().to_string();
    let osim = osim.display().to_string();
    let r = run_ok(dir, &["import", &osim, "--contact", "hard", "--out", &out]);
    (out, r)
}

/// The push replayed on H0914M on the rigid ground; the run's stderr has the import's notes.
fn simulate_push(dir: &Path, extra: &[&str]) -> (PathBuf, common::Run) {
    let out = dir.join("push");
    let (model, imported) = hard_import(dir, &h0914m());
    let (par, o) = (push_par().display().to_string(), out.display().to_string());
    let mut args = vec!["simulate", &model, "--scone-par", &par, "--out", &o, "--force"];
    args.extend_from_slice(extra);
    let mut r = run_ok(dir, &args);
    r.stderr = format!("{}{}", imported.stderr, r.stderr);
    (out, r)
}

#[test]
fn a_scone_par_replays_with_levels_held_for_a_millisecond_and_scones_score() {
    let t = TempDir::new("cli_scone_replay");
    let (out, _) = simulate_push(t.path(), &[]);
    let result = read_json(&out.join("result.json"));
    let m = &result["jump_measure"];
    let score = m["score"].as_f64().unwrap();
    // The objective is minus SCONE's score / 100 (no activation term with peak-com).
    assert_eq!(result["objective"].as_f64().unwrap(), -score / 100.0);
    assert_eq!(
        m["takeoff_begin_s"].as_f64().map(|t| (t * 1e3).round()),
        Some(200.0)
    );
    assert!(["apex", "failed_takeoff"].contains(&result["stop_reason"].as_str().unwrap()));
    let csv = read_csv(&out.join("trajectory.csv"));
    let time = csv.column("time_s");
    let at = |t: f64| time.iter().position(|&x| (x - t).abs() < 1e-9).unwrap();
    // SCONE's initial state: every activation at its level at t = 0, both sides alike.
    for name in ["vasti", "soleus", "tib_ant"] {
        let (r, l) = (
            csv.column(&format!("act_{name}_r")),
            csv.column(&format!("act_{name}_l")),
        );
        assert_eq!(r[0], 0.3, "{name}");
        assert_eq!(r, l, "{name}: the sides share their controls bit for bit");
    }
    // The switches take effect at whole milliseconds: gastroc's (DT0 0.15) in the step from
    // 0.150 s, vasti's (DT0 0.1503) only in the step from 0.151 s.
    let (vas, gas) = (csv.column("act_vasti_r"), csv.column("act_gastroc_r"));
    assert_eq!(gas[at(0.15)], 0.3);
    assert!(gas[at(0.1505)] > 0.3);
    assert_eq!(vas[at(0.151)], 0.3);
    assert!(vas[at(0.1515)] > 0.3);
    // The peak is the highest CoM of the replay.
    let com = csv.column("com_y_m");
    let peak = com.iter().copied().fold(f64::MIN, f64::max);
    assert_eq!(m["peak_com_y_m"].as_f64().unwrap(), peak);
}

#[test]
fn a_scone_par_that_names_no_muscle_or_leaves_one_out_is_exit_2_naming_the_line() {
    let t = TempDir::new("cli_scone_errors");
    let text = std::fs::read_to_string(push_par()).unwrap();
    let model = h0914m().display().to_string();
    let cases = [
        (
            format!("{text}rectus_fem.Y0\t0.3\t0.3\t0.01\n"),
            "line 22: parameter \"rectus_fem.Y0\": no muscle \"rectus_fem\"",
        ),
        (
            text.replace("soleus.DT0\t0.15\t0.15\t0.01\n", ""),
            "no line for parameter \"soleus.DT0\" (muscle \"soleus_r\")",
        ),
        (
            text.replace("vasti.Y1\t1\t", "vasti.Y2\t1\t"),
            "line 12: parameter \"vasti.Y2\": \"Y2\" is not a parameter of piecewise-constant:2",
        ),
    ];
    for (k, (par, expected)) in cases.iter().enumerate() {
        let path = t.join(&format!("bad{k}.par"));
        std::fs::write(&path, par).unwrap();
        let p = path.display().to_string();
        let r = run(t.path(), &["simulate", &model, "--scone-par", &p]);
        assert_eq!(r.code, Some(2), "{}", r.describe());
        assert!(r.stderr.contains(expected), "{expected}: {}", r.describe());
    }
}

#[test]
fn scones_parametrisation_optimises_and_resumes_bit_for_bit() {
    let t = TempDir::new("cli_scone_optimize");
    let model = h0914m().display().to_string();
    let (part, full) = (t.join("part"), t.join("full"));
    let optimize = |out: &Path, generations: &str, threads: &str| {
        let o = out.display().to_string();
        run_ok(
            t.path(),
            &[
                "optimize",
                &model,
                "--symmetric",
                "--controls",
                "piecewise-constant:2",
                "--objective",
                "peak-com",
                "--initial-state",
                "scone",
                "--initial-mean",
                "scone",
                "--population",
                "6",
                "--generations",
                generations,
                "--threads",
                threads,
                "--out",
                &o,
                "--quiet",
            ],
        );
    };
    optimize(&part, "2", "1");
    let p = part.display().to_string();
    run_ok(
        t.path(),
        &[
            "optimize",
            "--resume",
            &p,
            "--generations",
            "3",
            "--threads",
            "2",
            "--quiet",
        ],
    );
    // A copied command line may repeat the run's --symmetric, --controls and --initial-state;
    // another value is refused, naming the flag.
    let resume = |extra: &[&str]| {
        let mut args = vec!["optimize", "--resume", &p, "--generations", "3", "--quiet"];
        args.extend_from_slice(extra);
        run(t.path(), &args)
    };
    let r = resume(&[
        "--symmetric",
        "--controls",
        "piecewise-constant:2",
        "--initial-state",
        "scone",
    ]);
    assert_eq!(r.code, Some(0), "{}", r.describe());
    for changed in [
        ["--controls", "piecewise-constant:3"],
        ["--initial-state", "model"],
    ] {
        let r = resume(&changed);
        assert_eq!(r.code, Some(2), "{}", r.describe());
        assert!(
            r.stderr.contains(changed[0]) && r.stderr.contains("cannot be changed on resume"),
            "{}",
            r.describe()
        );
    }
    optimize(&full, "3", "2");
    let run_json = read_json(&part.join("run.json"));
    let jump = &run_json["settings"]["jump"];
    assert_eq!(jump["controls"], "piecewise-constant:2");
    assert_eq!(jump["objective"], "peak-com");
    assert_eq!(jump["initial_state"], "scone");
    assert_eq!(jump["t_max"], 2.0);
    assert_eq!(run_json["settings"]["initial_mean"]["levels"]["switch_s"], 0.2);
    let (a, b) = (
        read_json(&part.join("result.json")),
        read_json(&full.join("result.json")),
    );
    for field in ["objective", "best_params", "jump_measure"] {
        assert_same_bits(&a[field], &b[field], field);
    }
    // Every muscle's Y0, DT0, Y1, the pair alike.
    let best = a["best_params"].as_object().unwrap();
    assert_eq!(best["vasti_r"].as_array().unwrap().len(), 3);
    assert_eq!(best["vasti_r"], best["vasti_l"]);
    // The run's best replays through --from to the same score.
    let replay = t.join("replay");
    let r = replay.display().to_string();
    run_ok(t.path(), &["simulate", "--from", &p, "--out", &r]);
    assert_same_bits(
        &read_json(&replay.join("result.json"))["objective"],
        &a["objective"],
        "objective",
    );
}

/// Initial centre of mass, ours above OpenSim's, against the depth SCONE's search sinks
/// OpenSim's Hunt-Crossley spheres (radius 0.03 m, the file's) to carry 0.2 body weight, by
/// [`jump_opt::scone::lift_to_load`] on Hertz's law (our ground is rigid: the feet touch it):
/// at the file's stiffness 2e6 measured 3.55 mm against 3.58 mm predicted (OpenSim's heels and
/// toes stand 0.1 mm apart, ours level), at 100 times it 0.171 mm against 0.166 mm; the
/// tolerance 0.3 mm.
const INITIAL_OFFSET_TOL_M: f64 = 0.0003;

/// One comparison of the replay: OpenSim's contact stiffness, and the largest CoM difference
/// allowed before the switch (0 to 0.15 s, every muscle at 0.3) and to the end of the
/// preparation (0.2 s), m.
struct Case {
    stiffness: f64,
    before_switch_m: f64,
    preparation_m: f64,
}

/// The file's contact (stiffness 2e6): before the switch measured 6.8 mm (at 0.15 s), of which
/// the spheres' sinking under the body's weight (about 7 mm at one body weight by Hertz's law
/// from 3.5 mm at 0.2) is most; to 0.2 s 7.8 mm; the bounds leave 3 mm for the rest. With
/// the contact 100 times stiffer (close to our rigid ground: 0.17 mm deep at 0.2 body weight)
/// the replays agree to 0.44 mm before the switch and 0.76 mm to 0.2 s since the path points
/// keep their z (bounds 1.0 and 1.5 mm; 1.19 and 1.46 mm with the paths projected into the
/// plane, 0.36 and 1.46 mm while the importer's via points were attached, whose per-segment
/// strains kept the replay's jump far below OpenSim's: peak 0.863 m, now 1.132 m, OpenSim's
/// 1.146 m): what is left is the two engines' integration of the same controls from the same
/// start.
/// The replayed jump's peak CoM against OpenSim's, m (issue 28: within 3 cm).
const PEAK_TOL_M: f64 = 0.03;

const CASES: [Case; 2] = [
    Case {
        stiffness: 2e6,
        before_switch_m: 0.010,
        preparation_m: 0.0115,
    },
    Case {
        stiffness: 2e8,
        before_switch_m: 0.0010,
        preparation_m: 0.0015,
    },
];

#[test]
fn the_replay_of_a_scone_par_is_held_against_opensims() {
    let Some(python) = jump_tests::opensim_python() else {
        return;
    };
    let t = TempDir::new("cli_scone_opensim");
    let (out, ours_run) = simulate_push(t.path(), &[]);
    let csv = read_csv(&out.join("trajectory.csv"));
    let (our_t, our_com) = (csv.column("time_s"), csv.column("com_y_m"));
    let ours_at = |t: f64| our_com[our_t.iter().position(|&x| (x - t).abs() < 1e-9).unwrap()];
    let ours = read_json(&out.join("result.json"));
    let m_ours = &ours["jump_measure"];
    // The importer lowered the default pose by its feet's height above the ground (its note).
    let note = "The default pose has its lowest contact point ";
    let gap: f64 = ours_run
        .stderr
        .split(note)
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("no note on the lowered pose: {}", ours_run.describe()));
    for case in &CASES {
        let k = case.stiffness;
        let theirs = opensim_replay(&python, t.path(), &h0914m(), &push_par(), k);
        let (their_t, their_com) = (series(&theirs, "time"), series(&theirs, "com_y"));
        // SCONE's search found its load.
        let init = &theirs["initial"];
        let weight = init["body_weight_n"].as_f64().unwrap();
        let load = init["foot_load_n"].as_f64().unwrap() / weight;
        assert!(
            (load - 0.2).abs() <= 0.02,
            "k {k}: OpenSim's initial load {load} body weight"
        );
        let search = jump_opt::scone::lift_to_load(0.0, jump_opt::scone::INITIAL_LOAD * weight, |dy| {
            4.0 * jump_opt::scone::hunt_crossley_load(-(gap + dy), k, 0.03)
        });
        let depth = -(gap + search.height);
        let offset = our_com[0] - their_com[0];
        assert!(
            (offset - depth).abs() <= INITIAL_OFFSET_TOL_M,
            "k {k}: initial CoM ours {:.4} m, OpenSim's {:.4} m: {:.3} mm apart, the spheres' depth {:.3} mm",
            our_com[0],
            their_com[0],
            1e3 * offset,
            1e3 * depth
        );
        let descent = init["default_pelvis_ty"].as_f64().unwrap() - init["pelvis_ty"].as_f64().unwrap();
        assert!(
            (descent - (gap + depth)).abs() < 1e-4,
            "k {k}: OpenSim lowered the pelvis {descent} m, our search {} m",
            gap + depth
        );
        let worst_until = |end: f64| {
            their_t
                .iter()
                .zip(&their_com)
                .take_while(|(&t, _)| t <= end + 1e-9)
                .map(|(&t, &y)| ((ours_at(t) - y).abs(), t))
                .fold((0.0f64, 0.0), |a, b| if b.0 > a.0 { b } else { a })
        };
        let (before, before_t) = worst_until(0.15);
        let (prep, prep_t) = worst_until(0.2);
        assert!(
            before <= case.before_switch_m && prep <= case.preparation_m,
            "k {k}: the CoM differs by {:.2} mm (at {before_t:.3} s) before the switch, {:.2} mm \
             (at {prep_t:.3} s) to 0.2 s",
            1e3 * before,
            1e3 * prep
        );
        let m_theirs = &theirs["measure"];
        // Both leave the preparation at 0.2 s, the CoM then rising.
        assert_eq!(
            m_ours["takeoff_begin_s"].as_f64().map(|t| (t * 1e3).round()),
            m_theirs["takeoff_begin_s"].as_f64().map(|t| (t * 1e3).round())
        );
        // The push is a real jump in OpenSim (a flight to an apex well above the start).
        let their_peak = m_theirs["peak_com_y"].as_f64().unwrap();
        assert_eq!(m_theirs["end"], "apex");
        assert!(
            their_peak > their_com[0] + 0.2,
            "k {k}: OpenSim's peak {their_peak}"
        );
        let our_peak = m_ours["peak_com_y_m"].as_f64().unwrap();
        // The tolerance for the replayed jump's peak: 3 cm (the contact models differ).
        // Measured 1.5 cm at the file's stiffness and 0.8 cm at 2e8 with the path points' z
        // (1.9 and 1.2 cm with the paths projected into the plane), friction under both feet
        // (the import's more_friction_bodies; with the right heel's friction alone the left
        // foot slid and the peak was 10.7 cm low).
        assert!(
            (our_peak - their_peak).abs() <= PEAK_TOL_M,
            "k {k}: peak CoM ours {our_peak:.4} m, OpenSim's {their_peak:.4} m"
        );
        println!(
            "SCONE replay on H0914M, OpenSim's contact stiffness {k:e}: initial CoM ours {:.4} m, \
             OpenSim {:.4} m ({:+.3} mm; the spheres' depth {:.3} mm); the CoM within {:.2} mm \
             before the switch (at {before_t:.3} s), {:.2} mm to 0.2 s (at {prep_t:.3} s); peak CoM \
             ours {our_peak:.4} m ({}), OpenSim {their_peak:.4} m ({}); scores {:.2} and {:.2}; \
             OpenSim's replay {:.2} s of wall time",
            our_com[0],
            their_com[0],
            1e3 * offset,
            1e3 * depth,
            1e3 * before,
            1e3 * prep,
            ours["stop_reason"],
            m_theirs["end"],
            m_ours["score"].as_f64().unwrap(),
            m_theirs["score"].as_f64().unwrap(),
            theirs["wall_s"].as_f64().unwrap()
        );
    }
}

/// SCONE's Human0914, the standing-high-jump tutorial's model (OpenSim 4.6's conversion of it).
/// The numbers of an OpenSim replay's series `key` (`tools/opensim/scone_replay.py`'s JSON).
fn series(replay: &serde_json::Value, key: &str) -> Vec<f64> {
    replay[key]
        .as_array()
        .unwrap_or_else(|| panic!("no series \"{key}\" in the replay"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn human0914() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../jump-osim/tests/fixtures/scone/Human0914_osim4.osim")
}

/// SCONE's published tutorial solution (`scenarios/Tutorials/data/`, tests/fixtures/scone).
fn tutorial_par() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scone/ResultStandingHighJumpFC2.par")
}

/// OpenSim's replay (`tools/opensim/scone_replay.py`) of `par` on `model` with the feet's
/// Hunt-Crossley stiffness set to `stiffness`, written in `dir`.
fn opensim_replay(python: &str, dir: &Path, model: &Path, par: &Path, stiffness: f64) -> serde_json::Value {
    let file = std::fs::read_to_string(model).unwrap();
    let original = "<stiffness>2000000</stiffness>";
    assert_eq!(file.matches(original).count(), 2, "the file's two feet");
    let stem = model.file_stem().unwrap().to_string_lossy();
    let variant = dir.join(format!("{stem}-{stiffness:e}.osim"));
    std::fs::write(
        &variant,
        file.replace(original, &format!("<stiffness>{stiffness}</stiffness>")),
    )
    .unwrap();
    let out = dir.join(format!("{stem}-opensim-{stiffness:e}.json"));
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let o = Command::new(python)
        .current_dir(dir)
        .arg(repo.join("tools/opensim/scone_replay.py"))
        .arg(&variant)
        .arg(par)
        .arg(&out)
        .output()
        .expect("running tools/opensim/scone_replay.py");
    assert!(
        o.status.success(),
        "scone_replay.py failed:\n{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    read_json(&out)
}

/// The tutorial's peak on our rigid ground against OpenSim's with its contact 100 times
/// stiffer, m: measured 4.8 cm (ours 0.9390 m, OpenSim's 0.9870 m; 1.0 cm before the muscles
/// kept OpenSim's minimum activation: the rigid ground's pins and OpenSim's stiff spheres
/// slipping under its friction law still differ). The compliant import is held to issue 28's
/// 3 cm (the next test).
const TUTORIAL_PEAK_TOL_M: f64 = 0.06;
/// The joints against that replay's until 0.45 s (the push's first 0.1 s), degrees: measured
/// 3.97 (hip; 2.6 before the minimum activation).
const TUTORIAL_JOINT_TOL_DEG: f64 = 5.0;
/// How much higher the solution flies in OpenSim on the file's own compliant contact
/// (stiffness 2e6) than on the stiff one, m: measured 0.266 (1.2531 against 0.9870 m; 1.116 m
/// at 6e6, 1.027 m at 2e7). SCONE's optimum is tuned to its contact's compliance, which our
/// rigid ground does not have: at least 0.2 m of the gap is the contact model's.
const TUTORIAL_CONTACT_SHARE_M: f64 = 0.2;

/// SCONE's tutorial solution on its own model with our rigid ground: OpenSim 4.6 replays it to
/// SCONE's published 125.31 on the file's Hunt-Crossley contact; on the same contact made 100
/// times stiffer (close to our rigid ground) OpenSim's replay fails its takeoff much as ours
/// does, and ours holds against that one: the joints within a few degrees through the push's
/// start and the peak within 6 cm. The gap to 125.31 is the contact model's (measured in
/// OpenSim alone; with the compliant import ours is within 1 cm of it, the next test); the
/// importer's path points out of the plane (their z) are counted, without which OpenSim
/// itself scores 80.9 on the file projected into the plane.
#[test]
fn the_tutorial_solution_on_human0914_is_held_against_opensims_replay() {
    let Some(python) = jump_tests::opensim_python() else {
        return;
    };
    let t = TempDir::new("cli_scone_tutorial");
    let out = t.join("tutorial");
    let (model, _) = hard_import(t.path(), &human0914());
    let (par, o) = (tutorial_par().display().to_string(), out.display().to_string());
    run_ok(
        t.path(),
        &["simulate", &model, "--scone-par", &par, "--out", &o, "--force"],
    );
    let ours = read_json(&out.join("result.json"));
    let our_peak = ours["jump_measure"]["peak_com_y_m"].as_f64().unwrap();
    let csv = read_csv(&out.join("trajectory.csv"));
    let our_t = csv.column("time_s");
    let row = |t: f64| our_t.iter().position(|&x| (x - t).abs() < 1e-9).unwrap();
    let compliant = opensim_replay(&python, t.path(), &human0914(), &tutorial_par(), 2e6);
    let stiff = opensim_replay(&python, t.path(), &human0914(), &tutorial_par(), 2e8);
    let peak = |r: &serde_json::Value| r["measure"]["peak_com_y"].as_f64().unwrap();
    // OpenSim reproduces SCONE's published score on the file's contact.
    assert_eq!(compliant["measure"]["end"], "apex");
    assert!(
        (peak(&compliant) - 1.2531).abs() < 1e-3,
        "OpenSim's peak {}",
        peak(&compliant)
    );
    // The joints against the stiff replay until 0.45 s.
    let their_t = series(&stiff, "time");
    let mut worst = (0.0f64, String::new());
    for (name, ours_col) in [
        ("pelvis_tilt", "pelvis_angle_rad"),
        ("hip_flexion_r", "hip_flexion_r_angle_rad"),
        ("knee_angle_r", "knee_angle_r_angle_rad"),
        ("ankle_angle_r", "ankle_angle_r_angle_rad"),
        ("hip_flexion_l", "hip_flexion_l_angle_rad"),
        ("knee_angle_l", "knee_angle_l_angle_rad"),
        ("ankle_angle_l", "ankle_angle_l_angle_rad"),
    ] {
        let (theirs, mine) = (&stiff["coordinates"][name], csv.column(ours_col));
        for (k, &tt) in their_t
            .iter()
            .enumerate()
            .take_while(|(_, &tt)| tt <= 0.45 + 1e-9)
        {
            let d = (theirs[k].as_f64().unwrap() - mine[row(tt)]).abs().to_degrees();
            if d > worst.0 {
                worst = (d, format!("{name} at {tt:.3} s"));
            }
        }
    }
    let (their_peak, share) = (peak(&stiff), peak(&compliant) - peak(&stiff));
    println!(
        "SCONE's tutorial on Human0914: peak CoM ours {our_peak:.4} m ({}), OpenSim's {:.4} m on \
         the file's contact ({}), {their_peak:.4} m on it 100 times stiffer ({}); the joints within \
         {:.2} deg of the stiff replay until 0.45 s ({})",
        ours["stop_reason"],
        peak(&compliant),
        compliant["measure"]["end"],
        stiff["measure"]["end"],
        worst.0,
        worst.1
    );
    assert!(
        worst.0 <= TUTORIAL_JOINT_TOL_DEG,
        "the joints part by {:.2} deg ({})",
        worst.0,
        worst.1
    );
    assert!(
        (our_peak - their_peak).abs() <= TUTORIAL_PEAK_TOL_M,
        "peak CoM ours {our_peak:.4} m, OpenSim's (stiff contact) {their_peak:.4} m"
    );
    assert!(
        share >= TUTORIAL_CONTACT_SHARE_M,
        "OpenSim's compliant contact adds {share:.3} m to the stiff one's peak"
    );
}

/// SCONE's push on H0914M imported with its own Hunt-Crossley contact (the default import of
/// a `.osim` MODEL) against OpenSim's replay on the file: the start within 0.5 mm (SCONE's
/// load search on the same spheres) and the peak within 1 cm (measured 114.48 against
/// 114.64: 0.16 cm; 113.18 on the rigid ground).
#[test]
fn the_push_on_h0914ms_own_contact_peaks_where_opensims_does() {
    let Some(python) = jump_tests::opensim_python() else {
        return;
    };
    let t = TempDir::new("cli_scone_push_compliant");
    let out = t.join("push");
    let (model, par, o) = (
        h0914m().display().to_string(),
        push_par().display().to_string(),
        out.display().to_string(),
    );
    run_ok(
        t.path(),
        &["simulate", &model, "--scone-par", &par, "--out", &o, "--force"],
    );
    let ours = read_json(&out.join("result.json"));
    let csv = read_csv(&out.join("trajectory.csv"));
    let theirs = opensim_replay(&python, t.path(), &h0914m(), &push_par(), 2e6);
    let their_start = theirs["com_y"][0].as_f64().unwrap();
    let our_start = csv.column("com_y_m")[0];
    assert!(
        (our_start - their_start).abs() < 5e-4,
        "start CoM ours {our_start}, OpenSim's {their_start}"
    );
    let our_peak = ours["jump_measure"]["peak_com_y_m"].as_f64().unwrap();
    let their_peak = theirs["measure"]["peak_com_y"].as_f64().unwrap();
    println!(
        "SCONE's push on H0914M's own contact: peak CoM ours {our_peak:.4} m, OpenSim's {their_peak:.4} m"
    );
    assert!(
        (our_peak - their_peak).abs() < 0.01,
        "peak CoM ours {our_peak} m, OpenSim's {their_peak} m"
    );
}

/// Human0914 imported with OpenSim's own contact (`jump import --contact hunt-crossley`), into
/// `dir`: the model file's path.
fn compliant_human0914(dir: &Path) -> String {
    let out = dir.join("human0914-hunt-crossley.json");
    let (model, o) = (human0914().display().to_string(), out.display().to_string());
    run_ok(
        dir,
        &["import", &model, "--contact", "hunt-crossley", "--out", &o],
    );
    o
}

/// SCONE's tutorial solution on Human0914 imported with its Hunt-Crossley contact follows
/// OpenSim's replay on the file's own contact: SCONE's initial-load search starts both at the
/// same centre of mass (measured 0.33 mm apart), and through the preparation and the start of
/// the push the centre of mass stays within 3 mm to 0.3 s and the feet's load within 5% from
/// 0.1 s, and the peak (SCONE's score) is within issue 28's 3 cm of OpenSim's 125.31: measured
/// 124.83, the CoM within 0.33 mm and the load within 1.0% (93.90 on the rigid ground). Before the muscles kept OpenSim's minimum activation
/// (0.01) the hips parted from 0.3 s and the peak was 108.81.
#[test]
fn the_tutorial_solution_on_the_compliant_import_follows_opensim() {
    let Some(python) = jump_tests::opensim_python() else {
        return;
    };
    let t = TempDir::new("cli_scone_tutorial_compliant");
    let model = compliant_human0914(t.path());
    let out = t.join("tutorial");
    let (par, o) = (tutorial_par().display().to_string(), out.display().to_string());
    run_ok(
        t.path(),
        &["simulate", &model, "--scone-par", &par, "--out", &o, "--force"],
    );
    let csv = read_csv(&out.join("trajectory.csv"));
    let (our_t, our_y, our_f) = (csv.column("time_s"), csv.column("com_y_m"), csv.column("grf_y_n"));
    let theirs = opensim_replay(&python, t.path(), &human0914(), &tutorial_par(), 2e6);
    let (their_t, their_y, their_f) = (
        series(&theirs, "time"),
        series(&theirs, "com_y"),
        series(&theirs, "contact_force"),
    );
    let our_peak = read_json(&out.join("result.json"))["jump_measure"]["peak_com_y_m"]
        .as_f64()
        .unwrap();
    let their_peak = theirs["measure"]["peak_com_y"].as_f64().unwrap();
    println!("SCONE's tutorial on the compliant import: peak CoM ours {our_peak:.4} m, OpenSim's {their_peak:.4} m");
    assert!(
        (our_peak - their_peak).abs() < 0.03,
        "peak CoM ours {our_peak} m, OpenSim's {their_peak} m"
    );
    assert!(
        (our_y[0] - their_y[0]).abs() < 5e-4,
        "start CoM ours {} m, OpenSim's {} m",
        our_y[0],
        their_y[0]
    );
    for (j, &tt) in their_t.iter().enumerate() {
        if tt > 0.3 + 1e-9 {
            break;
        }
        let i = our_t.iter().position(|&x| (x - tt).abs() < 1e-9).unwrap();
        assert!(
            (our_y[i] - their_y[j]).abs() < 3e-3,
            "t {tt}: CoM ours {} m, OpenSim's {} m",
            our_y[i],
            their_y[j]
        );
        if tt >= 0.1 - 1e-9 {
            assert!(
                (our_f[i] - their_f[j]).abs() < 0.05 * their_f[j],
                "t {tt}: the feet's load ours {} N, OpenSim's {} N",
                our_f[i],
                their_f[j]
            );
        }
    }
}

/// A short spline run on `model` (peak-com from SCONE's start, 24 evaluations) in `dir`, and
/// its optimum replayed in OpenSim 4.6 on Human0914 from the run folder
/// (`scone_replay.py RUN_FOLDER`: our natural splines through the run's knots, held over each
/// of our steps): the run folder and OpenSim's replay.
fn short_optimum_in_opensim(python: &str, dir: &Path, model: &str) -> (PathBuf, serde_json::Value) {
    let out = dir.join("run");
    let o = out.display().to_string();
    run_ok(
        dir,
        &[
            "optimize",
            model,
            "--symmetric",
            "--objective",
            "peak-com",
            "--initial-state",
            "scone",
            "--population",
            "8",
            "--generations",
            "3",
            "--threads",
            "1",
            "--seed",
            "1",
            "--out",
            &o,
        ],
    );
    let theirs_path = dir.join("opensim.json");
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let r = Command::new(python)
        .arg(repo.join("tools/opensim/scone_replay.py"))
        .arg(human0914())
        .arg(&out)
        .arg(&theirs_path)
        .output()
        .expect("running tools/opensim/scone_replay.py");
    assert!(
        r.status.success(),
        "scone_replay.py failed:\n{}",
        String::from_utf8_lossy(&r.stderr)
    );
    (out, read_json(&theirs_path))
}

/// Our optimum of a short spline run on Human0914 (imported with its own contact, as every
/// command imports an `.osim` MODEL), replayed in OpenSim: the centre of mass within 5 mm of
/// ours until OpenSim's replay ends (measured 2.1 mm over its 0.6 s, most of it in the last
/// 0.05 s). The peaks are not compared: this early optimum never leaves the ground cleanly (a
/// failed takeoff). The default budget's optimum, 121.32 here, replays in OpenSim to 121.81
/// (docs/VALIDATION.md). (On the rigid ground such an optimum's peak was held within 3 cm.)
#[test]
fn our_optimum_on_the_compliant_import_moves_in_opensim_as_in_ours() {
    let Some(python) = jump_tests::opensim_python() else {
        return;
    };
    let t = TempDir::new("cli_scone_compliant_optimum");
    let model = compliant_human0914(t.path());
    let (out, theirs) = short_optimum_in_opensim(&python, t.path(), &model);
    let csv = read_csv(&out.join("trajectory.csv"));
    let (our_t, our_y) = (csv.column("time_s"), csv.column("com_y_m"));
    let (their_t, their_y) = (series(&theirs, "time"), series(&theirs, "com_y"));
    let (mut worst, mut compared) = (0.0f64, 0usize);
    for (j, &tt) in their_t.iter().enumerate() {
        let Some(i) = our_t.iter().position(|&x| (x - tt).abs() < 1e-9) else {
            break;
        };
        worst = worst.max((our_y[i] - their_y[j]).abs());
        compared += 1;
    }
    assert!(
        compared + 1 >= their_t.len() && compared > 250,
        "compared {compared} of OpenSim's {} samples",
        their_t.len()
    );
    println!(
        "compliant import, 24 evaluations: the CoM within {:.2} mm of OpenSim's over {:.3} s",
        1e3 * worst,
        their_t.last().unwrap()
    );
    assert!(
        their_t.last().unwrap() > &0.25,
        "OpenSim's replay ended early: {}",
        theirs["measure"]
    );
    assert!(worst < 5e-3, "the CoM {worst} m from OpenSim's");
}

/// Human0914 imported with its own contact and exported again (`jump export --osim`: one
/// HuntCrossleyForce per foot, the paths' points, the Millard muscles with their minimum
/// activation), replayed by OpenSim 4.6: SCONE's tutorial scores there what it scores on the
/// original file (measured 125.309 on both) and starts at our centre of mass (0.80914 m on
/// both): the export carries the model over whole.
#[test]
fn the_compliant_import_exported_replays_in_opensim_as_the_original() {
    let Some(python) = jump_tests::opensim_python() else {
        return;
    };
    let t = TempDir::new("cli_scone_compliant_export");
    let model = compliant_human0914(t.path());
    let exported = t.join("exported.osim");
    let e = exported.display().to_string();
    run_ok(t.path(), &["export", &model, "--osim", &e]);
    let on_export = opensim_replay(&python, t.path(), &exported, &tutorial_par(), 2e6);
    let on_file = opensim_replay(&python, t.path(), &human0914(), &tutorial_par(), 2e6);
    let peak = |r: &serde_json::Value| r["measure"]["peak_com_y"].as_f64().unwrap();
    let start = |r: &serde_json::Value| r["com_y"][0].as_f64().unwrap();
    let out = t.join("ours");
    let (par, o) = (tutorial_par().display().to_string(), out.display().to_string());
    run_ok(
        t.path(),
        &["simulate", &model, "--scone-par", &par, "--out", &o, "--force"],
    );
    let our_start = read_csv(&out.join("trajectory.csv")).column("com_y_m")[0];
    println!(
        "SCONE's tutorial in OpenSim: on our export {:.4} m, on the file {:.4} m; start {:.5} m, ours {our_start:.5} m",
        peak(&on_export),
        peak(&on_file),
        start(&on_export)
    );
    assert!(
        (peak(&on_export) - peak(&on_file)).abs() < 5e-3,
        "peaks {} and {}",
        peak(&on_export),
        peak(&on_file)
    );
    assert!(
        (start(&on_export) - our_start).abs() < 1e-4,
        "starts {} and {our_start}",
        start(&on_export)
    );
}

/// `jump import --contact hunt-crossley` on a file without Hunt-Crossley contact exits 2 and
/// says why and what to use instead.
#[test]
fn import_contact_hunt_crossley_without_spheres_is_refused() {
    let t = TempDir::new("cli_scone_import_contact");
    let file = t.join("no_contact.osim");
    let text = std::fs::read_to_string(human0914()).unwrap();
    // The same model without its contact forces.
    let start = text.find("<HuntCrossleyForce name=\"foot_r\">").unwrap();
    let end = text.rfind("</HuntCrossleyForce>").unwrap() + "</HuntCrossleyForce>".len();
    std::fs::write(&file, format!("{}{}", &text[..start], &text[end..])).unwrap();
    let f = file.display().to_string();
    let r = run(t.path(), &["import", &f, "--contact", "hunt-crossley"]);
    assert_eq!(r.code, Some(2), "{}", r.stderr);
    assert!(
        r.stderr.contains("no_contact.osim") && r.stderr.contains("--contact hard"),
        "{}",
        r.stderr
    );
}

/// A sweep whose cases change the kind of controls gives each case that kind's search box, as
/// `optimize --controls` does: the splines' [-4, 5], piecewise-constant's [0, 1].
#[test]
fn a_sweep_over_the_controls_searches_each_kinds_box() {
    let t = TempDir::new("cli_scone_sweep_controls");
    let plan = t.join("sweep").display().to_string();
    run_ok(
        t.path(),
        &[
            "sweep",
            "fish",
            "--set",
            "jump.controls=spline,piecewise-constant:2",
            "--plan",
            "--out",
            &plan,
        ],
    );
    let bounds = |case: &str| {
        let run_json = read_json(&t.join("sweep").join(case).join("run.json"));
        let b = &run_json["settings"]["cmaes"]["bounds"];
        (b["lower"].as_f64().unwrap(), b["upper"].as_f64().unwrap())
    };
    assert_eq!(bounds("case-001"), (-4.0, 5.0), "the splines' default box");
    assert_eq!(
        bounds("case-002"),
        (0.0, 1.0),
        "SCONE's box for piecewise-constant controls"
    );
}
