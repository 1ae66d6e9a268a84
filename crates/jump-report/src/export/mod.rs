//! Exporters of a run folder's files: each takes plain data (no simulator or optimizer types) and
//! produces bytes; [`atomic::write_atomic`] puts them on disk.
//!
//! - [`atomic`]: crash-safe file writes.
//! - [`run_dir`]: run folder naming, creation (`--force`) and the `.lock` file.
//! - [`csv`]: deterministic CSV with round-trip `f64` formatting (`trajectory.csv`).
//! - [`svg`]: the SVG element writer the plots and the filmstrip share.
//! - [`svg_plot`]: line plots (`convergence.svg`, sweeps).
//! - [`filmstrip`]: the paper-style filmstrip of a jump (`filmstrip.svg`).
//! - [`viewer`]: the interactive, self-contained page of a jump (`viewer.html`).
//! - [`sto`]: OpenSim Storage text (`trajectory.sto`).
//! - [`sweep_index`]: the `index.html` of a sweep folder.

pub mod atomic;
pub mod csv;
pub mod filmstrip;
pub mod run_dir;
pub mod sto;
pub mod svg;
pub mod svg_plot;
pub mod sweep_index;
pub mod viewer;

pub use atomic::{remove_leftover_temp_files, write_atomic};
pub use csv::{CsvError, CsvWriter};
pub use filmstrip::{pick_frame_indices, BoxShape, Filmstrip, FilmstripFrame, MusclePath, NodeKind};
pub use run_dir::{create_run_dir, create_unique_run_dir, LockError, RunDirError, RunLock};
pub use sto::StoError;
pub use svg_plot::{LinePlot, Series};
pub use viewer::Viewer;
