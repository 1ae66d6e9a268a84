//! Built-in models, embedded in the binary so `jump optimize ostrich` works from any folder.

use anyhow::Result;
use std::path::Path;
use strand_sim::Model;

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

/// Load a built-in model by name, or a JSON file by path.
pub fn load(name_or_path: &str) -> Result<LoadedModel> {
    if let Some((name, json)) = BUILTIN.iter().find(|(n, _)| *n == name_or_path) {
        let model = Model::from_json_str(json)
            .map_err(|e| crate::Error::from(e.with_origin(&format!("built-in model {name}"))))?;
        warn(&format!("built-in model {name}"), &model);
        return Ok(LoadedModel {
            model,
            source: format!("builtin:{name}"),
        });
    }
    let path = Path::new(name_or_path);
    if !path.exists() && !name_or_path.contains('/') && !name_or_path.ends_with(".json") {
        let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
        return Err(crate::Error::Input(format!(
            "no built-in model named \"{name_or_path}\" and no such file; built-in models: {}",
            names.join(", ")
        ))
        .into());
    }
    let model = Model::from_file(path).map_err(crate::Error::from)?;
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
