//! The settings of a run: [`CmaesSettings`], its defaults (those of `jump optimize`) and its
//! checks.

use serde::{Deserialize, Serialize};

use super::bounds::Bounds;
use super::error::DriverError;

/// Default seed of the first run: 1.
pub const DEFAULT_SEED: u64 = 1;
/// Default population per generation: 40 (the paper's).
pub const DEFAULT_POPULATION: usize = 40;
/// Default initial step size, in parameter (activation) units: 0.4.
pub const DEFAULT_SIGMA: f64 = 0.4;
/// Default generation budget across restarts: 120 (population 40 x 120 = 4800 rollouts).
pub const DEFAULT_GENERATIONS: usize = 120;
/// Default length of one CMA-ES run: the budget is spent in consecutive runs of 30
/// generations from the same initial mean with fresh seeds (a multi-start: jumping is riddled
/// with local minima; one run lands in a toe hop for some seeds, the best of four found the
/// countermovement on every seed tried). Fixed, not derived from the budget, so a resume to a
/// larger budget keeps the run boundaries of the journal.
pub const DEFAULT_RUN_GENERATIONS: usize = 30;
/// Default bounds of every knot: [-4, 5], by the boundary transformation of [`Bounds`]. The
/// excitation is the spline clamped to [0, 1], so a knot beyond [0, 1] is not wasted: it
/// saturates the excitation around it with a steeper ramp (six knots over 0.8 s cannot rise
/// from 0 to 1 in less than 0.16 s otherwise). Measured on the paper's cases (ostrich A and B,
/// fish; seeds 1 and 2; `tools/experiments/knot_bounds.py`): bounds of [0, 1] cost 0.04-0.11
/// of objective in every case, [-4, 5] is as good as no bounds (better in 4 of 6, the median
/// +0.005; the human at seed 1 too), while CMA-ES' samples stay in a box (the unbounded optima span -7.6 to 5.5).
pub const DEFAULT_KNOT_BOUNDS: Bounds = Bounds {
    lower: -4.0,
    upper: 5.0,
};
/// Default number of restarts: as many as the budget allows (1000, far more than any budget
/// holds).
pub const UNLIMITED_RESTARTS: usize = 1000;

/// Default worker threads: all cores (results do not depend on it).
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Settings of a run ([`Optimizer::settings`](super::Optimizer::settings)). Missing fields take their defaults when deserialising.
///
/// The defaults are those of `jump optimize` (the CLI builds its settings from
/// `CmaesSettings::default()`): seed 1, population 40, sigma 0.4, 120 generations spent in
/// consecutive runs of 30 from the initial mean with fresh seeds and the same population
/// (`ipop_restarts` 1000, `restart_growth` 1), all cores, every coordinate bounded to
/// [`DEFAULT_KNOT_BOUNDS`] ([-4, 5]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CmaesSettings {
    /// Seed of the first run; restart `r` uses [`CmaesSettings::seed_for_restart`]. Default
    /// [`DEFAULT_SEED`] (1); record it with the results.
    pub seed: u64,
    /// Population size (lambda) of the first run, at least 2. Default [`DEFAULT_POPULATION`]
    /// (40).
    pub population: usize,
    /// Initial step size, finite and > 0, in parameter units. Default [`DEFAULT_SIGMA`] (0.4).
    pub sigma: f64,
    /// Generation budget of the whole run, counted across restarts, at least 1. Default
    /// [`DEFAULT_GENERATIONS`] (120).
    pub max_generations: usize,
    /// Optional cap on the generations of each restart (`None`: a restart runs until a CMA-ES
    /// termination criterion fires or the budget is spent). Default
    /// `Some(`[`DEFAULT_RUN_GENERATIONS`]`)` (30).
    pub max_generations_per_restart: Option<usize>,
    /// Number of restarts after the first run (0 = none). Restart `r` uses population
    /// `population * restart_growth^r`, seed [`CmaesSettings::seed_for_restart`], and starts again from `x0` with step size `sigma`.
    /// A restart begins when the previous one ends by a CMA-ES termination criterion or by the
    /// per-restart cap. Default [`UNLIMITED_RESTARTS`] (as many as the budget allows).
    pub ipop_restarts: usize,
    /// Population growth factor per restart: 2 is IPOP, 1 (default) keeps the population (a
    /// plain multi-start from `x0` with fresh seeds).
    pub restart_growth: usize,
    /// Worker threads for evaluating a generation, at least 1. Default [`default_threads`]
    /// (all cores); results do not depend on it.
    pub threads: usize,
    /// Finite fitness given to evaluations returning NaN or +-infinity. Default `1e6`.
    pub failure_penalty: f64,
    /// Box bounds of every coordinate, kept by the boundary transformation of
    /// [`Bounds`]: CMA-ES samples an unbounded space, the objective sees (and
    /// [`OptimizeResult`](super::OptimizeResult) reports) the transformed, feasible points.
    /// `None`: no bounds (the objective sees the samples). Default
    /// `Some(`[`DEFAULT_KNOT_BOUNDS`]`)` ([-4, 5]); a settings file without the field
    /// (written before the bounds existed) reads as `None`, so its runs resume as they were
    /// made.
    #[serde(default)]
    pub bounds: Option<Bounds>,
}

