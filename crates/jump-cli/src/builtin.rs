//! Every command's MODEL (jump-report's [`jump_report::builtin`]: a built-in name, a JSON
//! model file, or an OpenSim `.osim` file imported on the fly), its notes and warnings printed
//! on stderr.

use anyhow::Result;
pub use jump_report::builtin::{LoadOptions, LoadedModel, BUILTIN};

/// [`load_with`] without overrides.
pub fn load(name_or_path: &str) -> Result<LoadedModel> {
    load_with(name_or_path, LoadOptions::default())
}

/// Load a built-in model by name, a JSON file or an `.osim` file by path, with the command
/// line's overrides, and print an import's notes and the model's warnings
/// ([`strand_sim::Model::warnings`]) on stderr, one line each.
pub fn load_with(name_or_path: &str, options: LoadOptions) -> Result<LoadedModel> {
    let loaded = jump_report::builtin::load_with(name_or_path, options)?;
    for n in &loaded.notes {
        errln!("note: {n}");
    }
    for w in &loaded.warnings {
        errln!("warning: {w}");
    }
    Ok(loaded)
}
