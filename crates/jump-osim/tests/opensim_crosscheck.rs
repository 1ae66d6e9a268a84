//! Every built-in model (and models/human-h0914.json) exported and read back by the real
//! OpenSim 4.6 (the Python package, through `tools/osim/crosscheck.py`): the default pose places every body where our initial
//! state has it, and at 50 random poses (seeded) every muscle's path length and moment arm
//! about every coordinate agree with ours (`jump_osim::inspect`) within 0.1 mm and 0.5 mm; and
//! models/human-h0914.json's paths against its source, SCONE's Human0914, in OpenSim.
//!
//! The Python is `JUMP_OPENSIM_PYTHON` (else `python3`). Without the `opensim` package the
//! tests say so and pass, unless `JUMP_REQUIRE_OPENSIM=1`, where they fail.

mod common;

use common::{builtin, repo};
use jump_osim::{export, inspect, CoordinateKind, Tree};
use jump_tests::opensim_python;
use jump_tests::TempDir;
use serde_json::Value;
use std::path::Path;
use std::process::Command;
use strand_sim::Model;

/// Path length tolerance, m.
const LENGTH_TOL: f64 = 1e-4;
/// Moment arm tolerance, m (per rad; dimensionless per m of a translation).
const ARM_TOL: f64 = 5e-4;
/// Random poses per model.
const POSES: usize = 50;

/// splitmix64: a seeded stream of uniform numbers in [0, 1).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` random poses: each hinge uniform within its limits (a full turn without limits), each
/// root uniform in tilt over a turn and in position over 2 m.
pub fn random_poses(tree: &Tree, seed: u64, n: usize) -> Vec<Vec<f64>> {
    use std::f64::consts::PI;
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            tree.coordinates
                .iter()
                .map(|c| {
                    let [lo, hi] = match (c.kind, c.limits) {
                        (_, Some(l)) => l,
                        (CoordinateKind::RootX(_) | CoordinateKind::RootY(_), None) => [-1.0, 1.0],
                        _ => [-PI, PI],
                    };
                    lo + (hi - lo) * rng.uniform()
                })
                .collect()
        })
        .collect()
}

/// OpenSim's reading of `model` exported, at `poses`: the JSON of `tools/osim/crosscheck.py`.
pub fn opensim_reading(python: &str, dir: &Path, model: &Model, tree: &Tree, poses: &[Vec<f64>]) -> Value {
    let osim = dir.join(format!("{}.osim", model.name()));
    std::fs::write(&osim, export(model).unwrap().xml).unwrap();
    opensim_reading_of(python, dir, &osim, model, tree, poses, false)
}

