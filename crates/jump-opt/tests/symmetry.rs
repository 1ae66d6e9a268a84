//! Symmetric knots (`JumpSettings::symmetric`): the search of a two-legged model holds one knot
//! vector per pair `NAME_r` + `NAME_l`, both muscles of a pair get bit for bit the same
//! excitation, and the driver's contract (threads, resume) holds in the reduced search.

use jump_opt::cmaes_driver::{CmaesSettings, Optimizer};
use jump_opt::rollout::{JumpError, JumpProblem, JumpSettings};
use std::sync::Arc;

/// The calibrated human with two legs in name: every muscle split into `NAME_r` and `NAME_l`
/// (each of half the force, on the same path, so the sides overlap in the plane), except GMAX,
/// which is `GMAX_r` alone (an `_r` without its `_l`: a muscle of its own).
fn two_legged_human() -> Arc<strand_sim::Model> {
    let mut v: serde_json::Value =
        serde_json::from_str(include_str!("../../../models/human-calibrated.json")).unwrap();
    let muscles = v["muscles"].as_array().unwrap().clone();
    let mut split = Vec::new();
    for side in ["_r", "_l"] {
        for m in &muscles {
            let name = m["name"].as_str().unwrap();
            if name == "GMAX" && side == "_l" {
                continue;
            }
            let mut m = m.clone();
            m["name"] = format!("{name}{side}").into();
            if name != "GMAX" {
                m["max_force"] = (0.5 * m["max_force"].as_f64().unwrap()).into();
            }
            split.push(m);
        }
    }
    v["muscles"] = split.into();
    Arc::new(strand_sim::Model::from_json_str(&v.to_string()).unwrap())
}

fn settings(symmetric: bool) -> JumpSettings {
    JumpSettings {
        knots: 4,
        t_max: 0.6,
        symmetric,
        ..JumpSettings::default()
    }
}

fn problem(symmetric: bool) -> JumpProblem {
    JumpProblem::new(two_legged_human(), settings(symmetric)).unwrap()
}

/// A deterministic spread of knot values in [-0.5, 1.5] (a fixed LCG).
fn spread(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 0.5
        })
        .collect()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn the_search_holds_one_knot_vector_per_pair() {
    let (full, sym) = (problem(false), problem(true));
    let k = 4;
    // 15 muscles: 7 pairs and GMAX_r alone.
    assert_eq!(full.model().muscles.len(), 15);
    assert_eq!(full.dim(), 15 * k);
    assert_eq!(sym.dim(), 8 * k);
    assert_eq!(sym.sharing().pairs().count(), 7);
    assert_eq!(
        sym.dim(),
        full.dim() - 7 * k,
        "each pair's second knot vector is gone"
    );
    // GMAX_r has no GMAX_l: it is searched alone.
    let gmax = sym
        .model()
        .muscles
        .iter()
        .position(|m| m.name == "GMAX_r")
        .unwrap();
    assert_eq!(sym.sharing().muscles_of(sym.sharing().control_of(gmax)), [gmax]);
    // A vector of the full length is not one of the symmetric search.
    let e = sym.rollout(&vec![0.3; full.dim()]).unwrap_err();
    assert!(e.to_string().contains("expected 32 control parameters"), "{e}");
}

#[test]
fn both_muscles_of_a_pair_get_bit_identical_excitations() {
    let p = problem(true);
    let x = spread(p.dim(), 7);
    let pairs: Vec<(usize, usize)> = p.sharing().pairs().collect();
    let mut ws = strand_sim::Workspace::new(p.model());
    let mut steps = 0;
    let mut varied = false;
    let report = p
        .rollout_with(&x, &mut ws, |v| {
            steps += 1;
            for &(a, b) in &pairs {
                assert_eq!(
                    v.excitation[a].to_bits(),
                    v.excitation[b].to_bits(),
                    "step {steps}"
                );
                assert_eq!(
                    v.state.activation[a].to_bits(),
                    v.state.activation[b].to_bits(),
                    "step {steps}"
                );
            }
            varied |= pairs
                .iter()
                .any(|&(a, _)| v.excitation[a] != v.excitation[pairs[0].0]);
        })
        .unwrap();
    assert!(
        steps > 100 && varied,
        "{steps} steps; the pairs' excitations differ between pairs"
    );
    // The same rollout as the per-muscle search of the expanded knots, bit for bit.
    let knots = p.muscle_knots(&x).unwrap();
    assert_eq!(bits(&p.search_params(&knots).unwrap()), bits(&x));
    let full = problem(false).rollout(&knots).unwrap();
    assert_eq!(full.objective.to_bits(), report.objective.to_bits());
    assert_eq!(full.height_m.to_bits(), report.height_m.to_bits());
    // Knots that differ within a pair have no symmetric search vector.
    let mut uneven = knots.clone();
    uneven[pairs[0].1 * 4 + 2] += 0.1;
    let e = p.search_params(&uneven).unwrap_err();
    assert!(matches!(e, JumpError::Sharing(_)), "{e}");
    assert!(e.to_string().contains("SOL_l"), "{e}");
}

#[test]
fn a_model_without_a_pair_is_refused() {
    let human = Arc::new(
        strand_sim::Model::from_json_str(include_str!("../../../models/human-calibrated.json")).unwrap(),
    );
    let e = JumpProblem::new(human, settings(true)).err().expect("refused");
    let text = e.to_string();
    assert!(matches!(e, JumpError::NoPairs { .. }), "{text}");
    assert!(
        text.contains("model \"human-calibrated\"")
            && text.contains("SOL, GAS")
            && text.contains("NAME_r and NAME_l"),
        "{text}"
    );
}

fn cmaes(threads: usize, generations: usize) -> CmaesSettings {
    CmaesSettings {
        seed: 3,
        population: 6,
        sigma: 0.3,
        max_generations: generations,
        threads,
        max_generations_per_restart: None,
        ipop_restarts: 0,
        ..CmaesSettings::default()
    }
}

#[test]
fn a_symmetric_run_does_not_depend_on_threads_and_resumes_bitwise() {
    let p = problem(true);
    let x0 = vec![0.3; p.dim()];
    let one = Optimizer::new(&p, &x0).settings(cmaes(1, 4)).run().unwrap();
    let two = Optimizer::new(&p, &x0).settings(cmaes(2, 4)).run().unwrap();
    assert_eq!(bits(&one.best_x), bits(&two.best_x));
    assert_eq!(one.best_fitness.to_bits(), two.best_fitness.to_bits());
    for (a, b) in one.generations.iter().zip(&two.generations) {
        assert_eq!(bits(&a.fitness), bits(&b.fitness));
    }
    assert_eq!(one.best_x.len(), 32);
    // Two generations, then a resume from their journal lines to four.
    let first = Optimizer::new(&p, &x0).settings(cmaes(2, 2)).run().unwrap();
    let replay = crate::common::replay_lines(&first);
    let resumed = Optimizer::new(&p, &x0)
        .settings(cmaes(1, 4))
        .replay(&replay)
        .run()
        .unwrap();
    assert_eq!(resumed.replayed_generations, 2);
    assert_eq!(resumed.best_fitness.to_bits(), two.best_fitness.to_bits());
    assert_eq!(bits(&resumed.best_x), bits(&two.best_x));
    let elite = |r: &jump_opt::cmaes_driver::OptimizeResult| -> Vec<Vec<u64>> {
        r.elite.iter().map(|e| bits(&e.x)).collect()
    };
    assert_eq!(elite(&resumed), elite(&two));
}
