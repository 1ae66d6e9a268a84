//! Run settings resolved from the command line's flags (the types, the resolution
//! [`RunSettings::resolve`] and run.json's [`jump_report::RunJson`] are in jump-report's
//! `settings`).

use crate::cli::OptimizeFlags;
use jump_report::settings::SettingsRequest;
pub use jump_report::settings::{RunJson, RunSettings};
use strand_sim::Model;

pub use jump_opt::cmaes_driver::default_threads;

/// Run settings from the command line's flags (a trait, as [`RunSettings`] lives in
/// jump-report).
pub trait FromFlags: Sized {
    /// Resolve flags over the defaults for `model`.
    fn from_flags(flags: &OptimizeFlags, model: &Model) -> anyhow::Result<Self>;
}

/// The flags as jump-report's [`SettingsRequest`].
pub fn request(flags: &OptimizeFlags) -> SettingsRequest {
    SettingsRequest {
        objective: flags.objective.map(|o| o.objective()),
        measure: flags.measure.clone(),
        seed: flags.seed,
        generations: flags.generations,
        population: flags.population,
        sigma: flags.sigma,
        knots: flags.knots,
        duration: flags.duration,
        initial_mean: flags.initial_mean.clone(),
        threads: flags.threads,
        landings: flags.landings,
        restarts: flags.restarts,
        restart_growth: flags.restart_growth,
        run_generations: flags.run_generations,
        w_activation: flags.w_activation,
        unbounded: flags.unbounded,
    }
}

impl FromFlags for RunSettings {
    /// Resolve flags over the defaults for `model` ([`RunSettings::resolve`]), its warnings
    /// printed on stderr.
    fn from_flags(flags: &OptimizeFlags, model: &Model) -> anyhow::Result<RunSettings> {
        let resolved = RunSettings::resolve(&request(flags), model)?;
        for w in &resolved.warnings {
            errln!("warning: {w}");
        }
        Ok(resolved.settings)
    }
}