/// OpenSim's reading of the file `osim` (of `model`, whose coordinates `tree` names) at
/// `poses`, projected into the plane first if `planar` (`crosscheck.py --planar`).
pub fn opensim_reading_of(
    python: &str,
    dir: &Path,
    osim: &Path,
    model: &Model,
    tree: &Tree,
    poses: &[Vec<f64>],
    planar: bool,
) -> Value {
    let poses_json: Vec<Value> = poses
        .iter()
        .map(|p| {
            let map: serde_json::Map<String, Value> = tree
                .coordinates
                .iter()
                .zip(p)
                .map(|(c, v)| (c.name.clone(), Value::from(*v)))
                .collect();
            Value::Object(map)
        })
        .collect();
    let poses_file = dir.join(format!("{}-poses.json", model.name()));
    std::fs::write(&poses_file, serde_json::to_string(&poses_json).unwrap()).unwrap();
    let out_file = dir.join(format!("{}-opensim.json", model.name()));
    let o = Command::new(python)
        .arg(repo().join("tools/osim/crosscheck.py"))
        .args([osim, &poses_file, &out_file])
        .args(planar.then_some("--planar"))
        .output()
        .expect("running tools/osim/crosscheck.py");
    assert!(
        o.status.success(),
        "crosscheck.py on {} failed:\n{}\n{}",
        osim.display(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(&out_file).unwrap()).unwrap()
}

#[test]
fn builtin_models_read_back_by_opensim_have_our_paths_and_moment_arms() {
    let Some(python) = opensim_python() else {
        return;
    };
    let dir = TempDir::new("osim_crosscheck_paths");
    let mut table = Vec::new();
    let models = [
        "human-calibrated",
        "human-full",
        "ostrich",
        "fish",
        "human-h0914",
        "human",
    ];
    for (k, name) in models.into_iter().enumerate() {
        let model = builtin(name);
        let tree = Tree::of(&model).unwrap();
        let poses = random_poses(&tree, 0x05_1A + k as u64, POSES);
        let os = opensim_reading(&python, dir.path(), &model, &tree, &poses);
        let names: Vec<&str> = os["coordinates"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_str().unwrap())
            .collect();
        let ours: Vec<&str> = tree.coordinates.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names.len(), ours.len(), "{name}: OpenSim's coordinates {names:?}");
        // The default pose: every body frame where our initial state has it.
        let q0 = model.initial_state().q;
        for (b, body) in model.bodies.iter().enumerate() {
            let f: Vec<f64> = os["default_bodies"][&body.name]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            for i in 0..3 {
                assert!(
                    (f[i] - q0[3 * b + i]).abs() < 1e-9,
                    "{name} {}: OpenSim's default frame {f:?}, ours {:?}",
                    body.name,
                    &q0[3 * b..3 * b + 3]
                );
            }
        }
        let (mut worst_length, mut worst_arm) = (0.0f64, 0.0f64);
        for (p, pose) in poses.iter().enumerate() {
            let report = inspect(&model, &tree, pose).unwrap();
            let theirs = &os["poses"][p];
            for m in &report {
                let l = theirs["length"][&m.name].as_f64().unwrap();
                let dl = (l - m.length_m).abs();
                assert!(
                    dl < LENGTH_TOL,
                    "{name} {} pose {p}: length {} vs OpenSim {l}",
                    m.name,
                    m.length_m
                );
                worst_length = worst_length.max(dl);
                for (c, r) in &m.moment_arms_m {
                    let rr = theirs["moment_arm"][&m.name][c].as_f64().unwrap();
                    let dr = (rr - r).abs();
                    assert!(
                        dr < ARM_TOL,
                        "{name} {} about {c}, pose {p}: moment arm {r} vs OpenSim {rr}",
                        m.name
                    );
                    worst_arm = worst_arm.max(dr);
                }
            }
        }
        table.push(format!(
            "{name}: {} muscles x {} coordinates x {POSES} poses: largest length difference {worst_length:.2e} m (tolerance {LENGTH_TOL:e}), moment arm {worst_arm:.2e} m (tolerance {ARM_TOL:e})",
            model.muscles.len(),
            tree.coordinates.len()
        ));
    }
    for line in &table {
        println!("{line}");
    }
}

/// Isometric force tolerance, relative to OpenSim's force.
const FORCE_TOL: f64 = 0.01;
/// Below this share of F_max both forces count as zero (a slack muscle: 0 in both, up to the
/// rounding of OpenSim's equilibrium solve).
const FORCE_FLOOR: f64 = 1e-6;