impl Default for CmaesSettings {
    fn default() -> Self {
        Self {
            seed: DEFAULT_SEED,
            population: DEFAULT_POPULATION,
            sigma: DEFAULT_SIGMA,
            max_generations: DEFAULT_GENERATIONS,
            max_generations_per_restart: Some(DEFAULT_RUN_GENERATIONS),
            ipop_restarts: UNLIMITED_RESTARTS,
            restart_growth: 1,
            threads: default_threads(),
            failure_penalty: 1e6,
            bounds: Some(DEFAULT_KNOT_BOUNDS),
        }
    }
}

impl CmaesSettings {
    /// Checks the settings, naming the first problem found.
    pub fn validate(&self) -> Result<(), DriverError> {
        let bad = |m: String| Err(DriverError::InvalidSettings(m));
        if self.population < 2 {
            return bad(format!("population must be >= 2 (got {})", self.population));
        }
        if !(self.sigma.is_finite() && self.sigma > 0.0) {
            return bad(format!("sigma must be finite and > 0 (got {})", self.sigma));
        }
        if self.max_generations == 0 {
            return bad("max_generations must be >= 1 (got 0)".to_string());
        }
        if self.max_generations_per_restart == Some(0) {
            return bad("max_generations_per_restart must be >= 1 when set (got 0)".to_string());
        }
        if self.threads == 0 {
            return bad("threads must be >= 1 (got 0)".to_string());
        }
        if self.restart_growth == 0 {
            return bad("restart_growth must be >= 1 (got 0)".to_string());
        }
        if !self.failure_penalty.is_finite() {
            return bad(format!(
                "failure_penalty must be finite (got {})",
                self.failure_penalty
            ));
        }
        if let Some(b) = self.bounds.filter(|b| !b.is_valid()) {
            return bad(format!(
                "bounds must be finite with lower < upper (got [{}, {}])",
                b.lower, b.upper
            ));
        }
        if self.population_for_restart(self.ipop_restarts).is_none() {
            return bad(format!(
                "ipop_restarts = {} is too many: population {} * {}^{} overflows",
                self.ipop_restarts, self.population, self.restart_growth, self.ipop_restarts
            ));
        }
        Ok(())
    }

    /// Population of restart `restart` (`population * restart_growth^restart`), `None` on
    /// overflow.
    pub fn population_for_restart(&self, restart: usize) -> Option<usize> {
        let exp = u32::try_from(restart).ok()?;
        let factor = self.restart_growth.max(1).checked_pow(exp)?;
        self.population.checked_mul(factor)
    }

    /// Seed of restart `restart`: `seed` itself for the first run, then
    /// `seed + restart * 0x9E3779B97F4A7C15` (wrapping), so the restarts of neighbouring seeds
    /// do not share seeds (with `seed + restart`, seed 1's second run would be seed 2's first).
    pub fn seed_for_restart(&self, restart: usize) -> u64 {
        self.seed
            .wrapping_add((restart as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
    }
}
