//! The built-in models, embedded in the library so that `jump optimize ostrich` (and
//! `jump.Model.builtin("ostrich")` in Python) works from any folder; [`load`] takes a built-in
//! name or a model file's path.

use crate::{Error, Result};
use std::path::Path;
use strand_sim::Model;

/// (name, JSON) of every built-in model.
pub const BUILTIN: &[(&str, &str)] = &[
    ("human", include_str!("../../../models/human.json")),
    ("human-full", include_str!("../../../models/human-full.json")),
    ("ostrich", include_str!("../../../models/ostrich.json")),
    ("fish", include_str!("../../../models/fish.json")),
];

/// A loaded model, where it came from, and what loads but is probably a mistake.
#[derive(Debug, Clone)]
pub struct LoadedModel {
    /// The model.
    pub model: Model,
    /// `builtin:<name>` or the file path.
    pub source: String,
    /// The model's warnings ([`Model::warnings`]), each `<origin>: <warning>`, for a program
    /// to show (the CLI prints them on stderr as `warning: ...`).
    pub warnings: Vec<String>,
}

/// Load a built-in model by name, or a JSON model file by path. A name that is neither a
/// built-in model nor a file is [`Error::Input`] listing the built-in names.
///
/// ```
/// let fish = jump_report::builtin::load("fish").unwrap();
/// assert_eq!(fish.source, "builtin:fish");
/// let e = jump_report::builtin::load("dragon").unwrap_err();
/// assert!(e.to_string().contains("built-in models: human, human-full, ostrich, fish"));
/// ```
pub fn load(name_or_path: &str) -> Result<LoadedModel> {
    if let Some((name, json)) = BUILTIN.iter().find(|(n, _)| *n == name_or_path) {
        let origin = format!("built-in model {name}");
        let model = Model::from_json_str(json).map_err(|e| Error::from(e.with_origin(&origin)))?;
        return Ok(LoadedModel {
            warnings: warnings(&origin, &model),
            model,
            source: format!("builtin:{name}"),
        });
    }
    let path = Path::new(name_or_path);
    if !path.exists() && !name_or_path.contains('/') && !name_or_path.ends_with(".json") {
        let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
        return Err(Error::Input(format!(
            "no built-in model named \"{name_or_path}\" and no such file; built-in models: {}",
            names.join(", ")
        )));
    }
    load_file(path)
}

/// Load the JSON model file at `path` (never a built-in name).
pub fn load_file(path: &Path) -> Result<LoadedModel> {
    let model = Model::from_file(path)?;
    Ok(LoadedModel {
        warnings: warnings(&path.display().to_string(), &model),
        model,
        source: path.display().to_string(),
    })
}

/// The model's warnings ([`Model::warnings`]), one line each, prefixed by `origin`.
fn warnings(origin: &str, model: &Model) -> Vec<String> {
    model
        .warnings()
        .iter()
        .map(|w| format!("{origin}: {w}"))
        .collect()
}