/// SCONE's Human0914 as `jump import` reads it (OpenSim 4.6's conversion of the tutorial's
/// model, tests/fixtures/scone) against OpenSim's own reading of that file (its path points
/// keep their z, as ours): at 50 random poses (every hinge within its limits, so the knees sweep their
/// translating range and the conditional points of iliopsoas, vasti and gastrocnemius switch)
/// every muscle's path length within LENGTH_TOL, every moment arm about every coordinate within
/// ARM_TOL (OpenSim's knee CustomJoint of SimmSplines, the vasti's MovingPathPoints and the
/// ConditionalPathPoints against ours), and the isometric tendon force at full activation
/// within FORCE_TOL. Then the same model exported and read back by OpenSim: the same paths.
#[test]
fn scone_human0914_imported_has_opensims_paths_moment_arms_and_isometric_forces() {
    let Some(python) = opensim_python() else {
        return;
    };
    let dir = TempDir::new("osim_crosscheck_human0914");
    let fixture = common::human0914_fixture();
    let model = Model::from_spec(jump_osim::import::import_osim_file(&fixture).unwrap().spec).unwrap();
    let tree = Tree::of(&model).unwrap();
    let poses = random_poses(&tree, 0x0914, POSES);
    let source = opensim_reading_of(&python, dir.path(), &fixture, &model, &tree, &poses, false);
    let exported = opensim_reading(&python, dir.path(), &model, &tree, &poses);
    let (mut worst_length, mut worst_arm, mut worst_force, mut loaded) = (0.0f64, 0.0f64, 0.0f64, 0);
    let mut switched = std::collections::BTreeSet::new();
    for (p, pose) in poses.iter().enumerate() {
        let state = strand_sim::State {
            q: tree.q(&model, pose),
            ..model.initial_state()
        };
        for m in 0..model.muscles.len() {
            if strand_sim::observe::nodes_on_path(&model, &state, m).contains(&false) {
                switched.insert(model.muscles[m].name.clone());
            }
        }
        let report = inspect(&model, &tree, pose).unwrap();
        for (which, os) in [("source", &source), ("export", &exported)] {
            let theirs = &os["poses"][p];
            for (mi, m) in report.iter().enumerate() {
                let l = theirs["length"][&m.name].as_f64().unwrap();
                let dl = (l - m.length_m).abs();
                assert!(
                    dl < LENGTH_TOL,
                    "Human0914 ({which}) {} pose {p}: length {} vs OpenSim {l}",
                    m.name,
                    m.length_m
                );
                worst_length = worst_length.max(dl);
                for (c, r) in &m.moment_arms_m {
                    let rr = theirs["moment_arm"][&m.name][c].as_f64().unwrap();
                    let dr = (rr - r).abs();
                    assert!(
                        dr < ARM_TOL,
                        "Human0914 ({which}) {} about {c}, pose {p}: moment arm {r} vs OpenSim {rr}",
                        m.name
                    );
                    worst_arm = worst_arm.max(dr);
                }
                let f = theirs["isometric_force"][&m.name].as_f64().unwrap_or_else(|| {
                    panic!(
                        "Human0914 ({which}) {} pose {p}: OpenSim finds no equilibrium",
                        m.name
                    )
                });
                let fmax = model.muscles[mi].params.max_force;
                let df = (m.isometric_force_n - f).abs();
                if df <= FORCE_FLOOR * fmax && f.abs() <= FORCE_FLOOR * fmax {
                    continue;
                }
                let rel = df / f.abs();
                assert!(
                    rel <= FORCE_TOL,
                    "Human0914 ({which}) {} pose {p}: isometric force {} N vs OpenSim {f} N",
                    m.name,
                    m.isometric_force_n
                );
                loaded += 1;
                worst_force = worst_force.max(rel);
            }
        }
    }
    // The poses reach the conditional points' switches.
    for m in ["iliopsoas_r", "vasti_r", "gastroc_r"] {
        assert!(
            switched.contains(m),
            "no pose takes {m}'s conditional point off its path: {switched:?}"
        );
    }
    println!(
        "Human0914 (imported; against the source and the export): {} muscles x {} coordinates x {POSES} poses: largest length difference {worst_length:.2e} m (tolerance {LENGTH_TOL:e}), moment arm {worst_arm:.2e} m (tolerance {ARM_TOL:e}), isometric force {worst_force:.2e} relative over {loaded} loaded muscle-poses (tolerance {FORCE_TOL})",
        model.muscles.len(),
        tree.coordinates.len()
    );
}

/// `name` with every muscle's curves set to `curves` and its pennation at optimal length to
/// `pennation` (rad); Thelen's muscles with OpenSim's compliant, undamped tendon.
fn with_curves(name: &str, curves: &str, pennation: f64) -> Model {
    let mut spec = builtin(name).spec.clone();
    for m in &mut spec.muscles {
        m.curves = curves.into();
        m.pennation = pennation;
        // The shapes a model sets for Millard's curves (the Rajagopal legs of human-full)
        // shape those only: another family is compared with its own default curves.
        if curves != "millard2012" {
            m.millard_curves = None;
        }
        if curves == "thelen2003" {
            // OpenSim's Thelen muscle always has a compliant tendon (its default strain at
            // F_max) and no fibre damping.
            if m.tendon_strain == 0.0 {
                m.tendon_strain = 0.04;
            }
            m.fibre_damping = 0.0;
        }
    }
    Model::from_spec(spec).unwrap_or_else(|e| panic!("{name} with {curves} curves: {e}"))
}

