//! Physics validation of the engine and the models (docs/VALIDATION.md).
//!
//! ```sh
//! cargo run --release -p jump-report --example validate -- moment-arms [MODEL] [OUT.csv]
//! cargo run --release -p jump-report --example validate -- torque-angle [MODEL] [OUT.csv]
//! cargo run --release -p jump-report --example validate -- static [MODEL]
//! cargo run --release -p jump-report --example validate -- convergence RUN_DIR [T_MAX]
//! cargo run --release -p jump-report --example validate -- energy [MODEL]
//! cargo run --release -p jump-report --example validate -- trace RUN_DIR [FROM_STEP] [TO_STEP]
//! cargo run --release -p jump-report --example validate -- audit RUN_DIR [N_RANDOM]
//! cargo run --release -p jump-report --example validate -- restep RUN_DIR STEP
//! ```
//!
//! `MODEL` defaults to `models/human-calibrated.json`; `RUN_DIR` is a `jump optimize` run folder (its
//! `run.json` model copy and jump settings, its `result.json` best_params are used), read
//! through jump-report's typed records ([`jump_report::run_folder::from_run`]).

use jump_opt::cmaes_driver::{CmaesSettings, Objective, Optimizer};
use jump_opt::rollout::{JumpProblem, JumpSettings};
use jump_opt::spline::Controls;
use std::sync::Arc;
use strand_sim::{observe, Model, ModelSpec, Simulator, State};

type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// A state of `model` with the given joint angles (`angle(child) - angle(parent)`, rad);
/// joints not listed keep their angle of `base`. The first body keeps its pose from `base`;
/// every other body is placed from the joint where it is the child (parents before children,
/// as in the model format), so the hinge anchors coincide. Velocities are those of `base`.
pub fn posed_state(model: &Model, base: &State, angles: &[(usize, f64)]) -> State {
    let mut s = base.clone();
    for b in 0..model.bodies.len() {
        let Some((j, joint)) = model.joints.iter().enumerate().find(|(_, jt)| jt.child == b) else {
            continue;
        };
        let p = joint.parent;
        let q0 = base.q[3 * b + 2] - base.q[3 * p + 2];
        let q = angles
            .iter()
            .find(|(k, _)| *k == j)
            .map(|&(_, a)| a)
            .unwrap_or(q0);
        let pa = s.q[3 * p + 2];
        let (ps, pc) = pa.sin_cos();
        let r = joint.parent_anchor_at(q);
        let anchor = [
            s.q[3 * p] + pc * r[0] - ps * r[1],
            s.q[3 * p + 1] + ps * r[0] + pc * r[1],
        ];
        let a = pa + q;
        let (cs_, cc) = a.sin_cos();
        let c = joint.child_anchor;
        s.q[3 * b] = anchor[0] - (cc * c[0] - cs_ * c[1]);
        s.q[3 * b + 1] = anchor[1] - (cs_ * c[0] + cc * c[1]);
        s.q[3 * b + 2] = a;
    }
    s
}

fn joint_angle(model: &Model, s: &State, j: usize) -> f64 {
    let jt = &model.joints[j];
    s.q[3 * jt.child + 2] - s.q[3 * jt.parent + 2]
}

/// Lowest corner (y, m) over the ground's contact bodies.
fn min_corner_y(model: &Model, s: &State) -> f64 {
    let g = model.ground.as_ref().expect("ground");
    let mut bodies: Vec<usize> = g.contacts.iter().map(|&(b, _)| b).collect();
    bodies.dedup();
    bodies
        .iter()
        .flat_map(|&b| observe::body_corners(model, s, b))
        .map(|c| c[1])
        .fold(f64::MAX, f64::min)
}

fn load(path: &str) -> Res<Model> {
    Ok(Model::from_file(path)?)
}

fn with_timestep(model: &Model, h: f64) -> Res<Model> {
    let mut spec: ModelSpec = model.spec.clone();
    spec.timestep = h;
    Ok(Model::from_spec(spec)?)
}

// ------------------------------------------------------------------------------------------
// 1. moment arms
// ------------------------------------------------------------------------------------------

