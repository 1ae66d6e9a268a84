//! Built-in models (jump-report's [`jump_report::builtin`]), their warnings printed on stderr.

use anyhow::Result;
pub use jump_report::builtin::{LoadedModel, BUILTIN};

/// Load a built-in model by name, or a JSON file by path, and print the model's warnings
/// ([`strand_sim::Model::warnings`]) on stderr, one line each.
pub fn load(name_or_path: &str) -> Result<LoadedModel> {
    let loaded = jump_report::builtin::load(name_or_path)?;
    for w in &loaded.warnings {
        errln!("warning: {w}");
    }
    Ok(loaded)
}