#[test]
fn isometric_forces_at_full_activation_equal_opensims_with_its_curves() {
    let Some(python) = opensim_python() else {
        return;
    };
    let dir = TempDir::new("osim_crosscheck_forces");
    let mut table = Vec::new();
    // Every built-in model with each curve family, and models/human.json and
    // models/human-full.json with their own curves (Millard's of the shapes their source sets
    // per leg muscle, which the export writes).
    let cases = [
        ("millard2012", 0.0),
        ("degroote2016", 0.0),
        ("millard2012", 0.25),
        ("thelen2003", 0.0),
        ("thelen2003", 0.25),
    ]
    .into_iter()
    .flat_map(|(c, p)| {
        ["human-calibrated", "human-full", "ostrich", "fish"]
            .into_iter()
            .enumerate()
            .map(move |(k, n)| (c, p, k, n))
    })
    .chain([
        ("its own shaped millard2012", 0.0, 4, "human"),
        ("its own shaped millard2012", 0.0, 5, "human-full"),
    ]);
    for (curves, pennation, k, name) in cases {
        {
            let model = if curves.starts_with("its own") {
                builtin(name)
            } else {
                with_curves(name, curves, pennation)
            };
            let tree = Tree::of(&model).unwrap();
            let poses = random_poses(&tree, 0x05_1A + k as u64, POSES);
            let os = opensim_reading(&python, dir.path(), &model, &tree, &poses);
            let (mut worst, mut loaded, mut n, mut beyond, mut short) = (0.0f64, 0, 0, 0, 0);
            for (p, pose) in poses.iter().enumerate() {
                let report = inspect(&model, &tree, pose).unwrap();
                for (m, r) in report.iter().enumerate() {
                    let fmax = model.muscles[m].params.max_force;
                    n += 1;
                    let Some(f) = os["poses"][p]["isometric_force"][&r.name].as_f64() else {
                        // OpenSim's DeGroote equilibrium brackets the tendon force in
                        // [0, 5 F_max]: only a muscle pulling more finds none, or one whose
                        // musculotendon is shorter than its tendon's slack length (no fibre
                        // length is left at zero force), where ours is all but slack.
                        let slack = model.muscles[m].params.slack_length;
                        assert!(
                            curves == "degroote2016"
                                && (r.isometric_force_n > 5.0 * fmax
                                    || (r.length_m < slack && r.isometric_force_n < 0.01 * fmax)),
                            "{name} ({curves}) {} pose {p}: OpenSim finds no equilibrium, ours is {} N",
                            r.name,
                            r.isometric_force_n
                        );
                        beyond += 1;
                        continue;
                    };
                    let fibre = os["poses"][p]["normalized_fiber_length"][&r.name]
                        .as_f64()
                        .unwrap();
                    if curves == "degroote2016" && fibre < strand_sim::curves::degroote::MIN_FIBRE_LENGTH {
                        // Below De Groote's shortest fibre OpenSim's passive curve turns
                        // negative (the fibre pushes); ours stops at zero (a strand does not).
                        short += 1;
                        continue;
                    }
                    if curves == "thelen2003" && fibre <= strand_sim::curves::thelen::MIN_FIBRE_LENGTH {
                        // OpenSim clamps a Thelen fibre at its shortest: a musculotendon
                        // length shorter than the tendon's slack length, where Thelen's
                        // Gaussian still pulls (10% of F_max at zero length).
                        short += 1;
                        continue;
                    }
                    let df = (r.isometric_force_n - f).abs();
                    if df <= FORCE_FLOOR * fmax && f.abs() <= FORCE_FLOOR * fmax {
                        continue;
                    }
                    loaded += 1;
                    let rel = df / f.abs();
                    assert!(
                        rel <= FORCE_TOL,
                        "{name} ({curves}, pennation {pennation}) {} pose {p}: isometric force {} N vs OpenSim {f} N (OpenSim's normalised fibre {fibre}, F_max {fmax} N)",
                        r.name,
                        r.isometric_force_n
                    );
                    worst = worst.max(rel);
                }
            }
            table.push(format!(
                "{name} ({curves}, pennation {pennation} rad): {loaded} of {n} muscle-poses with force ({beyond} outside OpenSim's bracket: above 5 F_max or shorter than the tendon's slack length, {short} fibres below De Groote's 0.2 L_opt or clamped at Thelen's shortest): largest relative difference {worst:.2e} (tolerance {FORCE_TOL})"
            ));
        }
    }
    for line in &table {
        println!("{line}");
    }
}

