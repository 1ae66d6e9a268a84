//! `jump export MODEL --osim out.osim`: a model (built-in name or JSON file) => an OpenSim 4
//! model file (jump-osim's exporter), its notes on what OpenSim does not represent on stderr.

use crate::builtin;
use crate::Error;
use anyhow::{Context, Result};
use clap::Args;
use jump_report::export::write_atomic;
use std::path::PathBuf;

/// `jump export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Built-in model name or path to a JSON model file.
    pub model: String,
    /// Write the model as an OpenSim 4 model file here (opens in OpenSim 4.6 and SCONE).
    #[arg(long, value_name = "OUT.osim")]
    pub osim: PathBuf,
}

/// Entry point of `jump export`.
pub fn run(args: ExportArgs) -> Result<()> {
    let loaded = builtin::load(&args.model)?;
    let export = jump_osim::export(&loaded.model)
        .map_err(|e| Error::Input(format!("{}: cannot export to OpenSim: {e}", loaded.source)))?;
    write_atomic(&args.osim, export.xml).with_context(|| {
        format!(
            "writing {} (does its folder exist, and may it be written?)",
            args.osim.display()
        )
    })?;
    for note in &export.notes {
        errln!("note: {note}");
    }
    outln!("{}", args.osim.display())?;
    Ok(())
}
