//! Progress reporting: a bar on a terminal, plain lines otherwise, JSON Lines with `--json`.
//!
//! The JSON events are [`crate::events::Event`]s.

use crate::events::Event;
use indicatif::{ProgressBar, ProgressStyle};
use jump_opt::observer::{GenerationStats, Observer, StartInfo};
use std::io::IsTerminal;

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// No progress; the run folder's path alone on stdout at the end.
    Quiet,
    /// Nothing at all (the cases of a sweep).
    Silent,
    /// JSON Lines on stdout.
    Json,
    /// A progress bar (stderr is a terminal).
    Bar,
    /// One line per generation on stderr.
    Lines,
}

impl Mode {
    /// Pick the mode from the flags and whether stderr is a terminal.
    pub fn choose(quiet: bool, json: bool) -> Mode {
        if json {
            Mode::Json
        } else if quiet {
            Mode::Quiet
        } else if std::io::stderr().is_terminal() {
            Mode::Bar
        } else {
            Mode::Lines
        }
    }
}

/// Observer printing progress.
pub struct Progress {
    mode: Mode,
    bar: Option<ProgressBar>,
    total: usize,
    label: String,
    /// Generations replayed from the journal (not simulated).
    replay: usize,
    /// Evaluations and elapsed seconds at the end of the replay.
    replay_end: (usize, f64),
}

impl Progress {
    /// Progress for `total` generations.
    pub fn new(mode: Mode, total: usize, label: &str) -> Self {
        let bar = (mode == Mode::Bar).then(|| {
            let b = ProgressBar::new(total as u64);
            b.set_style(
                ProgressStyle::with_template("{prefix} [{bar:30.cyan/blue}] gen {pos}/{len} {msg} ETA {eta}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
            );
            b.set_prefix(label.to_string());
            b
        });
        Self {
            mode,
            bar,
            total,
            label: label.to_string(),
            replay: 0,
            replay_end: (0, 0.0),
        }
    }

    /// Clear the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl Observer for Progress {
    fn on_start(&mut self, info: &StartInfo) {
        self.replay = info.replay_generations;
    }

    fn on_generation(&mut self, g: &GenerationStats) {
        let replayed = g.generation < self.replay;
        if replayed {
            self.replay_end = (g.evaluations, g.elapsed_s);
        }
        // Evaluations per second of the work done here: replayed generations are rebuilt from
        // the journal without simulating, so they are left out of the rate.
        let (evals, secs) = (g.evaluations - self.replay_end.0, g.elapsed_s - self.replay_end.1);
        let rate = if !replayed && secs > 0.0 {
            evals as f64 / secs
        } else {
            0.0
        };
        // Generations are numbered from 1 everywhere the user sees them.
        let number = g.generation + 1;
        match self.mode {
            Mode::Quiet | Mode::Silent => {}
            Mode::Json => Event::Generation {
                generation: number,
                replayed,
                best: g.best,
                best_so_far: g.best_so_far,
                mean: g.mean,
                median: g.median,
                sigma: g.sigma,
                evaluations: g.evaluations,
                elapsed_s: g.elapsed_s,
            }
            .emit(),
            Mode::Bar => {
                if let Some(b) = &self.bar {
                    b.set_position(number as u64);
                    if replayed {
                        b.set_message(format!(
                            "best so far {}  (replayed)",
                            crate::signed(g.best_so_far, 4)
                        ));
                    } else {
                        b.set_message(format!(
                            "best so far {}  {:.0} evals/s",
                            crate::signed(g.best_so_far, 4),
                            rate
                        ));
                    }
                }
            }
            Mode::Lines => {
                let work = if replayed {
                    "replayed".to_string()
                } else {
                    format!("{rate:.0} evals/s")
                };
                errln!(
                    "{} gen {}/{}  best so far {}  gen best {}  mean {}  sigma {:.3}  evals {}  {}",
                    self.label,
                    number,
                    self.total,
                    crate::signed(g.best_so_far, 4),
                    crate::signed(g.best, 4),
                    crate::signed(g.mean, 4),
                    g.sigma,
                    g.evaluations,
                    work
                )
            }
        }
    }
}