/// Moment-arm tolerance of models/human-h0914.json against its source, m: the fit's largest
/// error over the jumping range is 5.7 mm (GAS about the knee at 120 deg; docs/VALIDATION.md,
/// issue 29, human_paths.csv).
const H0914_ARM_TOL: f64 = 0.006;
/// How far a muscle's length difference from the source's may vary over the range, m
/// (measured at most 2.0 mm, GAS), and how far its mean may lie from the constant the model
/// gives its tendon (the biarticular HAMS and GAS: the slack length's excess over the
/// source's; every other muscle: none), m.
const H0914_LENGTH_SPREAD_TOL: f64 = 0.003;
const H0914_LENGTH_MEAN_TOL: f64 = 0.0005;
/// (ours, OpenSim's, the source's tendon slack length m) for each leg muscle of
/// models/human-h0914.json.
const H0914_MUSCLES: [(&str, &str, f64); 7] = [
    ("SOL", "soleus_r", 0.25),
    ("GAS", "gastroc_r", 0.36),
    ("TA", "tib_ant_r", 0.223),
    ("VAS", "vasti_r", 0.116),
    ("HAMS", "hamstrings_r", 0.326),
    ("GMAX", "glut_max_r", 0.127),
    ("ILPSO", "iliopsoas_r", 0.16),
];

/// models/human-h0914.json against SCONE's Human0914 (its source) as OpenSim 4.6 computes it
/// (`tools/models/human0914_reference.py` on tests/fixtures/scone/Human0914.osim): over the
/// jumping range (hip flexion 0-110 deg, knee 0-120, ankle -30..+40, on a grid over the joints
/// each muscle crosses) every moment arm within H0914_ARM_TOL of OpenSim's and every
/// musculotendon length OpenSim's plus the constant the model's tendon takes. Our knee is a
/// pin and the source's translates and moves its patella, so this checks the fit of
/// make_models.py, not an export.
#[test]
fn human_h0914_paths_follow_opensims_human0914() {
    let Some(python) = opensim_python() else {
        return;
    };
    let dir = TempDir::new("osim_crosscheck_h0914");
    let csv = dir.join("human0914_paths.csv");
    let o = Command::new(&python)
        .arg(repo().join("tools/models/human0914_reference.py"))
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scone/Human0914.osim"))
        .arg(&csv)
        .output()
        .expect("run human0914_reference.py");
    assert!(
        o.status.success(),
        "human0914_reference.py: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    paths_follow(
        "human-h0914",
        &text,
        &H0914_MUSCLES,
        [H0914_ARM_TOL, H0914_LENGTH_SPREAD_TOL, H0914_LENGTH_MEAN_TOL],
    );
}

/// Our model `name`'s paths against a table of its source's musculotendon lengths and moment
/// arms as OpenSim computes them (the CSV of tools/models/human0914_reference.py or
/// rajagopal2016_reference.py: the source's hip flexion, knee flexion and dorsiflexion in
/// degrees, the length, the moment arms about hip_flexion_r, knee_angle_r (as minus the
/// flexion) and ankle_angle_r), for `muscles` (ours, the table's name, the source's tendon
/// slack length): every moment arm within `tol[0]` m, and every length the table's plus the
/// constant the model's tendon takes, within a spread of `tol[1]` and a mean of `tol[2]` m.
fn paths_follow(name: &str, text: &str, muscles: &[(&str, &str, f64)], tol: [f64; 3]) {
    let [arm_tol, spread_tol, mean_tol] = tol;
    let model = builtin(name);
    let tree = Tree::of(&model).unwrap();
    let index = |n: &str| tree.coordinates.iter().position(|c| c.name == n).unwrap();
    let (ia, ik, ih) = (index("ankle"), index("knee"), index("hip"));
    let mut diffs: std::collections::HashMap<&str, Vec<f64>> = Default::default();
    let (mut rows, mut worst_arm) = (0, 0.0f64);
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let x = |i: usize| f[i].parse::<f64>().unwrap();
        let Some(&(ours, _, _)) = muscles.iter().find(|m| m.1 == f[0]) else {
            panic!("OpenSim's table names an unknown muscle {}", f[0]);
        };
        // The source's hip flexion, knee flexion and dorsiflexion (deg) in our coordinates
        let mut pose: Vec<f64> = tree.coordinates.iter().map(|c| c.default).collect();
        pose[ih] = -x(2).to_radians();
        pose[ik] = x(3).to_radians();
        pose[ia] = std::f64::consts::FRAC_PI_2 - x(4).to_radians();
        let report = inspect(&model, &tree, &pose).unwrap();
        let m = report.iter().find(|m| m.name == ours).unwrap();
        diffs.entry(ours).or_default().push(m.length_m - x(5));
        // OpenSim's moment arm about its coordinate; each of ours runs the other way
        for (coordinate, col) in [("hip", 6), ("knee", 7), ("ankle", 8)] {
            let r = m.moment_arms_m.iter().find(|(c, _)| c == coordinate).unwrap().1;
            let dr = (-r - x(col)).abs();
            assert!(
                dr < arm_tol,
                "{name}: {ours} about the {coordinate} at {:?} deg: {:.4} m, OpenSim {:.4} m",
                &f[2..5],
                -r,
                x(col)
            );
            worst_arm = worst_arm.max(dr);
        }
        rows += 1;
    }
    assert!(rows > 300, "only {rows} rows from OpenSim");
    for &(ours, _, slack) in muscles {
        let d = &diffs[ours];
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        let spread = d.iter().cloned().fold(f64::MIN, f64::max) - d.iter().cloned().fold(f64::MAX, f64::min);
        let m = model.muscles.iter().find(|m| m.name == ours).unwrap();
        let taken = m.params.slack_length - slack;
        assert!(
            spread < spread_tol,
            "{ours}: length difference varies by {spread:.4} m"
        );
        assert!(
            (mean - taken).abs() < mean_tol,
            "{ours}: {mean:.4} m longer than OpenSim's on average, its tendon takes {taken:.4} m"
        );
        println!("{ours}: length {mean:+.4} m (spread {spread:.4} m), tendon +{taken:.4} m");
    }
    println!("{rows} rows: largest moment-arm difference {worst_arm:.4} m (tolerance {arm_tol})");
}