fn moment_arms(path: &str, out: Option<&str>) -> Res<()> {
    let model = load(path)?;
    let base = model.initial_state();
    let deg = std::f64::consts::PI / 180.0;
    let mut csv =
        String::from("joint,angle_deg,initial,muscle,moment_arm_m,fibre_length_norm,isometric_moment_nm\n");
    println!(
        "model {} ({path}); moment arm r = -dL/dq, q = angle(child) - angle(parent)",
        model.name()
    );
    for (j, jt) in model.joints.iter().enumerate() {
        let q0 = joint_angle(&model, &base, j);
        let [lo, hi] = jt.limits.unwrap_or([q0 - 1.5, q0 + 1.5]);
        // multiples of 15 deg inside the limits, plus the initial angle
        let mut grid: Vec<(f64, bool)> = Vec::new();
        let k0 = (lo / deg / 15.0).ceil() as i64;
        let k1 = (hi / deg / 15.0).floor() as i64;
        for k in k0..=k1 {
            grid.push((k as f64 * 15.0 * deg, false));
        }
        grid.push((q0, true));
        grid.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
        // muscles spanning the joint: non-zero moment arm somewhere on the grid
        let spanning: Vec<usize> = (0..model.muscles.len())
            .filter(|&m| {
                grid.iter().any(|&(q, _)| {
                    let s = posed_state(&model, &base, &[(j, q)]);
                    observe::moment_arm(&model, &s, m, j).abs() > 1e-6
                })
            })
            .collect();
        println!(
            "\njoint {} (limits {:.1}..{:.1} deg, initial {:.1} deg); moment arms in cm",
            jt.name,
            lo / deg,
            hi / deg,
            q0 / deg
        );
        print!("{:>9}", "q deg");
        for &m in &spanning {
            print!("{:>8}", model.muscles[m].name);
        }
        println!();
        let mut strength = String::new();
        for &(q, init) in &grid {
            let s = posed_state(&model, &base, &[(j, q)]);
            print!("{:>8.1}{}", q / deg, if init { "*" } else { " " });
            strength.push_str(&format!("{:>8.1}{}", q / deg, if init { "*" } else { " " }));
            let (mut pos, mut neg) = (0.0, 0.0);
            for &m in &spanning {
                let r = observe::moment_arm(&model, &s, m, j);
                // isometric moment at full activation, uniform strain along the strand (the
                // equilibrium of a frictionless sliding node): T(eps) r; with a compliant
                // tendon at the static fibre-tendon equilibrium
                let mu = &model.muscles[m];
                let l = observe::muscle_length(&model, &s, m);
                let eps = l / mu.params.rest_length - 1.0;
                let (t, lt) = if mu.params.compliant_tendon() {
                    let lm = mu.params.equilibrium_fibre_length(l, 1.0);
                    (mu.params.tendon_tension(eps, lm).force, lm)
                } else {
                    (
                        mu.params.tension(eps, 0.0, 1.0).force,
                        mu.params.normalized_length(eps),
                    )
                };
                let mom = t * r;
                if mom > 0.0 {
                    pos += mom
                } else {
                    neg += mom
                }
                strength.push_str(&format!(" {:>5.0}({:.2})", mom, lt));
                print!("{:>8.2}", 100.0 * r);
                csv.push_str(&format!(
                    "{},{:.3},{},{},{:.6},{:.4},{:.2}\n",
                    jt.name,
                    q / deg,
                    init,
                    mu.name,
                    r,
                    lt,
                    mom
                ));
            }
            strength.push_str(&format!("  sum+ {pos:>6.0} sum- {neg:>6.0}\n"));
            println!();
        }
        println!("isometric moment at full activation, N m (normalised fibre length l~), both legs:");
        print!("{:>9}", "q deg");
        for &m in &spanning {
            print!("{:>12}", model.muscles[m].name);
        }
        println!();
        print!("{strength}");
    }
    if let Some(out) = out {
        std::fs::write(out, csv)?;
        println!("\nwrote {out}");
    }
    Ok(())
}

// ------------------------------------------------------------------------------------------
// 1b. joint strength: torque against angle and angular velocity, per muscle
// ------------------------------------------------------------------------------------------

