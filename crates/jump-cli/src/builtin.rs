//! Built-in models, embedded in the binary so `jump optimize ostrich` works from any folder,
//! and the loading of every command's MODEL: a built-in name, a JSON model file, or an OpenSim
//! `.osim` file (imported on the fly, as `jump import` does).

use anyhow::Result;
use std::path::Path;
use strand_sim::{Model, ModelSpec};

/// (name, JSON) of every built-in model.
pub const BUILTIN: &[(&str, &str)] = &[
    ("human", include_str!("../../../models/human.json")),
    ("human-full", include_str!("../../../models/human-full.json")),
    ("ostrich", include_str!("../../../models/ostrich.json")),
    ("fish", include_str!("../../../models/fish.json")),
];

/// Where a model came from.
#[derive(Debug, Clone)]
pub struct LoadedModel {
    /// The model.
    pub model: Model,
    /// `builtin:<name>` or the file path.
    pub source: String,
}

/// The largest `.osim` file read (SCONE's models are about 150 kB).
pub const MAX_OSIM_BYTES: u64 = 64 << 20;

/// Overrides a command line applies to a model file before it is checked.
#[derive(Debug, Clone, Copy, Default)]
pub struct LoadOptions {
    /// `--starts-airborne`: the model starts in the air on purpose (a drop jump), as if the
    /// file said `"starts_airborne": true`.
    pub starts_airborne: bool,
}

impl LoadOptions {
    fn adjust(self, spec: &mut ModelSpec) {
        if self.starts_airborne {
            spec.starts_airborne = true;
        }
    }
}

/// Load a built-in model by name, a JSON file, or an OpenSim `.osim` file by path.
pub fn load(name_or_path: &str) -> Result<LoadedModel> {
    load_with(name_or_path, LoadOptions::default())
}

/// An OpenSim model file read and imported (the planar subset of `jump import`); its notes
/// (what the plane or the engine represents differently) are returned, one sentence each.
pub fn import_osim_file(path: &Path) -> Result<jump_osim::import::Import> {
    let shown = path.display().to_string();
    let size = std::fs::metadata(path)
        .map_err(|e| crate::Error::Input(format!("{shown}: cannot read it: {e}")))?
        .len();
    if size > MAX_OSIM_BYTES {
        return Err(crate::Error::Input(format!(
            "{shown}: {size} bytes is larger than an OpenSim model file (at most {MAX_OSIM_BYTES})"
        ))
        .into());
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| crate::Error::Input(format!("{shown}: cannot read it as text: {e}")))?;
    Ok(jump_osim::import::import_osim(&text, &shown)
        .map_err(|e| crate::Error::Input(format!("cannot import {shown}: {e}")))?)
}

/// [`load`] with the command line's overrides.
pub fn load_with(name_or_path: &str, options: LoadOptions) -> Result<LoadedModel> {
    let path = Path::new(name_or_path);
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("osim")) {
        let shown = path.display().to_string();
        let import = import_osim_file(path)?;
        for note in &import.notes {
            errln!("note: {shown}: {note}");
        }
        let mut spec = import.spec;
        options.adjust(&mut spec);
        let model = Model::from_spec(spec)
            .map_err(|e| crate::Error::from(e.with_origin(&format!("{shown} (imported)"))))?;
        warn(&shown, &model);
        return Ok(LoadedModel { model, source: shown });
    }
    if let Some((name, json)) = BUILTIN.iter().find(|(n, _)| *n == name_or_path) {
        let model = Model::from_json_str_with(json, |s| options.adjust(s))
            .map_err(|e| crate::Error::from(e.with_origin(&format!("built-in model {name}"))))?;
        warn(&format!("built-in model {name}"), &model);
        return Ok(LoadedModel {
            model,
            source: format!("builtin:{name}"),
        });
    }
    if !path.exists() && !name_or_path.contains('/') && !name_or_path.ends_with(".json") {
        let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
        return Err(crate::Error::Input(format!(
            "no built-in model named \"{name_or_path}\" and no such file; built-in models: {} \
             (or a path to a .json model or an OpenSim .osim file)",
            names.join(", ")
        ))
        .into());
    }
    let model = Model::from_file_with(path, |s| options.adjust(s)).map_err(crate::Error::from)?;
    warn(&path.display().to_string(), &model);
    Ok(LoadedModel {
        model,
        source: path.display().to_string(),
    })
}

/// Print the model's warnings ([`Model::warnings`]) on stderr, one line each.
fn warn(origin: &str, model: &Model) {
    for w in model.warnings() {
        errln!("warning: {origin}: {w}");
    }
}