/// The table of models/human.json's source, as OpenSim 4.6 computes it from the
/// source's .osim (tools/models/rajagopal2016_reference.py, which says where to fetch it):
/// the muscle groups' lengths and moment arms, and their members' parameters.
const RAJAGOPAL_TABLE: &str = "docs/validation/rajagopal2016_paths.csv";
const RAJAGOPAL_MEMBERS: &str = "docs/validation/rajagopal2016_paths.members.csv";
/// Moment-arm tolerance of models/human.json against its source's table, m (the
/// fit's largest error over the jumping range is VAS's 12.1 mm at 120 deg of knee flexion,
/// where the source's patella raises it again; docs/validation/human_rajagopal_paths.csv).
const RAJAGOPAL_ARM_TOL: f64 = 0.0125;

/// models/human.json's paths against its source's table: every moment arm within
/// RAJAGOPAL_ARM_TOL, every length the table's plus the constant the tendon takes (its slack
/// length's excess over the group's force-weighted mean slack length). The table is OpenSim's
/// (a file in the repository: the source's .osim is not); the export cross-check above holds
/// the model itself against OpenSim.
#[test]
fn human_rajagopal_paths_follow_its_sources_table() {
    let members = std::fs::read_to_string(repo().join(RAJAGOPAL_MEMBERS)).unwrap();
    let header: Vec<&str> = members.lines().next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (cg, cm, cf, cs) = (
        col("group"),
        col("muscle"),
        col("max_force_n"),
        col("tendon_slack_length_m"),
    );
    // group -> (label "a+b+c", sum F, sum F L_slack)
    let mut groups: Vec<(String, String, f64, f64)> = Vec::new();
    for line in members.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (fm, ls): (f64, f64) = (f[cf].parse().unwrap(), f[cs].parse().unwrap());
        match groups.iter_mut().find(|g| g.0 == f[cg]) {
            Some(g) => {
                g.1 = format!("{}+{}", g.1, f[cm]);
                g.2 += fm;
                g.3 += fm * ls;
            }
            None => groups.push((f[cg].to_string(), f[cm].to_string(), fm, fm * ls)),
        }
    }
    let muscles: Vec<(&str, &str, f64)> = groups
        .iter()
        .map(|(g, label, f, fl)| (g.as_str(), label.as_str(), fl / f))
        .collect();
    assert_eq!(muscles.len(), 8, "{muscles:?}");
    let text = std::fs::read_to_string(repo().join(RAJAGOPAL_TABLE)).unwrap();
    paths_follow("human", &text, &muscles, [RAJAGOPAL_ARM_TOL, 0.02, 0.0005]);
}