/// Fibre length l~ (and tension, N) of a compliant-tendon muscle at MTU length `l` under full
/// activation while its fibre shortens at the normalised velocity `v` (< 0 shortening): the
/// fibre-tendon equilibrium `f_T(e(l~)) = f_L(l~) f_V(v) + f_P(l~)`, by bisection. The tendon's
/// own rate of stretch is neglected (the fibre takes the whole MTU velocity): exact at `v = 0`.
fn equilibrium_at_velocity(p: &strand_sim::muscle_law::MuscleParams, l: f64, v: f64) -> (f64, f64) {
    let fv = p.force_velocity(v);
    let resid = |lm: f64| {
        p.tendon_force_with_slope(p.tendon_strain_at(l, lm)).0 - fv * p.force_length(lm) - p.passive(lm)
    };
    let mut hi = (l - p.slack_length) / p.optimal_length;
    if resid(hi) >= 0.0 {
        let lm = hi.max(p.fl_min);
        return (lm, p.max_force * (fv * p.force_length(lm) + p.passive(lm)));
    }
    let mut lo = hi - 0.05;
    let mut tries = 0;
    while resid(lo) <= 0.0 && tries < 60 {
        hi = lo;
        lo -= 0.05 * 2f64.powi(tries);
        tries += 1;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if resid(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let lm = 0.5 * (lo + hi);
    (lm, p.max_force * (fv * p.force_length(lm) + p.passive(lm)))
}

/// Every muscle's moment about every joint it spans over the joint's range (2.5 deg steps, the
/// other joints at their initial angles): active at full activation, isometric and shortening
/// at joint angular velocities of 1 to 8 rad/s in the direction of its own moment (concentric),
/// and passive (activation 0). Written as CSV for `tools/models/calibrate_strength.py`, which
/// fits the peak forces to dynamometry and plots model against data.
fn torque_angle(path: &str, out: Option<&str>) -> Res<()> {
    let model = load(path)?;
    let base = model.initial_state();
    let deg = std::f64::consts::PI / 180.0;
    let mut csv = String::from(
        "joint,angle_deg,muscle,max_force_n,moment_arm_m,omega_rad_s,fibre_length_norm,active_moment_nm,passive_moment_nm\n",
    );
    for (j, jt) in model.joints.iter().enumerate() {
        let q0 = joint_angle(&model, &base, j);
        let [lo, hi] = jt.limits.unwrap_or([q0 - 1.5, q0 + 1.5]);
        let n = ((hi - lo) / (2.5 * deg)).floor() as usize;
        for k in 0..=n {
            let q = lo + k as f64 * 2.5 * deg;
            let s = posed_state(&model, &base, &[(j, q)]);
            for (m, mu) in model.muscles.iter().enumerate() {
                let r = observe::moment_arm(&model, &s, m, j);
                if r.abs() < 1e-6 {
                    continue;
                }
                let l = observe::muscle_length(&model, &s, m);
                let p = &mu.params;
                let eps = l / p.rest_length - 1.0;
                let passive = if p.compliant_tendon() {
                    let lm = p.equilibrium_fibre_length(l, 0.0);
                    p.tendon_tension(eps, lm).force
                } else {
                    p.tension(eps, 0.0, 0.0).force
                };
                for w in [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0] {
                    // shortening speed of the MTU, m/s, in fibre units
                    let v = -r.abs() * w / (p.optimal_length * p.max_velocity);
                    let (lm, t) = if p.compliant_tendon() {
                        equilibrium_at_velocity(p, l, v)
                    } else {
                        let lm = p.normalized_length(eps);
                        let rate = -r.abs() * w / p.rest_length;
                        (lm, p.tension(eps, rate, 1.0).force)
                    };
                    csv.push_str(&format!(
                        "{},{:.3},{},{},{:.6},{},{:.4},{:.3},{:.3}\n",
                        jt.name,
                        q / deg,
                        mu.name,
                        p.max_force,
                        r,
                        w,
                        lm,
                        t * r,
                        passive * r
                    ));
                }
            }
        }
    }
    match out {
        Some(out) => {
            std::fs::write(out, csv)?;
            println!("wrote {out}");
        }
        None => print!("{csv}"),
    }
    Ok(())
}

// ------------------------------------------------------------------------------------------
// 2. static sanity: collapse and co-contraction
// ------------------------------------------------------------------------------------------

struct Hold {
    model: Arc<Model>,
    seconds: f64,
}

/// Constant excitations (one per muscle, clamped): track the CoM for `seconds`.
struct HoldReport {
    max_dy: f64,
    max_dx: f64,
    final_dy: f64,
    min_corner: f64,
    failed: bool,
}

impl Hold {
    fn run(&self, u: &[f64]) -> HoldReport {
        let mut sim = Simulator::new(self.model.clone());
        let c0 = observe::center_of_mass(&self.model, sim.state());
        let u: Vec<f64> = u.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        let n = (self.seconds / self.model.timestep).round() as usize;
        let mut r = HoldReport {
            max_dy: 0.0,
            max_dx: 0.0,
            final_dy: 0.0,
            min_corner: f64::MAX,
            failed: false,
        };
        for _ in 0..n {
            if sim.step(&u).is_err() {
                r.failed = true;
                break;
            }
            let c = observe::center_of_mass(&self.model, sim.state());
            r.max_dy = r.max_dy.max((c[1] - c0[1]).abs());
            r.max_dx = r.max_dx.max((c[0] - c0[0]).abs());
            r.final_dy = c[1] - c0[1];
            r.min_corner = r.min_corner.min(min_corner_y(&self.model, sim.state()));
        }
        r
    }
}

impl Objective for Hold {
    fn dim(&self) -> usize {
        self.model.muscles.len()
    }
    fn evaluate(&self, x: &[f64]) -> f64 {
        let r = self.run(x);
        if r.failed {
            return 10.0;
        }
        let mean_a = x.iter().map(|v| v.clamp(0.0, 1.0)).sum::<f64>() / x.len() as f64;
        r.max_dy + 0.5 * r.max_dx + 0.002 * mean_a
    }
}

fn static_checks(path: &str) -> Res<()> {
    let model = Arc::new(load(path)?);
    let nm = model.muscles.len();
    // (a) zero activation: collapse without penetrating the ground
    let mut sim = Simulator::new(model.clone());
    let c0 = observe::center_of_mass(&model, sim.state());
    let e0 = sim.energy().total();
    let (mut min_y, mut min_y_t, mut e_max, mut e_max_t) = (f64::MAX, 0.0, f64::MIN, 0.0);
    let mut first_touch: Vec<Option<f64>> = vec![None; model.bodies.len()];
    let n = (1.5 / model.timestep).round() as usize;
    let zeros = vec![0.0; nm];
    for _ in 0..n {
        sim.step(&zeros)?;
        let s = sim.state().clone();
        let y = min_corner_y(&model, &s);
        if y < min_y {
            min_y = y;
            min_y_t = s.time;
        }
        for (b, t) in first_touch.iter_mut().enumerate() {
            let low = observe::body_corners(&model, &s, b)
                .iter()
                .map(|c| c[1])
                .fold(f64::MAX, f64::min);
            if t.is_none() && low < 1e-3 && b != model.ground.as_ref().unwrap().body {
                *t = Some(s.time);
            }
        }
        let e = sim.energy().total() - e0;
        if e > e_max {
            e_max = e;
            e_max_t = s.time;
        }
    }
    let s = sim.state();
    let c1 = observe::center_of_mass(&model, s);
    println!("zero activation, 1.5 s (h = {} s):", model.timestep);
    println!("  min corner y over the rollout {min_y:.3e} m (at t = {min_y_t:.4} s)");
    println!(
        "  CoM y {:.4} -> {:.4} m (drop {:.3} m)",
        c0[1],
        c1[1],
        c0[1] - c1[1]
    );
    for (b, t) in first_touch.iter().enumerate() {
        if let Some(t) = t {
            println!(
                "  body {} reaches the ground (corner < 1 mm) at t = {t:.3} s",
                model.bodies[b].name
            );
        }
    }
    let deg = 180.0 / std::f64::consts::PI;
    for (j, jt) in model.joints.iter().enumerate() {
        println!(
            "  joint {}: {:.1} -> {:.1} deg",
            jt.name,
            joint_angle(&model, &model.initial_state(), j) * deg,
            joint_angle(&model, s, j) * deg
        );
    }
    println!("  energy: E(0) = {e0:.2} J, max E(t) - E(0) = {e_max:+.4} J (t = {e_max_t:.4} s), E(end) - E(0) = {:+.2} J",
        sim.energy().total() - e0);

    // (b) uniform co-contraction
    let hold = Hold {
        model: model.clone(),
        seconds: 1.0,
    };
    println!("\nuniform constant excitation c, 1 s:  c  max|dy_com|  max|dx_com|  final dy");
    for k in 0..=10 {
        let c = k as f64 / 10.0;
        let r = hold.run(&vec![c; nm]);
        println!(
            "  {c:.1}  {:.4}  {:.4}  {:+.4}{}",
            r.max_dy,
            r.max_dx,
            r.final_dy,
            if r.failed { "  (failed)" } else { "" }
        );
    }
    // (c) per-muscle constants by a small CMA-ES
    let settings = CmaesSettings {
        seed: 1,
        population: 12,
        sigma: 0.2,
        max_generations: 30,
        threads: 2,
        ..CmaesSettings::default()
    };
    let res = Optimizer::new(&hold, &vec![0.2; nm]).settings(settings).run()?;
    let u: Vec<f64> = res.best_x.iter().map(|v| v.clamp(0.0, 1.0)).collect();
    let r = hold.run(&u);
    println!("\nper-muscle constants (CMA-ES seed 1, 12 x 30, cost max|dy| + 0.5 max|dx| + 0.002 mean a):");
    for (m, v) in model.muscles.iter().zip(&u) {
        print!("  {}={v:.3}", m.name);
    }
    println!();
    println!(
        "  1 s: max|dy_com| {:.4} m, max|dx_com| {:.4} m, final dy {:+.4} m, min corner {:.2e} m",
        r.max_dy, r.max_dx, r.final_dy, r.min_corner
    );
    let r2 = Hold {
        model: model.clone(),
        seconds: 2.0,
    }
    .run(&u);
    println!(
        "  2 s: max|dy_com| {:.4} m, max|dx_com| {:.4} m, final dy {:+.4} m",
        r2.max_dy, r2.max_dx, r2.final_dy
    );
    println!(
        "  rust: [{}]",
        u.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(", ")
    );
    Ok(())
}

// ------------------------------------------------------------------------------------------
// 4. step-size convergence
// ------------------------------------------------------------------------------------------

/// Time steps in seconds from a comma-separated list in milliseconds (`"0.5,0.25"`).
fn time_steps_ms(list: &str) -> Result<Vec<f64>, std::num::ParseFloatError> {
    list.split(',')
        .map(|h| h.parse::<f64>().map(|h| h * 1e-3))
        .collect()
}

/// The model copy and jump settings of the run folder `run` (its run.json) and its best
/// parameters (its result.json), checked against the model: every muscle's knots, with the
/// settings' `symmetric` off (a symmetric run's pairs then get their shared knots each, the
/// same rollout bit for bit).
fn run_params(run: &str) -> Res<(Model, JumpSettings, Vec<f64>)> {
    let replay = jump_report::run_folder::from_run(std::path::Path::new(run))?;
    let model = Arc::unwrap_or_clone(replay.model);
    let settings = JumpSettings {
        symmetric: false,
        ..replay.settings.jump
    };
    Ok((model, settings, replay.knots))
}

fn convergence(run: &str, t_max: Option<f64>) -> Res<()> {
    let (model, mut settings, x) = run_params(run)?;
    if let Some(t) = t_max {
        settings.t_max = t;
    }
    println!(
        "run {run}: model {}, measure {:?}, base h = {} s",
        model.name(),
        settings.measure,
        model.timestep
    );
    println!(
        "{:>10} {:>10} {:>10} {:>9} {:>9} {:>9} {:>10} {:>7} {:>6}",
        "h_ms", "H_m", "dH_vs_h/2_mm", "rise_m", "dip_m", "t_off_s", "vy_off", "stop", "fallbk"
    );
    let hs = [2.0e-3, 1.0e-3, 0.5e-3, 0.25e-3, 0.125e-3];
    // A time step whose model does not load or whose rollout fails prints as a failed row
    // with its error; the other time steps still print, and no |dH| is taken against it.
    let rollout_at = |h: f64| -> Res<jump_opt::rollout::RolloutReport> {
        let m = Arc::new(with_timestep(&model, h)?);
        let p = JumpProblem::new(m, settings.clone())?;
        let r = p.rollout(&x)?;
        match (&r.failure, &r.detail) {
            (Some(kind), detail) => {
                Err(format!("{}: {}", kind.name(), detail.as_deref().unwrap_or("-")).into())
            }
            (None, _) => Ok(r),
        }
    };
    let rows: Vec<_> = hs.iter().map(|&h| (h, rollout_at(h))).collect();
    for i in 0..rows.len() {
        let (h, r) = &rows[i];
        let r = match r {
            Ok(r) => r,
            Err(e) => {
                println!("{:>10.3} failed: {e}", h * 1e3);
                continue;
            }
        };
        let d = match rows.get(i + 1) {
            Some((_, Ok(r2))) => Some(1e3 * (r.height_m - r2.height_m)),
            _ => None,
        };
        println!(
            "{:>10.3} {:>10.5} {:>10} {:>9.4} {:>9.4} {:>9} {:>10} {:>7} {:>6}",
            h * 1e3,
            r.height_m,
            d.map(|d| format!("{d:+.2}")).unwrap_or_default(),
            r.com_rise_m,
            r.com_dip_m,
            r.takeoff_time_s.map(|t| format!("{t:.4}")).unwrap_or("-".into()),
            r.takeoff_com_vy_m_s
                .map(|t| format!("{t:.3}"))
                .unwrap_or("-".into()),
            format!("{:?}", r.stop_reason),
            r.fallbacks
        );
    }
    // fixed-time comparison: CoM and measure point at t = 0.3 s
    println!("\nfixed-time state at t = 0.3 s (same excitations):");
    let controls = Controls::from_params(&x, model.muscles.len(), settings.knots, settings.duration)?;
    let measure = match &settings.measure {
        Some(n) => model.measure_index(n).unwrap(),
        None => 0,
    };
    for &h in &hs {
        let m = match with_timestep(&model, h) {
            Ok(m) => Arc::new(m),
            Err(e) => {
                println!("  h {:.3} ms: failed: {e}", h * 1e3);
                continue;
            }
        };
        let mut sim = Simulator::new(m.clone());
        let n = (0.3 / h).round() as usize;
        let mut u = vec![0.0; m.muscles.len()];
        let mut failed = None;
        for _ in 0..n {
            controls.excitations_into(sim.state().time, &mut u);
            if let Err(e) = sim.step(&u) {
                failed = Some(e);
                break;
            }
        }
        // The rollout may have ended (a landing) before 0.3 s: a step failing after it is
        // reported for this h, and the other time steps still print.
        if let Some(e) = failed {
            println!("  h {:.3} ms: no state at 0.3 s: {e}", h * 1e3);
            continue;
        }
        let c = observe::center_of_mass(&m, sim.state());
        let y = observe::measure_position(&m, sim.state(), measure)[1];
        println!(
            "  h {:.3} ms: CoM ({:.5}, {:.5}) m, measure y {:.5} m",
            h * 1e3,
            c[0],
            c[1],
            y
        );
    }
    Ok(())
}

/// Contact events of a run's best parameters at each time step: friction pin engage/release
/// (time, x), takeoffs and touchdowns of the friction body, phase changes. Where the rollouts
/// of two time steps part, this shows which event moved.
fn events(run: &str, hs: &[f64]) -> Res<()> {
    let (model, settings, x) = run_params(run)?;
    for &h in hs {
        let m = Arc::new(with_timestep(&model, h)?);
        let p = JumpProblem::new(m.clone(), settings.clone())?;
        let mut ws = strand_sim::Workspace::new(&m);
        let mut last = strand_sim::ContactState::default();
        let mut last_phase = None;
        let mut lines = Vec::new();
        let mut first = true;
        let r = p.rollout_with(&x, &mut ws, |f| {
            let c = &f.state.contact;
            let t = f.state.time;
            if first {
                last = c.clone();
                first = false;
            }
            match (last.pin_x, c.pin_x) {
                (Some(_), None) => lines.push(format!("{t:.4} pin released")),
                (None, Some(px)) => lines.push(format!("{t:.4} pin engaged at x {px:.5}")),
                _ => {}
            }
            if c.takeoffs > last.takeoffs {
                lines.push(format!("{t:.4} takeoff {}", c.takeoffs));
            }
            if c.touchdowns > last.touchdowns {
                lines.push(format!("{t:.4} touchdown {}", c.touchdowns));
            }
            if last_phase != Some(f.phase) {
                lines.push(format!("{t:.4} phase {}", f.phase.name()));
                last_phase = Some(f.phase);
            }
            last = c.clone();
        })?;
        println!(
            "h {:.4} ms: H {:.5} m, stop {:?}",
            h * 1e3,
            r.height_m,
            r.stop_reason
        );
        for l in lines {
            println!("    {l}");
        }
    }
    Ok(())
}

/// Samples of a run's best parameters at several time steps, every `dt` from `from` to `to`
/// (s): CoM height and vertical velocity, the friction body's lowest corner, the pin, the
/// joint angles and the muscles' peak segment tensions; to see where two time steps part.
fn samples(run: &str, hs: &[f64], from: f64, to: f64, dt: f64) -> Res<()> {
    let (model, settings, x) = run_params(run)?;
    let controls = Controls::from_params(&x, model.muscles.len(), settings.knots, settings.duration)?;
    for &h in hs {
        let m = Arc::new(with_timestep(&model, h)?);
        let mut sim = Simulator::new(m.clone());
        let mut ws = strand_sim::Workspace::new(&m);
        let mut u = vec![0.0; m.muscles.len()];
        println!("h {:.4} ms", h * 1e3);
        let mut next = from;
        while sim.state().time < to + 0.5 * h {
            if sim.state().time >= next - 0.5 * h {
                let s = sim.state();
                let c = observe::center_of_mass(&m, s);
                let cv = observe::center_of_mass_velocity(&m, s);
                let segs = observe::segments(&m, s, &mut ws);
                let forces: Vec<String> = (0..m.muscles.len())
                    .map(|i| {
                        let f = segs
                            .iter()
                            .filter(|g| g.muscle == i)
                            .map(|g| g.tension)
                            .fold(0.0, f64::max);
                        format!("{:.0}", f)
                    })
                    .collect();
                let ang: Vec<String> = m
                    .joints
                    .iter()
                    .map(|j| {
                        format!(
                            "{:.2}",
                            (s.q[3 * j.child + 2] - s.q[3 * j.parent + 2]).to_degrees()
                        )
                    })
                    .collect();
                if let Some(name) = std::env::var_os("SAMPLE_MUSCLE") {
                    let i = m
                        .muscle_index(name.to_str().unwrap_or_default())
                        .ok_or("SAMPLE_MUSCLE: no such muscle")?;
                    let detail: Vec<String> = segs
                        .iter()
                        .filter(|g| g.muscle == i)
                        .map(|g| {
                            format!(
                                "(ds {:.4} l {:.4} eps {:+.4} T {:.0})",
                                g.material_length, g.length, g.strain, g.tension
                            )
                        })
                        .collect();
                    println!("    {}: {}", m.muscles[i].name, detail.join(" "));
                }
                let st = sim.workspace().stats();
                println!(
                    "  t {:.4} relin {} splits {} com_y {:.5} vy {:+.4} low {:+.2e} pin {:?} ang [{}] T [{}]",
                    s.time,
                    st.relinearizations,
                    st.impact_splits,
                    c[1],
                    cv[1],
                    min_corner_y(&m, s),
                    s.contact.pin_x.map(|x| (x * 1e5).round() / 1e5),
                    ang.join(" "),
                    forces.join(" ")
                );
                next += dt;
            }
            controls.excitations_into(sim.state().time, &mut u);
            sim.step(&u)?;
        }
    }
    Ok(())
}

// ------------------------------------------------------------------------------------------
// energy: a passive drop from 0.2 m, and conservation in the air
// ------------------------------------------------------------------------------------------

fn energy(path: &str) -> Res<()> {
    let base = load(path)?;
    let nm = base.muscles.len();
    for lift in [0.2, 1.5] {
        let mut spec = base.spec.clone();
        let p = spec.bodies[0].position.unwrap();
        spec.bodies[0].position = Some([p[0], p[1] + lift]);
        // A drop: it starts in the air on purpose (the model checks refuse that otherwise).
        spec.starts_airborne = true;
        // a spin of the trunk relative to the legs (projected onto the joints by the first step)
        let model = Arc::new(Model::from_spec(spec)?);
        let mut sim = Simulator::new(model.clone());
        sim.step(&vec![0.0; nm])?;
        let e1 = sim.energy();
        let (mut emax, mut emin, mut miny) = (f64::MIN, f64::MAX, f64::MAX);
        let mut t_touch = None;
        let n = (0.8 / model.timestep).round() as usize;
        for _ in 0..n {
            sim.step(&vec![0.0; nm])?;
            let e = sim.energy().total() - e1.total();
            if t_touch.is_none() {
                emax = emax.max(e);
                emin = emin.min(e);
            }
            let y = min_corner_y(&model, sim.state());
            if y < 1e-3 && t_touch.is_none() {
                t_touch = Some(sim.state().time);
            }
            miny = miny.min(y);
        }
        let eend = sim.energy().total() - e1.total();
        println!(
            "drop from +{lift} m, zero activation, 0.8 s: E after step 1 = {:.3} J (kin {:.3}, grav {:.3}, elastic {:.3})",
            e1.total(),
            e1.kinetic,
            e1.gravity,
            e1.elastic
        );
        println!(
            "  before touchdown ({}): E(t) - E(1) in [{emin:+.2e}, {emax:+.2e}] J;  after: E(end) - E(1) = {eend:+.2} J; min corner y {miny:.3e} m",
            t_touch.map(|t| format!("t < {t:.4} s")).unwrap_or("no touchdown".into())
        );
    }
    Ok(())
}

// ------------------------------------------------------------------------------------------
// trace: replay a run's best parameters and print joint gaps, angles and solver path per step
// ------------------------------------------------------------------------------------------

fn trace(run: &str, from: usize, to: usize) -> Res<()> {
    let (model, settings, x) = run_params(run)?;
    let model = Arc::new(model);
    let p = JumpProblem::new(model.clone(), settings)?;
    let mut ws = strand_sim::Workspace::new(&model);
    let mut k = 0usize;
    let mut prev_fallbacks = 0u64;
    let deg = 180.0 / std::f64::consts::PI;
    p.rollout_with(&x, &mut ws, |f| {
        k += 1;
        let fb = f.workspace.stats().fallbacks;
        if k >= from && k <= to {
            let s = f.state;
            let mut gaps = String::new();
            for jt in &model.joints {
                let a = observe::point_position(s, jt.parent, jt.parent_anchor_at(jt.angle(&s.q)));
                let b = observe::point_position(s, jt.child, jt.child_anchor);
                gaps.push_str(&format!(
                    " {}:{:.1e}",
                    jt.name,
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
                ));
            }
            let angles: Vec<String> = (0..model.bodies.len())
                .map(|b| format!("{:.1}", s.q[3 * b + 2] * deg))
                .collect();
            println!(
                "step {k:5} t {:.4} {:>7} angles [{}] gaps{} min_corner {:.2e} pin {:?} clarabel {}",
                s.time,
                f.phase.name(),
                angles.join(", "),
                gaps,
                min_corner_y(&model, s),
                s.contact.pin_x.map(|x| (x * 1e4).round() / 1e4),
                fb - prev_fallbacks
            );
        }
        prev_fallbacks = fb;
    })?;
    Ok(())
}

/// Worst constraint violation of one rollout: (max hinge gap m, min corner y m, steps with a
/// gap > 1 mm or a corner below -1 mm, report).
fn audit_one(
    p: &JumpProblem,
    ws: &mut strand_sim::Workspace,
    x: &[f64],
) -> Res<(f64, f64, usize, jump_opt::rollout::RolloutReport)> {
    let model = p.model().clone();
    let (mut gap, mut low, mut bad) = (0.0f64, f64::MAX, 0usize);
    let r = p.rollout_with(x, ws, |f| {
        let s = f.state;
        let mut g = 0.0f64;
        for jt in &model.joints {
            let a = observe::point_position(s, jt.parent, jt.parent_anchor_at(jt.angle(&s.q)));
            let b = observe::point_position(s, jt.child, jt.child_anchor);
            g = g.max(((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt());
        }
        let y = min_corner_y(&model, s);
        if g > 1e-3 || y < -1e-3 {
            bad += 1;
        }
        gap = gap.max(g);
        low = low.min(y);
    })?;
    Ok((gap, low, bad, r))
}

/// Audit a run's best parameters and `n` random parameter vectors (uniform in [-0.5, 1.5],
/// a fixed LCG seed) for blow-ups: hinge gaps and ground penetration after a step.
fn audit(run: &str, n: usize) -> Res<()> {
    let (model, settings, x) = run_params(run)?;
    let model = Arc::new(model);
    let p = JumpProblem::new(model.clone(), settings)?;
    let mut ws = strand_sim::Workspace::new(&model);
    let (g, y, bad, r) = audit_one(&p, &mut ws, &x)?;
    println!(
        "best params of {run}: max hinge gap {g:.2e} m, min corner y {y:.2e} m, bad steps {bad}, H {:.4} m, stop {:?}",
        r.height_m, r.stop_reason
    );
    let mut seed: u64 = 0x9E3779B97F4A7C15;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut n_bad, mut worst_gap, mut worst_low, mut n_fail) = (0usize, 0.0f64, f64::MAX, 0usize);
    let mut hs = Vec::new();
    for _ in 0..n {
        let xr: Vec<f64> = (0..p.dim()).map(|_| -0.5 + 2.0 * rnd()).collect();
        let (g, y, bad, r) = audit_one(&p, &mut ws, &xr)?;
        if bad > 0 {
            n_bad += 1;
            hs.push(r.height_m);
        }
        if r.stop_reason.is_failure() {
            n_fail += 1;
        }
        worst_gap = worst_gap.max(g);
        worst_low = worst_low.min(y);
    }
    println!(
        "{n} random parameter vectors: {n_bad} with a blow-up step (gap > 1 mm or corner < -1 mm), {n_fail} flagged diverged/solver_failed; worst gap {worst_gap:.2e} m, lowest corner {worst_low:.2e} m"
    );
    if !hs.is_empty() {
        hs.sort_by(|a, b| a.partial_cmp(b).unwrap());
        println!(
            "  H of the blown-up rollouts: min {:.3} median {:.3} max {:.3} m",
            hs[0],
            hs[hs.len() / 2],
            hs[hs.len() - 1]
        );
    }
    Ok(())
}

/// Re-take step `k` of a run's best rollout from the state before it, in each solver mode, and
/// report the velocity, hinge gaps and lowest corner it produces.
fn restep(run: &str, k: usize) -> Res<()> {
    let (model, settings, x) = run_params(run)?;
    let model = Arc::new(model);
    let p = JumpProblem::new(model.clone(), settings)?;
    let mut ws = strand_sim::Workspace::new(&model);
    let mut i = 0usize;
    let mut before: Option<State> = None;
    let mut exc: Vec<f64> = Vec::new();
    let mut last = model.initial_state();
    p.rollout_with(&x, &mut ws, |f| {
        i += 1;
        if i == k {
            before = Some(last.clone());
            exc = f.excitation.to_vec();
        }
        last = f.state.clone();
    })?;
    let before = before.ok_or("step beyond the rollout")?;
    println!(
        "state before step {k} (t = {:.4} s): v = {:?}",
        before.time,
        before
            .v
            .iter()
            .map(|v| (v * 1e3).round() / 1e3)
            .collect::<Vec<_>>()
    );
    println!(
        "  activations {:?}",
        before
            .activation
            .iter()
            .map(|v| (v * 1e3).round() / 1e3)
            .collect::<Vec<_>>()
    );
    println!(
        "  active rows {:?}, contact {:?}",
        before.active_rows, before.contact
    );
    let nb = 3 * model.bodies.len();
    println!("  sliding/free node coordinates before: {:?}", &before.q[nb..]);
    for m in &model.muscles {
        let dofs: Vec<usize> = m.nodes.iter().filter_map(|n| n.dof).collect();
        if !dofs.is_empty() {
            println!(
                "    {}: rest length {:.4} m, node coordinates {dofs:?}",
                m.name, m.params.rest_length
            );
        }
    }
    for mode in [
        strand_sim::SolverMode::Auto,
        strand_sim::SolverMode::FastOnly,
        strand_sim::SolverMode::Clarabel,
    ] {
        let mut w = strand_sim::Workspace::new(&model);
        w.set_solver_mode(mode);
        let mut s = before.clone();
        let r = strand_sim::step(&model, &mut s, &mut w, &exc);
        let mut gap = 0.0f64;
        for jt in &model.joints {
            let a = observe::point_position(&s, jt.parent, jt.parent_anchor_at(jt.angle(&s.q)));
            let b = observe::point_position(&s, jt.child, jt.child_anchor);
            gap = gap.max(((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt());
        }
        let vmax = s.v.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        println!(
            "  {mode:?}: {:?}; max |v| {vmax:.3}, max hinge gap {gap:.2e} m, min corner {:.2e} m, active rows {:?}, stats {:?}",
            r.map(|i| (i.fast_path, i.iterations)).map_err(|e| e.to_string()),
            min_corner_y(&model, &s),
            s.active_rows,
            w.stats()
        );
        println!(
            "    v = {:?}",
            s.v.iter().map(|v| (v * 1e3).round() / 1e3).collect::<Vec<_>>()
        );
        println!("    sliding/free node coordinates after: {:?}", &s.q[nb..]);
        println!(
            "    q - (q_before + h v) = {:?}",
            (0..s.q.len())
                .map(|i| ((s.q[i] - before.q[i] - model.timestep * s.v[i]) * 1e5).round() / 1e5)
                .collect::<Vec<_>>()
        );
    }
    Ok(())
}

fn main() -> Res<()> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize| args.get(i).map(String::as_str);
    match arg(1) {
        Some("moment-arms") => moment_arms(arg(2).unwrap_or("models/human-calibrated.json"), arg(3)),
        Some("torque-angle") => torque_angle(arg(2).unwrap_or("models/human-calibrated.json"), arg(3)),
        Some("static") => static_checks(arg(2).unwrap_or("models/human-calibrated.json")),
        Some("convergence") => convergence(
            arg(2).ok_or("convergence RUN_DIR [T_MAX]")?,
            arg(3).map(|s| s.parse()).transpose()?,
        ),
        Some("energy") => energy(arg(2).unwrap_or("models/human-calibrated.json")),
        Some("trace") => trace(
            arg(2).ok_or("trace RUN_DIR [FROM_STEP] [TO_STEP]")?,
            arg(3).map(|s| s.parse()).transpose()?.unwrap_or(1),
            arg(4).map(|s| s.parse()).transpose()?.unwrap_or(20),
        ),
        Some("events") => events(
            arg(2).ok_or("events RUN_DIR [H_MS,H_MS,...]")?,
            &time_steps_ms(arg(3).unwrap_or("1,0.5,0.25,0.125"))?,
        ),
        Some("samples") => samples(
            arg(2).ok_or("samples RUN_DIR H_MS,H_MS FROM TO DT")?,
            &time_steps_ms(arg(3).unwrap_or("0.5,0.25"))?,
            arg(4).map(|s| s.parse()).transpose()?.unwrap_or(0.0),
            arg(5).map(|s| s.parse()).transpose()?.unwrap_or(0.4),
            arg(6).map(|s| s.parse()).transpose()?.unwrap_or(0.01),
        ),
        Some("audit") => audit(
            arg(2).ok_or("audit RUN_DIR [N_RANDOM]")?,
            arg(3).map(|s| s.parse()).transpose()?.unwrap_or(200),
        ),
        Some("restep") => restep(
            arg(2).ok_or("restep RUN_DIR STEP")?,
            arg(3).ok_or("restep RUN_DIR STEP")?.parse()?,
        ),
        _ => Err(
            "usage: validate moment-arms|torque-angle|static|convergence|energy|trace|events|samples|audit|restep ..."
                .into(),
        ),
    }
}
