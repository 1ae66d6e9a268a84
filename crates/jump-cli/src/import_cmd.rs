//! `jump import MODEL.osim [--out model.json] [--contact hunt-crossley|hard]`: an OpenSim 4 model
//! file => our JSON model (jump-osim's importer, for the planar subset), its notes on what is
//! represented differently on stderr.

use crate::Error;
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use jump_report::export::write_atomic;
use std::path::PathBuf;

/// `jump import`.
#[derive(Debug, Args)]
pub struct ImportArgs {
    /// An OpenSim 4 model file.
    pub osim: PathBuf,
    /// Write the model here [default: standard output].
    #[arg(long, value_name = "model.json")]
    pub out: Option<PathBuf>,
    /// The ground contact: `hunt-crossley` (the file's compliant Hunt-Crossley spheres, as
    /// OpenSim computes them) or `hard` (contact corners and friction joints) [default: the
    /// file's: its spheres where one set of contact parameters describes them, else hard].
    #[arg(long, value_enum)]
    pub contact: Option<ContactFlag>,
}

/// `--contact`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ContactFlag {
    /// The rigid ground: each sphere's lowest point a contact corner.
    Hard,
    /// OpenSim's compliant `HuntCrossleyForce` spheres.
    HuntCrossley,
}

/// Entry point of `jump import`.
pub fn run(args: ImportArgs) -> Result<()> {
    let contact = match args.contact {
        None => jump_osim::import::Contact::File,
        Some(ContactFlag::Hard) => jump_osim::import::Contact::Hard,
        Some(ContactFlag::HuntCrossley) => jump_osim::import::Contact::HuntCrossley,
    };
    let import = jump_osim::import::import_osim_file(&args.osim)
        .map_err(|e| Error::Input(e.to_string()))?
        .with_contact(contact)
        .map_err(|why| {
            Error::Input(format!(
                "{}: --contact hunt-crossley: {}; import it with --contact hard",
                args.osim.display(),
                why.trim_end_matches('.')
            ))
        })?;
    let json = serde_json::to_string_pretty(&import.spec).context("serialising the model")? + "\n";
    for note in &import.notes {
        errln!("note: {note}");
    }
    match &args.out {
        Some(out) => {
            write_atomic(out, json).with_context(|| {
                format!(
                    "writing {} (does its folder exist, and may it be written?)",
                    out.display()
                )
            })?;
            outln!("{}", out.display())?;
        }
        None => {
            use std::io::Write as _;
            std::io::stdout()
                .lock()
                .write_all(json.as_bytes())
                .map_err(crate::StdoutError)?;
        }
    }
    Ok(())
}
