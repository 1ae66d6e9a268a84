//! Exporters for the `jump` binary: each takes plain data (no simulator or optimizer types) and
//! produces bytes; [`atomic::write_atomic`] puts them on disk.
//!
//! - [`atomic`]: crash-safe file writes.
//! - [`run_dir`]: run folder naming, creation (`--force`) and the `.lock` file.
//! - [`csv`]: deterministic CSV with round-trip `f64` formatting (`trajectory.csv`).
//! - [`svg_plot`]: line plots (`convergence.svg`, sweeps, performance scaling).
//! - [`filmstrip`]: the paper-style filmstrip of a jump (`filmstrip.svg`).

// The binary uses only part of this API; the rest is kept for the other subcommands.
#![allow(dead_code)]

pub mod atomic;
pub mod csv;
pub mod filmstrip;
pub mod run_dir;
pub mod svg;
pub mod svg_plot;

#[allow(unused_imports)]
pub use atomic::{remove_leftover_temp_files, write_atomic, AtomicWriteError};
#[allow(unused_imports)]
pub use csv::{format_f64, numeric_csv, CsvError, CsvTable, CsvWriter};
#[allow(unused_imports)]
pub use filmstrip::{activation_color, pick_frame_indices, BoxShape, Filmstrip, Frame, MusclePath, NodeKind};
#[allow(unused_imports)]
pub use run_dir::{
    choose_run_dir, create_run_dir, create_unique_run_dir, LockError, RunDirError, RunLock, LOCK_FILE_NAME,
};
#[allow(unused_imports)]
pub use svg_plot::{LinePlot, Series, PALETTE};
