//! Parameters files: `{"<MUSCLE>": [knot values], ...}` or a run's `result.json` (its
//! `best_params`), read and checked against a model. `jump simulate --params` replays one;
//! `jump optimize --initial-mean FILE` starts its search from one.

use crate::json_input;
use crate::{Error, Result};
use jump_opt::symmetry::KnotSharing;
use std::collections::BTreeMap;
use std::path::Path;
use strand_sim::Model;

/// The parts of `result.json` needed to replay it (other fields are ignored).
#[derive(serde::Deserialize)]
pub(crate) struct BestParams {
    pub(crate) best_params: BTreeMap<String, Vec<f64>>,
    #[serde(default)]
    pub(crate) interrupted: bool,
}

/// The parts of the `result.json` at `path` that `T` reads; a missing or damaged file is an
/// error naming it.
pub(crate) fn read_result<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = json_input::read_text(
        path,
        "result file",
        "has the run finished? (resume it with `jump optimize --resume`)",
    )?;
    json_input::parse(path, &text, None)
}

fn read_params_from_result(
    path: &Path,
    model: &Model,
    symmetric: bool,
) -> Result<BTreeMap<String, Vec<f64>>> {
    check_params(
        read_result::<BestParams>(path)?.best_params,
        model,
        path,
        symmetric,
    )
}

/// Read a params file `{"<MUSCLE>": [knots...]}`, or a `result.json` (its `best_params`), and
/// check it against the model: every muscle's knots.
pub fn read_params(path: &Path, model: &Model) -> Result<BTreeMap<String, Vec<f64>>> {
    read_params_with(path, model, false)
}

/// [`read_params`], and with `symmetric` (`jump simulate --symmetric`) a muscle of a pair
/// `NAME_r` + `NAME_l` may be left out: it gets its partner's knots (both given must be the
/// same, which [`search_params`](crate::run_folder::search_params) checks).
pub fn read_params_with(path: &Path, model: &Model, symmetric: bool) -> Result<BTreeMap<String, Vec<f64>>> {
    let text = json_input::read_text(path, "params file", "check the path")?;
    let is_result = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .is_some_and(|v| v.get("best_params").is_some());
    if is_result {
        return read_params_from_result(path, model, symmetric);
    }
    let map: BTreeMap<String, Vec<f64>> =
        json_input::parse(path, &text, Some("{\"<MUSCLE>\": [knot values], ...}"))?;
    check_params(map, model, path, symmetric)
}

/// `map` checked against `model`'s muscles; with `symmetric`, a pair's muscle left out gets its
/// partner's knots first.
pub(crate) fn check_params(
    mut map: BTreeMap<String, Vec<f64>>,
    model: &Model,
    path: &Path,
    symmetric: bool,
) -> Result<BTreeMap<String, Vec<f64>>> {
    let names: Vec<&str> = model.muscles.iter().map(|m| m.name.as_str()).collect();
    if symmetric {
        for (a, b) in KnotSharing::symmetric(&names).pairs() {
            let (a, b) = (names[a], names[b]);
            match (map.get(a).cloned(), map.get(b).cloned()) {
                (Some(v), None) => {
                    map.insert(b.to_string(), v);
                }
                (None, Some(v)) => {
                    map.insert(a.to_string(), v);
                }
                _ => {}
            }
        }
    }
    for k in map.keys() {
        if !names.contains(&k.as_str()) {
            return Err(Error::Input(format!(
                "{}: muscle \"{k}\" is not in model \"{}\" (muscles: {})",
                path.display(),
                model.name(),
                names.join(", ")
            )));
        }
    }
    let mut knots = None;
    for n in &names {
        let Some(v) = map.get(*n) else {
            let sharing = KnotSharing::symmetric(&names);
            let m = names.iter().position(|x| x == n).unwrap_or(0);
            let partner = sharing
                .muscles_of(sharing.control_of(m))
                .iter()
                .map(|&p| names[p])
                .find(|p| p != n && map.contains_key(*p));
            let hint = match partner {
                Some(p) if !symmetric => {
                    format!(" (its partner \"{p}\" has knots: give --symmetric for the pair to share them)")
                }
                _ => String::new(),
            };
            return Err(Error::Input(format!(
                "{}: no knot values for muscle \"{n}\"{hint}",
                path.display()
            )));
        };
        if v.is_empty() {
            return Err(Error::Input(format!(
                "{}: muscle \"{n}\" has no knot values",
                path.display()
            )));
        }
        if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(Error::Input(format!(
                "{}: {n}[{i}] = {x} is not finite",
                path.display()
            )));
        }
        match knots {
            None => knots = Some(v.len()),
            Some(k) if k != v.len() => {
                return Err(Error::Input(format!(
                    "{}: muscle \"{n}\" has {} knots but others have {k}; every muscle needs the same number",
                    path.display(),
                    v.len()
                )))
            }
            _ => {}
        }
    }
    Ok(map)
}
