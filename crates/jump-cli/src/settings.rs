//! Run settings resolved from the command line's flags (the types, and run.json's
//! [`jump_report::RunJson`], are in jump-report's `settings`).

use crate::cli::OptimizeFlags;
use jump_opt::cmaes_driver::{Bounds, CmaesSettings};
use jump_opt::rollout::JumpSettings;
pub use jump_report::settings::{InitialMean, RunJson, RunSettings};
use strand_sim::Model;

pub use jump_opt::cmaes_driver::default_threads;

/// Below this `--population` a warning says CMA-ES hardly learns: 4, the smallest population
/// of Hansen's default `4 + 3 ln n` (two parents).
pub const MIN_SENSIBLE_POPULATION: u64 = 4;

fn check(name: &str, v: f64, ok: bool, fix: &str) -> anyhow::Result<()> {
    if !v.is_finite() || !ok {
        return Err(crate::Error::Input(format!("--{name} {v}: {fix}")).into());
    }
    Ok(())
}

/// `--knot-bounds LO,HI`: two finite numbers, LO below HI.
fn parse_bounds(text: &str) -> anyhow::Result<Bounds> {
    let bad = || {
        crate::Error::Input(format!(
            "--knot-bounds {text}: give two numbers LO,HI with LO < HI, such as 0,1 or -1,2"
        ))
    };
    let (lo, hi) = text.split_once(',').ok_or_else(bad)?;
    let lower: f64 = lo.trim().parse().map_err(|_| bad())?;
    let upper: f64 = hi.trim().parse().map_err(|_| bad())?;
    let b = Bounds { lower, upper };
    if !b.is_valid() || lower.abs() > 100.0 || upper.abs() > 100.0 {
        return Err(bad().into());
    }
    Ok(b)
}

/// Run settings from the command line's flags (a trait, as [`RunSettings`] lives in
/// jump-report).
pub trait FromFlags: Sized {
    /// Resolve flags over the defaults for `model`.
    fn from_flags(flags: &OptimizeFlags, model: &Model) -> anyhow::Result<Self>;
}

impl FromFlags for RunSettings {
    /// Resolve flags over the defaults for `model`.
    fn from_flags(flags: &OptimizeFlags, model: &Model) -> anyhow::Result<RunSettings> {
        let mut jump = JumpSettings {
            measure: Some(match &flags.measure {
                Some(m) => m.clone(),
                None => model.measures.first().map(|m| m.name.clone()).ok_or_else(|| {
                    crate::Error::Input(format!("model \"{}\" has no measurement point", model.name()))
                })?,
            }),
            objective: flags.objective.map(|o| o.objective()).unwrap_or_default(),
            ..JumpSettings::default()
        };
        if let Some(k) = flags.knots {
            jump.knots = k as usize;
        }
        if let Some(d) = flags.duration {
            check(
                "duration",
                d,
                d > 0.0 && d <= 30.0,
                "use a positive duration in s (at most 30)",
            )?;
            jump.duration = d;
            jump.t_max = jump.t_max.max(d + 0.7);
        }
        if let Some(l) = flags.landings {
            jump.landings = u32::try_from(l)
                .map_err(|_| crate::Error::Input(format!("--landings {l}: use a count from 1 to 100")))?;
            if l > 1 {
                jump.t_max = jump.t_max.max(2.5);
            }
        }
        if let Some(w) = flags.w_activation {
            check("w-activation", w, w >= 0.0, "use a weight >= 0")?;
            jump.w_activation = w;
        }
        // The library's defaults are the CLI's: one source (`CmaesSettings::default()`).
        let mut cmaes = CmaesSettings::default();
        if let Some(seed) = flags.seed {
            cmaes.seed = seed;
        }
        if let Some(g) = flags.generations {
            cmaes.max_generations = g as usize;
        }
        if let Some(t) = flags.threads {
            cmaes.threads = t as usize;
        }
        if let Some(p) = flags.population {
            cmaes.population = p as usize;
            if p < MIN_SENSIBLE_POPULATION {
                errln!(
                    "warning: --population {p}: CMA-ES keeps the better half of a generation as its \
                     parents, so with {p} samples it adapts its search from {} parent(s) and \
                     hardly learns; use at least {MIN_SENSIBLE_POPULATION} (the default is {}, the paper's)",
                    p / 2,
                    CmaesSettings::default().population
                );
            }
        }
        if let Some(s) = flags.sigma {
            check("sigma", s, s > 0.0 && s <= 10.0, "use a step size in (0, 10]")?;
            cmaes.sigma = s;
        }
        if let Some(g) = flags.restart_growth {
            cmaes.restart_growth = g as usize;
        }
        // The largest population a restart may reach: that of `--population`'s range.
        let max_population = 100_000usize;
        let last_population = |r: usize| {
            u32::try_from(r)
                .ok()
                .and_then(|r| cmaes.restart_growth.checked_pow(r))
                .and_then(|g| g.checked_mul(cmaes.population))
        };
        if let Some(r) = flags.restarts {
            cmaes.ipop_restarts = r as usize;
            if cmaes.restart_growth > 1
                && last_population(cmaes.ipop_restarts).is_none_or(|p| p > max_population)
            {
                return Err(crate::Error::Input(format!(
                    "--restarts {r} with --restart-growth {}: the last restart's population \
                     {} x {}^{r} exceeds {max_population}; use fewer restarts or a smaller growth",
                    cmaes.restart_growth, cmaes.population, cmaes.restart_growth
                ))
                .into());
            }
        } else if cmaes.restart_growth > 1 {
            // As many restarts as the budget allows while the population stays within
            // --population's range (the count does not depend on the budget, so a resume to a
            // larger --generations keeps it).
            while cmaes.ipop_restarts > 0
                && last_population(cmaes.ipop_restarts).is_none_or(|p| p > max_population)
            {
                cmaes.ipop_restarts -= 1;
            }
        }
        if let Some(g) = flags.run_generations {
            cmaes.max_generations_per_restart = Some(g as usize);
        }
        if flags.unbounded {
            cmaes.bounds = None;
        }
        if let Some(text) = flags.knot_bounds.as_deref() {
            cmaes.bounds = Some(parse_bounds(text)?);
        }
        let initial_mean = match flags.initial_mean.as_deref() {
            None => InitialMean::Constant(jump_report::DEFAULT_INITIAL_MEAN),
            Some("relax-then-push") => InitialMean::RelaxThenPush,
            Some(text) => {
                let v: f64 = text.trim().parse().map_err(|_| {
                    crate::Error::Input(format!(
                        "--initial-mean {text}: use a number near [0, 1] or relax-then-push"
                    ))
                })?;
                match cmaes.bounds {
                    Some(b) => check(
                        "initial-mean",
                        v,
                        (b.lower..=b.upper).contains(&v),
                        &format!(
                            "use a value in [{}, {}] (every knot is searched in it; \
                             --knot-bounds or --unbounded change that) or relax-then-push",
                            b.lower, b.upper
                        ),
                    )?,
                    None => check(
                        "initial-mean",
                        v,
                        (-5.0..=5.0).contains(&v),
                        "use a value near [0, 1] or relax-then-push",
                    )?,
                }
                InitialMean::Constant(v)
            }
        };
        Ok(RunSettings {
            jump,
            cmaes,
            initial_mean,
        })
    }
}
