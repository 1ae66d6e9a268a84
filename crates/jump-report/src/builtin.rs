//! The built-in models, embedded in the library so that `jump optimize ostrich` (and
//! `jump.Model.builtin("ostrich")` in Python) works from any folder, and the loading of every
//! command's MODEL ([`load_with`]): a built-in name, a JSON model file, or an OpenSim `.osim`
//! file (imported on the fly, as `jump import` does).

use crate::{Error, Result};
use std::path::Path;
use strand_sim::{Model, ModelSpec};

/// (name, JSON) of every built-in model.
pub const BUILTIN: &[(&str, &str)] = &[
    ("human", include_str!("../../../models/human.json")),
    (
        "human-calibrated",
        include_str!("../../../models/human-calibrated.json"),
    ),
    ("human-full", include_str!("../../../models/human-full.json")),
    ("ostrich", include_str!("../../../models/ostrich.json")),
    ("fish", include_str!("../../../models/fish.json")),
];

/// A loaded model, where it came from, and what a program should tell its user about it.
#[derive(Debug, Clone)]
pub struct LoadedModel {
    /// The model.
    pub model: Model,
    /// `builtin:<name>` or the file path.
    pub source: String,
    /// An imported `.osim` file's notes (what the plane or the engine represents
    /// differently), each `<file>: <note>`; the CLI prints them as `note: ...`, first.
    pub notes: Vec<String>,
    /// The model's warnings ([`Model::warnings`]: what loads but is probably a mistake), each
    /// `<origin>: <warning>`; the CLI prints them as `warning: ...`.
    pub warnings: Vec<String>,
}

/// Overrides a caller applies to a model file before it is checked.
#[derive(Debug, Clone, Copy, Default)]
pub struct LoadOptions {
    /// `--starts-airborne`: the model starts in the air on purpose (a drop jump), as if the
    /// file said `"starts_airborne": true`.
    pub starts_airborne: bool,
    /// The ground of an `.osim` file (`jump import --contact`): by default the file's own
    /// (its Hunt-Crossley spheres where it has them); another choice is refused for a JSON or
    /// built-in model, whose file says `ground.hunt_crossley` itself.
    pub contact: jump_osim::import::Contact,
}

impl LoadOptions {
    fn adjust(self, spec: &mut ModelSpec) {
        if self.starts_airborne {
            spec.starts_airborne = true;
        }
    }
}

/// [`load_with`] without overrides.
///
/// ```
/// let fish = jump_report::builtin::load("fish").unwrap();
/// assert_eq!(fish.source, "builtin:fish");
/// let e = jump_report::builtin::load("dragon").unwrap_err();
/// assert!(e.to_string().contains("built-in models: human, human-calibrated, human-full, ostrich, fish"));
/// ```
pub fn load(name_or_path: &str) -> Result<LoadedModel> {
    load_with(name_or_path, LoadOptions::default())
}

/// Load a built-in model by name, a JSON model file or an OpenSim `.osim` file by path, with
/// `options` applied before the model is checked. A name that is neither a built-in model nor
/// a file is [`Error::Input`] listing the built-in names.
pub fn load_with(name_or_path: &str, options: LoadOptions) -> Result<LoadedModel> {
    let path = Path::new(name_or_path);
    if is_osim(path) {
        return load_file(path, options);
    }
    if let Some((name, json)) = BUILTIN.iter().find(|(n, _)| *n == name_or_path) {
        if options.contact != jump_osim::import::Contact::File {
            return Err(Error::Input(format!(
                "built-in model {name}: the contact choice is an .osim file's (a JSON model sets ground.hunt_crossley itself)"
            )));
        }
        let origin = format!("built-in model {name}");
        let model = Model::from_json_str_with(json, |s| options.adjust(s))
            .map_err(|e| Error::from(e.with_origin(&origin)))?;
        return Ok(LoadedModel {
            warnings: warnings(&origin, &model),
            model,
            source: format!("builtin:{name}"),
            notes: Vec::new(),
        });
    }
    if !path.exists() && !name_or_path.contains('/') && !name_or_path.ends_with(".json") {
        let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
        return Err(Error::Input(format!(
            "no built-in model named \"{name_or_path}\" and no such file; built-in models: {} \
             (or a path to a .json model or an OpenSim .osim file)",
            names.join(", ")
        )));
    }
    load_file(path, options)
}

/// Load the model file at `path` (never a built-in name): an OpenSim `.osim` file by its
/// extension ([`jump_osim::import::import_osim_file`]), else our JSON format.
pub fn load_file(path: &Path, options: LoadOptions) -> Result<LoadedModel> {
    let shown = path.display().to_string();
    if is_osim(path) {
        let import = jump_osim::import::import_osim_file(path).map_err(|e| Error::Input(e.to_string()))?;
        let import = import.with_contact(options.contact).map_err(|why| {
            Error::Input(format!(
                "{shown}: the Hunt-Crossley contact asked for: {}; import it with the hard contact",
                why.trim_end_matches('.')
            ))
        })?;
        let mut spec = import.spec;
        options.adjust(&mut spec);
        let model =
            Model::from_spec(spec).map_err(|e| Error::from(e.with_origin(&format!("{shown} (imported)"))))?;
        return Ok(LoadedModel {
            warnings: warnings(&shown, &model),
            notes: import.notes.iter().map(|n| format!("{shown}: {n}")).collect(),
            model,
            source: shown,
        });
    }
    if options.contact != jump_osim::import::Contact::File {
        return Err(Error::Input(format!(
            "{shown}: the contact choice is an .osim file's (a JSON model sets ground.hunt_crossley itself)"
        )));
    }
    let model = Model::from_file_with(path, |s| options.adjust(s))?;
    Ok(LoadedModel {
        warnings: warnings(&shown, &model),
        model,
        source: shown,
        notes: Vec::new(),
    })
}

fn is_osim(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("osim"))
}

/// The model's warnings ([`Model::warnings`]), one line each, prefixed by `origin`.
fn warnings(origin: &str, model: &Model) -> Vec<String> {
    model
        .warnings()
        .iter()
        .map(|w| format!("{origin}: {w}"))
        .collect()
}
