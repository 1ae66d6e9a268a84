//! Shared by jump-opt's tests: reading an optimum kept in `tests/fixtures/`, and the journal
//! lines a resume replays.

use jump_opt::rollout::JumpSettings;
use strand_sim::Model;

/// The fixture `tests/fixtures/<file>`, parsed.
pub fn fixture(file: &str) -> serde_json::Value {
    let path = format!("{}/tests/fixtures/{file}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A fixture's jump settings (its `settings`).
pub fn settings(v: &serde_json::Value) -> JumpSettings {
    serde_json::from_value(v["settings"].clone()).unwrap()
}

/// A fixture's `best_params` (knot values per muscle name) as one parameter vector in the
/// model's muscle order.
pub fn params(model: &Model, v: &serde_json::Value) -> Vec<f64> {
    model
        .muscles
        .iter()
        .flat_map(|m| {
            v["best_params"][&m.name]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The journal lines of `run`'s generations, as a resume replays them (no sample hashes).
pub fn replay_lines(run: &jump_opt::cmaes_driver::OptimizeResult) -> Vec<jump_opt::journal::JournalLine> {
    run.generations
        .iter()
        .map(|g| jump_opt::journal::JournalLine {
            generation: g.generation,
            restart: g.restart,
            fitness: g.fitness.clone(),
            best_so_far: g.best_so_far,
            sample_hash: None,
            termination: Vec::new(),
        })
        .collect()
}
