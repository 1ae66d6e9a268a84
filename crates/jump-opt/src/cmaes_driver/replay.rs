//! Replay: rebuilding the optimiser from the lines of an earlier run's journal, and the checks
//! that make a journal of another problem or other settings an error instead of a different
//! run (see the [module documentation](super)). The replayed generation itself runs through
//! [`Pair::replay`](super::parallel::Pair::replay).

use std::panic::{catch_unwind, AssertUnwindSafe};

use super::error::{panic_message, DriverError};
use super::Objective;
use crate::journal::JournalLine;

/// Before replaying `line` as generation `g` of restart `restart`: it must be that
/// generation, of that restart, with `population` finite values.
pub(super) fn check_line(
    line: &JournalLine,
    g: usize,
    restart: usize,
    population: usize,
) -> Result<(), DriverError> {
    if line.generation != g {
        return Err(DriverError::ReplayMismatch {
            generation: g,
            reason: format!("the journal line is for generation {}", line.generation),
        });
    }
    if line.restart != restart {
        return Err(DriverError::ReplayMismatch {
            generation: g,
            reason: format!(
                "the journal line is for restart {} but the run is in restart \
                 {restart} (different restart settings?)",
                line.restart
            ),
        });
    }
    if line.fitness.len() != population {
        return Err(DriverError::SampleCountMismatch {
            generation: g,
            expected: population,
            found: line.fitness.len(),
        });
    }
    if let Some(v) = line.fitness.iter().find(|v| !v.is_finite()) {
        return Err(DriverError::ReplayMismatch {
            generation: g,
            reason: format!("non-finite fitness {v} in the journal"),
        });
    }
    Ok(())
}

/// After replaying `line` as generation `g`: the regenerated samples (their `hash`), the end
/// of the restart and the best fitness so far must be the journaled ones.
pub(super) fn check_outcome(
    line: &JournalLine,
    g: usize,
    hash: &str,
    end_reasons: &[String],
    best_so_far: f64,
) -> Result<(), DriverError> {
    if let Some(h) = &line.sample_hash {
        if h != hash {
            return Err(DriverError::ReplayMismatch {
                generation: g,
                reason: format!(
                    "the samples differ from the journaled ones (hash {hash} vs \
                     {h}): another seed, start point, step size or dimension?"
                ),
            });
        }
    }
    if line.termination != end_reasons {
        return Err(DriverError::ReplayMismatch {
            generation: g,
            reason: format!(
                "the journal records restart end {:?} here but the rebuilt \
                 optimiser gives {:?}",
                line.termination, end_reasons
            ),
        });
    }
    if line.best_so_far.to_bits() != best_so_far.to_bits() {
        return Err(DriverError::ReplayMismatch {
            generation: g,
            reason: format!(
                "best_so_far is {:e} in the journal but {:e} rebuilt",
                line.best_so_far, best_so_far
            ),
        });
    }
    Ok(())
}

/// Once replay is over: re-evaluates the best replayed sample with the real objective, which
/// must reproduce its journaled fitness bitwise (else the objective changed).
pub(super) fn verify_best<O: Objective + ?Sized>(
    objective: &O,
    penalty: f64,
    best_x: &[f64],
    best_fitness: f64,
    replayed: usize,
) -> Result<(), DriverError> {
    let f = catch_unwind(AssertUnwindSafe(|| objective.evaluate(best_x)))
        .map_err(|p| DriverError::ObjectivePanicked(panic_message(p)))?;
    let f = if f.is_finite() { f } else { penalty };
    if f.to_bits() != best_fitness.to_bits() {
        return Err(DriverError::ReplayVerification {
            generations: replayed,
            journaled: best_fitness,
            recomputed: f,
        });
    }
    Ok(())
}

/// FNV-1a 64-bit hash of the little-endian bytes of every coordinate of every sample, in
/// sample order, as 16 lowercase hex digits (a journal line's `sample_hash`).
pub(super) fn sample_hash(samples: &[(Vec<f64>, f64)]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for (x, _) in samples {
        for v in x {
            for b in v.to_le_bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
    }
    format!("{h:016x}")
}
