//! The `millard2012` and `degroote2016` curves, their slopes and the compliant tendon's static
//! fibre equilibrium against the real OpenSim 4.6 Python package, which
//! tools/opensim/curves_reference.py runs (a Python with `opensim` named by
//! JUMP_OPENSIM_PYTHON, else `python3`). Without the package the tests say so and pass, unless
//! JUMP_REQUIRE_OPENSIM=1 (as in CI), where they fail.
//!
//! Tolerances: curve values and slopes within 1e-9 relative (plus 1e-12 absolute, for values
//! at zero; measured: 1e-10 or better); OpenSim's Millard integrals (spline fits) within 5e-5,
//! De Groote's (closed form) within 1e-9; the equilibrium's fibre length and tendon force within 1e-6 relative (OpenSim
//! stops its Newton iteration at a force residual of 1e-8 F_max, De Groote's bisection at
//! 1e-10 of the normalised tendon force).

use serde_json::{json, Value};
use std::io::Write;
use std::process::{Command, Stdio};
use strand_sim::curves::{degroote, millard, Curves};
use strand_sim::MuscleParams;

/// The Python with opensim, or None (after saying why) when it is missing and not required.
fn opensim_python() -> Option<String> {
    let python = std::env::var("JUMP_OPENSIM_PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = Command::new(&python)
        .args(["-c", "import opensim"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if ok {
        return Some(python);
    }
    let why = format!(
        "the opensim Python package is not importable from `{python}` (set JUMP_OPENSIM_PYTHON \
         to a Python that has it: python3 -m venv v && v/bin/pip install opensim)"
    );
    if std::env::var("JUMP_REQUIRE_OPENSIM").as_deref() == Ok("1") {
        panic!("JUMP_REQUIRE_OPENSIM=1 but {why}");
    }
    eprintln!("skipped: {why}");
    None
}

/// Run the reference script on `query`; its answer is the last line of its stdout.
fn reference(python: &str, query: &Value) -> Value {
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tools/opensim/curves_reference.py"
    );
    let mut child = Command::new(python)
        .arg(script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run the reference script");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(query.to_string().as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "curves_reference.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let last = text.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("");
    let v: Value = serde_json::from_str(last).expect("the script's last line is JSON");
    assert!(
        v["version"].as_str().unwrap_or("").starts_with("4."),
        "OpenSim version {}",
        v["version"]
    );
    v
}

fn grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Compare ours with OpenSim's at every point; the worst relative error.
fn agree(what: &str, xs: &[f64], ours: impl Fn(f64) -> f64, theirs: &Value, rel: f64, abs: f64) -> f64 {
    let theirs = numbers(theirs);
    assert_eq!(theirs.len(), xs.len(), "{what}: point count");
    let mut worst: f64 = 0.0;
    for (&x, &t) in xs.iter().zip(&theirs) {
        let o = ours(x);
        let err = (o - t).abs();
        assert!(
            err <= rel * t.abs() + abs,
            "{what} at {x}: ours {o:.17e}, OpenSim {t:.17e} (difference {err:.3e})"
        );
        if t.abs() > 1e-6 {
            worst = worst.max(err / t.abs());
        }
    }
    eprintln!(
        "{what}: {} points, worst relative difference {worst:.2e}",
        xs.len()
    );
    worst
}

const REL: f64 = 1e-9;
const ABS: f64 = 1e-12;

#[test]
fn millard_curves_match_opensim() {
    let Some(python) = opensim_python() else { return };
    let e0 = 0.049;
    let active = grid(0.3, 2.0, 341);
    let passive = grid(0.8, 2.2, 281);
    let velocity = grid(-1.3, 1.3, 261);
    let tendon = grid(0.99, 1.0 + 3.0 * e0, 300);
    let integral = grid(0.9, 2.2, 131);
    let q = json!({ "millard": {
        "active": active, "passive": passive, "velocity": velocity,
        "passive_integral": integral,
        "tendon": { "strain": e0, "x": tendon },
    }});
    let r = &reference(&python, &q)["millard"];
    let a = millard::active_force_length_with_slope;
    agree(
        "Millard active f_L",
        &active,
        |x| a(x).0,
        &r["active"]["value"],
        REL,
        ABS,
    );
    agree(
        "Millard active f_L'",
        &active,
        |x| a(x).1,
        &r["active"]["slope"],
        REL,
        1e-9,
    );
    let p = millard::passive_force_length_with_slope;
    agree(
        "Millard passive f_P",
        &passive,
        |x| p(x).0,
        &r["passive"]["value"],
        REL,
        ABS,
    );
    agree(
        "Millard passive f_P'",
        &passive,
        |x| p(x).1,
        &r["passive"]["slope"],
        REL,
        1e-9,
    );
    let v = millard::force_velocity_with_slope;
    agree(
        "Millard f_V",
        &velocity,
        |x| v(x).0,
        &r["velocity"]["value"],
        REL,
        ABS,
    );
    agree(
        "Millard f_V'",
        &velocity,
        |x| v(x).1,
        &r["velocity"]["slope"],
        REL,
        1e-9,
    );
    let t = |x: f64| millard::tendon_force_with_slope(x - 1.0, e0);
    agree(
        "Millard tendon f_T",
        &tendon,
        |x| t(x).0,
        &r["tendon"]["value"],
        REL,
        ABS,
    );
    agree(
        "Millard tendon f_T'",
        &tendon,
        |x| t(x).1,
        &r["tendon"]["slope"],
        REL,
        1e-8,
    );
    // OpenSim's Bezier integrals are cubic-spline fits of a numerical quadrature, good to
    // about 2e-5 (ours are exact polynomials, held against quadrature in tests/curves.rs):
    // 5e-5.
    let ti = |x: f64| millard::tendon_force_integral(x - 1.0, e0);
    agree(
        "Millard tendon integral",
        &tendon,
        ti,
        &r["tendon"]["integral"],
        5e-5,
        1e-9,
    );
    let pi = millard::passive_force_length_integral;
    agree(
        "Millard passive integral",
        &integral,
        pi,
        &r["passive_integral"]["value"],
        5e-5,
        1e-9,
    );
}

#[test]
fn degroote_curves_match_opensim() {
    let Some(python) = opensim_python() else { return };
    let e0 = 0.049;
    let active = grid(0.2, 1.8, 321);
    let passive = grid(0.2, 1.8, 321);
    let velocity = grid(-1.0, 1.0, 201);
    let tendon = grid(0.98, 1.0 + 2.0 * e0, 300);
    let q = json!({ "degroote": {
        "active": active, "passive": passive, "velocity": velocity,
        "tendon": { "strain": e0, "x": tendon },
    }});
    let r = &reference(&python, &q)["degroote"];
    let a = degroote::active_force_length_with_slope;
    agree(
        "De Groote active f_L",
        &active,
        |x| a(x).0,
        &r["active"]["value"],
        REL,
        ABS,
    );
    agree(
        "De Groote active f_L'",
        &active,
        |x| a(x).1,
        &r["active"]["slope"],
        REL,
        1e-10,
    );
    let p = degroote::passive_force_length_with_slope;
    agree(
        "De Groote passive f_P",
        &passive,
        |x| p(x).0,
        &r["passive"]["value"],
        REL,
        ABS,
    );
    agree(
        "De Groote passive f_P'",
        &passive,
        |x| p(x).1,
        &r["passive"]["slope"],
        REL,
        ABS,
    );
    let pi = degroote::passive_force_length_integral;
    agree(
        "De Groote passive integral",
        &passive,
        pi,
        &r["passive"]["integral"],
        REL,
        ABS,
    );
    let v = degroote::force_velocity_with_slope;
    agree(
        "De Groote f_V",
        &velocity,
        |x| v(x).0,
        &r["velocity"]["value"],
        REL,
        ABS,
    );
    let t = |x: f64| degroote::tendon_force_with_slope(x - 1.0, e0);
    agree(
        "De Groote tendon f_T",
        &tendon,
        |x| t(x).0,
        &r["tendon"]["value"],
        REL,
        ABS,
    );
    agree(
        "De Groote tendon f_T'",
        &tendon,
        |x| t(x).1,
        &r["tendon"]["slope"],
        REL,
        ABS,
    );
    // OpenSim integrates from zero strain, so below it the integral is negative; ours is the
    // same function.
    let ti = |x: f64| degroote::tendon_force_integral(x - 1.0, e0);
    agree(
        "De Groote tendon integral",
        &tendon,
        ti,
        &r["tendon"]["integral"],
        REL,
        ABS,
    );
}

/// Compliant-tendon muscles at rest, at muscle-tendon lengths from slack to stretched and
/// activations 0.05-1: our static equilibrium fibre length and tendon force against OpenSim's
/// `equilibrateMuscles`.
#[test]
fn fibre_tendon_equilibrium_matches_opensim() {
    let Some(python) = opensim_python() else { return };
    let mut cases = Vec::new();
    let mut ours = Vec::new();
    for curves in [Curves::Millard2012, Curves::DeGroote2016] {
        for (f_max, l_opt, l_slack, e0) in [(1000.0, 0.1, 0.2, 0.049), (3000.0, 0.05, 0.3, 0.033)] {
            let p = MuscleParams {
                max_force: f_max,
                optimal_length: l_opt,
                slack_length: l_slack,
                rest_length: l_opt + l_slack,
                tendon_strain: e0,
                curves,
                ..MuscleParams::default()
            };
            for a in [0.05, 0.3, 0.7, 1.0] {
                for stretch in [0.7, 0.9, 1.0, 1.1, 1.25] {
                    let mtu = l_slack * (1.0 + 0.5 * e0) + stretch * l_opt;
                    cases.push(json!({
                        "curves": curves.name(), "max_force": f_max, "optimal_length": l_opt,
                        "slack_length": l_slack, "tendon_strain": e0, "mtu_length": mtu,
                        "activation": a,
                    }));
                    let lm = p.equilibrium_fibre_length(mtu, a);
                    let ft = f_max * p.tendon_force_with_slope(p.tendon_strain_at(mtu, lm)).0;
                    ours.push((curves, mtu, a, lm * l_opt, ft));
                }
            }
        }
    }
    let r = reference(&python, &json!({ "equilibrium": cases }));
    let theirs = r["equilibrium"].as_array().unwrap();
    assert_eq!(theirs.len(), ours.len());
    let mut worst: f64 = 0.0;
    for ((curves, mtu, a, lm, ft), t) in ours.iter().zip(theirs) {
        let (tl, tf) = (
            t["fiber_length"].as_f64().unwrap(),
            t["tendon_force"].as_f64().unwrap(),
        );
        let el = (lm - tl).abs() / tl;
        let ef = (ft - tf).abs() / tf.abs().max(1e-3);
        assert!(
            el < 1e-6 && ef < 1e-6,
            "{} at L = {mtu} m, a = {a}: fibre {lm} m against OpenSim's {tl} m, tendon force \
             {ft} N against {tf} N",
            curves.name()
        );
        worst = worst.max(el).max(ef);
    }
    eprintln!(
        "equilibrium: {} cases, worst relative difference {worst:.2e}",
        ours.len()
    );
}
