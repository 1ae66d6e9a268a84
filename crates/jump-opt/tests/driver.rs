//! Tests of the CMA-ES driver, the journal and replay.

use std::fs;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use jump_opt::cmaes_driver::{
    Bounds, CmaesSettings, DriverError, GateProbe, Objective, OptimizeResult, Optimizer,
};
use jump_opt::journal::{
    parse_journal, read_journal, to_json_line, JournalError, JournalLine, JournalWriter,
};
use jump_opt::observer::{CollectingObserver, GenerationStats, RunStopReason};

// ----- objectives -----

struct Sphere {
    dim: usize,
}

impl Objective for Sphere {
    fn dim(&self) -> usize {
        self.dim
    }
    fn evaluate(&self, x: &[f64]) -> f64 {
        x.iter()
            .enumerate()
            .map(|(i, v)| {
                let d = v - 0.1 * i as f64;
                d * d
            })
            .sum()
    }
}

struct Rosenbrock {
    dim: usize,
}

impl Objective for Rosenbrock {
    fn dim(&self) -> usize {
        self.dim
    }
    fn evaluate(&self, x: &[f64]) -> f64 {
        x.windows(2)
            .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
            .sum()
    }
}

/// Sphere that fails (NaN, or +inf) on part of the space, and counts its calls.
struct Flaky {
    dim: usize,
    calls: AtomicUsize,
}

impl Objective for Flaky {
    fn dim(&self) -> usize {
        self.dim
    }
    fn evaluate(&self, x: &[f64]) -> f64 {
        self.calls.fetch_add(1, Ordering::Relaxed);
        if x[0] > 0.5 {
            f64::NAN
        } else if x[1] > 0.8 {
            f64::INFINITY
        } else {
            x.iter().map(|v| v * v).sum()
        }
    }
}

/// Rosenbrock scaled by a factor: "the objective changed".
struct ScaledRosenbrock {
    dim: usize,
    scale: f64,
}

impl Objective for ScaledRosenbrock {
    fn dim(&self) -> usize {
        self.dim
    }
    fn evaluate(&self, x: &[f64]) -> f64 {
        self.scale * Rosenbrock { dim: self.dim }.evaluate(x)
    }
}

// ----- helpers -----

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("jump_opt_driver_tests");
    fs::create_dir_all(&dir).expect("create temp dir");
    let p = dir.join(name);
    let _ = fs::remove_file(&p);
    p
}

fn settings(seed: u64, population: usize, max_generations: usize) -> CmaesSettings {
    CmaesSettings {
        seed,
        population,
        sigma: 0.3,
        max_generations,
        threads: 1,
        // A single run unless a test asks for restarts (the defaults are a multi-start).
        max_generations_per_restart: None,
        ipop_restarts: 0,
        restart_growth: 2,
        // The driver's tests minimise unbounded test functions (the bounds have their own).
        bounds: None,
        ..CmaesSettings::default()
    }
}

/// A bitwise fingerprint of a result: Debug of f64 prints the shortest round-trip form, so
/// equal strings mean equal bits. Wall-clock fields are zeroed first.
fn fingerprint(r: &OptimizeResult) -> String {
    let mut r = r.clone();
    r.elapsed_s = 0.0;
    r.replayed_generations = 0;
    r.unused_replay_lines = 0;
    for g in &mut r.generations {
        g.elapsed_s = 0.0;
    }
    format!("{r:?}")
}

fn stats_fingerprint(g: &[GenerationStats]) -> String {
    let mut g = g.to_vec();
    for s in &mut g {
        s.elapsed_s = 0.0;
    }
    format!("{g:?}")
}

fn run(
    obj: &dyn Objective,
    x0: &[f64],
    s: &CmaesSettings,
    replay: &[JournalLine],
    journal: Option<&mut JournalWriter>,
) -> OptimizeResult {
    let optimizer = Optimizer::new(obj, x0).settings(s.clone()).replay(replay);
    match journal {
        Some(w) => optimizer.journal(w).run(),
        None => optimizer.run(),
    }
    .expect("optimize")
}

// ----- tests -----

#[test]
fn converges_on_sphere() {
    let obj = Sphere { dim: 8 };
    let mut s = settings(3, 12, 400);
    s.sigma = 0.5;
    let r = run(&obj, &[1.0; 8], &s, &[], None);
    assert!(r.best_fitness < 1e-10, "best {}", r.best_fitness);
    for (i, v) in r.best_x.iter().enumerate() {
        assert!((v - 0.1 * i as f64).abs() < 1e-4);
    }
    assert_eq!(r.evaluations, 12 * r.generations.len());
    // It converged before the budget, so cmaes's own criteria ended the run.
    assert_eq!(r.stop_reason, RunStopReason::RestartsExhausted);
    assert_eq!(r.restarts.len(), 1);
    assert!(!r.restarts[0].termination.is_empty());
    assert!(r.generations.len() < 400);
    // Best-so-far is monotone and equals the running minimum of the generation bests.
    let mut m = f64::INFINITY;
    for g in &r.generations {
        m = m.min(g.best);
        assert_eq!(g.best_so_far, m);
        assert_eq!(g.fitness.len(), 12);
    }
}

#[test]
fn rosenbrock_makes_progress() {
    let obj = Rosenbrock { dim: 6 };
    let s = CmaesSettings {
        sigma: 0.5,
        ..settings(11, 20, 300)
    };
    let r = run(&obj, &[0.0; 6], &s, &[], None);
    let first = r.generations[0].best;
    assert!(r.best_fitness < 1e-3 * first, "{} vs {first}", r.best_fitness);
}

#[test]
fn bitwise_identical_across_thread_counts_and_runs() {
    let obj = Rosenbrock { dim: 8 };
    let base = settings(42, 16, 60);
    let mut prints = Vec::new();
    for threads in [1, 2, 4, 1, 2] {
        let s = CmaesSettings {
            threads,
            ..base.clone()
        };
        let r = run(&obj, &[0.2; 8], &s, &[], None);
        assert_eq!(r.generations.len(), 60);
        prints.push(fingerprint(&r));
    }
    for p in &prints[1..] {
        assert_eq!(p, &prints[0]);
    }
}

/// Sphere whose cost varies by three orders of magnitude from sample to sample (as rollouts
/// do: a fall stops early, a jump runs to its apex), and whose value depends on every
/// iteration of its work loop, so the work cannot be skipped.
struct Uneven {
    dim: usize,
    calls: AtomicUsize,
    /// Calls at the cheapest and at the dearest cost.
    light: AtomicUsize,
    heavy: AtomicUsize,
}

impl Uneven {
    /// Work-loop iterations at `x`: 100 to 100 000, set by the low bits of `x[0]`.
    fn iterations(x: &[f64]) -> u64 {
        let spread = [100, 300, 1_000, 3_000, 10_000, 30_000, 100_000];
        spread[(x[0].to_bits() % spread.len() as u64) as usize]
    }
}

impl Objective for Uneven {
    fn dim(&self) -> usize {
        self.dim
    }
    fn evaluate(&self, x: &[f64]) -> f64 {
        self.calls.fetch_add(1, Ordering::Relaxed);
        let n = Self::iterations(x);
        match n {
            100 => self.light.fetch_add(1, Ordering::Relaxed),
            100_000 => self.heavy.fetch_add(1, Ordering::Relaxed),
            _ => 0,
        };
        let mut acc = 0.0f64;
        for k in 0..n {
            acc = (acc + (k as f64).sqrt()).sin();
        }
        x.iter().map(|v| (v - 0.2) * (v - 0.2)).sum::<f64>() + 1e-9 * acc
    }
}

/// What a run of [`uneven_run`] is compared by: every generation's fitness bits in sample
/// order, the journal's bytes and the result's [`fingerprint`].
type UnevenOutput = (Vec<Vec<u64>>, Vec<u8>, String);

/// The [`Uneven`] problem over two restarts, the second with a doubled population (40 to 80
/// gate threads), 3 generations each, on `threads` threads, through `probe` if given; the
/// journal is written to `journal` (a file name under the test's temp dir).
fn uneven_run(threads: usize, probe: Option<&GateProbe>, journal: &str) -> UnevenOutput {
    let s = CmaesSettings {
        max_generations_per_restart: Some(3),
        ipop_restarts: 1,
        threads,
        ..settings(17, 40, 6)
    };
    let obj = Uneven {
        dim: 6,
        calls: AtomicUsize::new(0),
        light: AtomicUsize::new(0),
        heavy: AtomicUsize::new(0),
    };
    let path = tmp(journal);
    let mut w = JournalWriter::create(&path).unwrap();
    let optimizer = Optimizer::new(&obj, &[0.5; 6]).settings(s).journal(&mut w);
    let r = match probe {
        Some(p) => optimizer.gate_probe(p).run(),
        None => optimizer.run(),
    }
    .expect("optimize");
    drop(w);
    assert_eq!(r.generations.len(), 6);
    assert_eq!(r.restarts.len(), 2);
    assert_eq!(r.generations[5].population, 80);
    // Every sample evaluated exactly once: 3 x 40 + 3 x 80.
    assert_eq!(obj.calls.load(Ordering::Relaxed), 360);
    // The costs really are uneven: both extremes occur (about 1 in 7 samples each).
    assert!(obj.light.load(Ordering::Relaxed) > 20);
    assert!(obj.heavy.load(Ordering::Relaxed) > 20);
    let fitness: Vec<Vec<u64>> = r
        .generations
        .iter()
        .map(|g| g.fitness.iter().map(|f| f.to_bits()).collect())
        .collect();
    let journal = fs::read(&path).unwrap();
    assert_eq!(
        journal.iter().filter(|&&b| b == b'\n').count(),
        6,
        "journal lines"
    );
    (fitness, journal, fingerprint(&r))
}

fn assert_same_run(out: &UnevenOutput, reference: &UnevenOutput, what: &str) {
    assert_eq!(out.0, reference.0, "fitness bits, {what}");
    assert_eq!(out.1, reference.1, "journal bytes, {what}");
    assert_eq!(out.2, reference.2, "result, {what}");
}

#[test]
fn uneven_costs_give_identical_fitness_and_journal_for_one_two_and_three_threads() {
    let reference = uneven_run(1, None, "uneven-1.jsonl");
    for threads in [2, 3] {
        let out = uneven_run(threads, None, &format!("uneven-{threads}.jsonl"));
        assert_same_run(&out, &reference, &format!("{threads} threads"));
    }
}

#[test]
fn forced_partial_batches_change_no_fitness_journal_byte_or_result() {
    // The reference: normal batching (no probe, as every real run), one thread.
    let reference = uneven_run(1, None, "partial-normal-1.jsonl");
    for threads in [2, 3] {
        let out = uneven_run(threads, None, &format!("partial-normal-{threads}.jsonl"));
        assert_same_run(&out, &reference, &format!("normal batching, {threads} threads"));
    }
    // The stall fallback, forced: the gate threads beyond the first `hold` of a generation
    // wait until the driver has timed out (after 1 ms without a new sample) and taken what
    // had arrived, and the rest come in one or more later batches (how many depends on
    // timing). Hold 1: a first batch of one sample; hold 13: 13 of 40 and of 80.
    for hold in [1, 13] {
        for threads in [1, 2, 3] {
            let probe = GateProbe::forcing_partial_batches(Duration::from_millis(1), hold);
            let out = uneven_run(
                threads,
                Some(&probe),
                &format!("partial-hold{hold}-{threads}.jsonl"),
            );
            let what = format!("partial batches (hold {hold}), {threads} threads");
            eprintln!(
                "{what}: {} gated generations, {} batches, {} taken by the stall fallback",
                probe.gated_generations(),
                probe.batches(),
                probe.stalled_batches()
            );
            // The fallback really ran: every generation went through the gate, its first
            // batch was taken by the stall timeout, and the held samples came later.
            assert_eq!(probe.gated_generations(), 6, "{what}");
            assert!(probe.stalled_batches() >= 6, "{what}");
            assert!(probe.batches() >= 12, "{what}");
            assert_same_run(&out, &reference, &what);
        }
    }
}

#[test]
fn populations_above_the_gate_limit_are_bitwise_identical_across_threads_too() {
    // 600 samples: past the gate's 512 threads, cmaes evaluates in its own chunks.
    let obj = Rosenbrock { dim: 4 };
    let base = settings(5, 600, 3);
    let prints: Vec<String> = [1, 2, 3]
        .into_iter()
        .map(|threads| {
            let s = CmaesSettings {
                threads,
                ..base.clone()
            };
            let r = run(&obj, &[0.2; 4], &s, &[], None);
            assert_eq!(r.evaluations, 1800);
            fingerprint(&r)
        })
        .collect();
    assert_eq!(prints[1], prints[0]);
    assert_eq!(prints[2], prints[0]);
}

#[test]
fn a_run_stepped_generation_by_generation_equals_run() {
    // Restarts (cap 4 per run), a resume from a journal's first 6 lines, the budget in the
    // middle of a restart: every branch of run_generation().
    let obj = Rosenbrock { dim: 5 };
    let s = CmaesSettings {
        max_generations_per_restart: Some(4),
        ipop_restarts: 3,
        ..settings(9, 8, 14)
    };
    let path = tmp("stepped.jsonl");
    let mut w = JournalWriter::create(&path).unwrap();
    let whole = run(&obj, &[0.3; 5], &s, &[], Some(&mut w));
    drop(w);
    assert_eq!(whole.stop_reason, RunStopReason::MaxGenerations);
    assert_eq!(whole.restarts.len(), 4);
    let lines = read_journal(&path).unwrap().lines;
    for replay in [&[][..], &lines[..6]] {
        let mut stepped = Optimizer::new(&obj, &[0.3; 5])
            .settings(s.clone())
            .replay(replay)
            .start()
            .unwrap();
        let mut seen = Vec::new();
        while let Some(g) = stepped.run_generation().unwrap() {
            seen.push((g.generation, g.restart));
        }
        assert_eq!(stepped.generations().len(), 14);
        assert_eq!(stepped.best().1.to_bits(), whole.best_fitness.to_bits());
        // Once stopped it stays stopped.
        assert!(stepped.run_generation().unwrap().is_none());
        let r = stepped.finish().unwrap();
        let expected: Vec<(usize, usize)> = whole
            .generations
            .iter()
            .map(|g| (g.generation, g.restart))
            .collect();
        assert_eq!(seen, expected);
        assert_eq!(fingerprint(&r), fingerprint(&whole));
    }
}

#[test]
fn an_interrupted_run_resumed_from_its_journal_equals_an_uninterrupted_one() {
    // Interrupt in the middle of a restart (cap 4 per run), then resume to the budget.
    let obj = Rosenbrock { dim: 5 };
    let s = CmaesSettings {
        max_generations_per_restart: Some(4),
        ipop_restarts: 3,
        ..settings(9, 8, 14)
    };
    let whole = run(&obj, &[0.3; 5], &s, &[], None);
    let path = tmp("interrupted.jsonl");
    let mut w = JournalWriter::create(&path).unwrap();
    let mut part = Optimizer::new(&obj, &[0.3; 5])
        .settings(s.clone())
        .journal(&mut w)
        .start()
        .unwrap();
    for _ in 0..6 {
        assert!(part.run_generation().unwrap().is_some());
    }
    let cut = part.interrupt().unwrap();
    drop(w);
    assert_eq!(cut.stop_reason, RunStopReason::Interrupted);
    assert_eq!(cut.generations.len(), 6);
    assert_eq!(
        stats_fingerprint(&cut.generations),
        stats_fingerprint(&whole.generations[..6])
    );
    let best6 = whole.generations[5].best_so_far;
    assert_eq!(cut.best_fitness.to_bits(), best6.to_bits());
    // The restart in progress (generations 4 and 5 of restart 1) is closed as interrupted.
    assert_eq!(cut.restarts.len(), 2);
    assert_eq!(cut.restarts[1].termination, vec!["Interrupted".to_string()]);
    assert_eq!(cut.restarts[1].generations, 2);

    let lines = read_journal(&path).unwrap().lines;
    assert_eq!(lines.len(), 6);
    let resumed = run(&obj, &[0.3; 5], &s, &lines, None);
    assert_eq!(resumed.replayed_generations, 6);
    assert_eq!(fingerprint(&resumed), fingerprint(&whole));

    // Interrupting a run with nothing left to do is finishing it.
    let mut done = Optimizer::new(&obj, &[0.3; 5])
        .settings(s.clone())
        .start()
        .unwrap();
    while done.run_generation().unwrap().is_some() {}
    let r = done.interrupt().unwrap();
    assert_eq!(r.stop_reason, RunStopReason::MaxGenerations);
    assert_eq!(fingerprint(&r), fingerprint(&whole));
    // Before the last generation's boundary was seen: still nothing left, still finished.
    let mut last = Optimizer::new(&obj, &[0.3; 5]).settings(s).start().unwrap();
    for _ in 0..14 {
        assert!(last.run_generation().unwrap().is_some());
    }
    let r = last.interrupt().unwrap();
    assert_eq!(r.stop_reason, RunStopReason::MaxGenerations);
    assert_eq!(fingerprint(&r), fingerprint(&whole));
}

#[test]
fn fitness_is_in_cmaes_sample_order() {
    // Drive cmaes directly with its serial `next()`, recording the call order, and compare with
    // the driver's per-generation fitness (evaluated in parallel).
    use cmaes::{CMAESOptions, DVector};
    use std::cell::RefCell;
    let obj = Rosenbrock { dim: 6 };
    let s = CmaesSettings {
        threads: 3,
        ..settings(5, 10, 12)
    };
    let r = run(&obj, &[0.3; 6], &s, &[], None);

    let calls = RefCell::new(Vec::new());
    let f = |x: &DVector<f64>| {
        let v = obj.evaluate(x.as_slice());
        calls.borrow_mut().push(v);
        v
    };
    let mut es = CMAESOptions::new(vec![0.3; 6], 0.3)
        .population_size(10)
        .seed(5)
        .build(f)
        .unwrap();
    for g in &r.generations {
        calls.borrow_mut().clear();
        let _ = es.next();
        let order = calls.borrow().clone();
        assert_eq!(format!("{order:?}"), format!("{:?}", g.fitness));
        let mut sorted = order.clone();
        sorted.sort_by(f64::total_cmp);
        assert_eq!(g.best, sorted[0]);
    }
    // Sample order is not the sorted order.
    assert!(r
        .generations
        .iter()
        .any(|g| g.fitness.windows(2).any(|w| w[0] > w[1])));
}

#[test]
fn resume_from_journal_equals_uninterrupted_run() {
    let obj = Rosenbrock { dim: 8 };
    let x0 = [0.1; 8];
    let full_settings = CmaesSettings {
        threads: 2,
        ..settings(9, 14, 40)
    };

    // Uninterrupted run with a journal.
    let full_path = tmp("full.jsonl");
    let mut w = JournalWriter::create(&full_path).unwrap();
    let full = run(&obj, &x0, &full_settings, &[], Some(&mut w));
    drop(w);

    // Interrupted after 15 generations (different thread count)...
    let part_path = tmp("part.jsonl");
    let part_settings = CmaesSettings {
        max_generations: 15,
        threads: 1,
        ..full_settings.clone()
    };
    let mut w = JournalWriter::create(&part_path).unwrap();
    let part = run(&obj, &x0, &part_settings, &[], Some(&mut w));
    drop(w);
    assert_eq!(part.generations.len(), 15);
    assert_eq!(part.stop_reason, RunStopReason::MaxGenerations);

    // ...then resumed to 40 with replay, appending to the same journal.
    let (mut w, contents) = JournalWriter::resume(&part_path).unwrap();
    assert!(contents.warning.is_none());
    assert_eq!(contents.lines.len(), 15);
    let mut obs = CollectingObserver::new();
    let resumed_settings = CmaesSettings {
        threads: 3,
        ..full_settings.clone()
    };
    let resumed = Optimizer::new(&obj, &x0)
        .settings(resumed_settings.clone())
        .replay(&contents.lines)
        .journal(&mut w)
        .observer(&mut obs)
        .run()
        .unwrap();
    drop(w);
    assert_eq!(resumed.replayed_generations, 15);
    assert_eq!(w_lines(&part_path), 40);

    // Settings differ only in threads, which must not matter.
    let mut a = full.clone();
    let mut b = resumed.clone();
    a.elapsed_s = 0.0;
    b.elapsed_s = 0.0;
    assert_eq!(fingerprint(&a), fingerprint(&b));
    assert_eq!(
        fs::read(&full_path).unwrap(),
        fs::read(&part_path).unwrap(),
        "journals differ"
    );
    // Observers saw every generation, replayed ones included, identical to the result.
    assert_eq!(obs.start.as_ref().unwrap().replay_generations, 15);
    assert_eq!(
        stats_fingerprint(&obs.generations),
        stats_fingerprint(&resumed.generations)
    );
    let summary = obs.summary.unwrap();
    assert_eq!(summary.generations, 40);
    assert_eq!(summary.replayed_generations, 15);
    assert_eq!(summary.best_fitness.to_bits(), full.best_fitness.to_bits());

    // A journal longer than max_generations: replay stops at max_generations.
    let lines = read_journal(&full_path).unwrap().lines;
    let short = CmaesSettings {
        max_generations: 25,
        ..full_settings.clone()
    };
    let from_replay = run(&obj, &x0, &short, &lines, None);
    let direct = run(&obj, &x0, &short, &[], None);
    assert_eq!(from_replay.replayed_generations, 25);
    assert_eq!(from_replay.unused_replay_lines, 15);
    assert_eq!(fingerprint(&from_replay), fingerprint(&direct));

    // Replaying the whole journal with the same budget evaluates nothing new (except the one
    // verification) and gives the same result.
    let all = run(&obj, &x0, &full_settings, &lines, None);
    assert_eq!(all.replayed_generations, 40);
    assert_eq!(fingerprint(&all), fingerprint(&full));
}

fn w_lines(p: &std::path::Path) -> usize {
    read_journal(p).unwrap().lines.len()
}

#[test]
fn ipop_restart_doubles_population() {
    // Per-restart cap: three restarts of 10 generations.
    let obj = Sphere { dim: 4 };
    let s = CmaesSettings {
        ipop_restarts: 2,
        max_generations_per_restart: Some(10),
        ..settings(1, 8, 100)
    };
    let r = run(&obj, &[0.5; 4], &s, &[], None);
    assert_eq!(r.restarts.len(), 3);
    assert_eq!(r.stop_reason, RunStopReason::RestartsExhausted);
    for (i, info) in r.restarts.iter().enumerate() {
        assert_eq!(info.restart, i);
        assert_eq!(info.population, 8 << i);
        assert_eq!(info.seed, s.seed_for_restart(i));
        assert_eq!(
            info.seed,
            1u64.wrapping_add((i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
        );
        assert_eq!(info.generations, 10);
        assert_eq!(info.first_generation, 10 * i);
        assert_eq!(info.termination, vec!["MaxGenerationsPerRestart".to_string()]);
    }
    for g in &r.generations {
        assert_eq!(g.population, 8 << g.restart);
        assert_eq!(g.fitness.len(), g.population);
        assert_eq!(g.generation_in_restart, g.generation - 10 * g.restart);
    }
    assert_eq!(r.evaluations, 10 * (8 + 16 + 32));

    // Restarts triggered by cmaes's own termination (the sphere converges).
    let s = CmaesSettings {
        ipop_restarts: 1,
        ..settings(2, 6, 3000)
    };
    let r = run(&obj, &[0.5; 4], &s, &[], None);
    assert_eq!(r.restarts.len(), 2, "{:?}", r.restarts);
    assert_eq!(r.restarts[1].population, 12);
    assert!(!r.restarts[0].termination.is_empty());
    assert!(r.restarts[0]
        .termination
        .iter()
        .all(|t| t != "MaxGenerations" && t != "MaxGenerationsPerRestart"));
    assert_eq!(r.stop_reason, RunStopReason::RestartsExhausted);
}

#[test]
fn resume_across_an_early_termination_and_restart() {
    let obj = Sphere { dim: 4 };
    let x0 = [0.5; 4];
    let s = CmaesSettings {
        ipop_restarts: 1,
        threads: 2,
        ..settings(2, 6, 3000)
    };
    let full_path = tmp("ipop_full.jsonl");
    let mut w = JournalWriter::create(&full_path).unwrap();
    let full = run(&obj, &x0, &s, &[], Some(&mut w));
    drop(w);
    let first_len = full.restarts[0].generations;
    let total = full.generations.len();
    assert!(total > first_len + 5);

    // The journal records where restart 0 ended, by cmaes's criteria.
    let lines = read_journal(&full_path).unwrap().lines;
    assert_eq!(lines.len(), total);
    assert_eq!(lines[first_len - 1].termination, full.restarts[0].termination);
    assert!(lines[..first_len - 1].iter().all(|l| l.termination.is_empty()));
    assert_eq!(lines[first_len].restart, 1);

    // Stop a few generations into restart 1, then resume.
    let k = first_len + 3;
    let part_path = tmp("ipop_part.jsonl");
    let mut w = JournalWriter::create(&part_path).unwrap();
    let part_s = CmaesSettings {
        max_generations: k,
        ..s.clone()
    };
    let part = run(&obj, &x0, &part_s, &[], Some(&mut w));
    drop(w);
    assert_eq!(part.generations.len(), k);
    assert_eq!(part.restarts.len(), 2);
    assert_eq!(part.restarts[1].termination, vec!["MaxGenerations".to_string()]);

    let (mut w, contents) = JournalWriter::resume(&part_path).unwrap();
    let resumed = run(&obj, &x0, &s, &contents.lines, Some(&mut w));
    drop(w);
    assert_eq!(fingerprint(&resumed), fingerprint(&full));
    assert_eq!(fs::read(&full_path).unwrap(), fs::read(&part_path).unwrap());

    // Stopping exactly at the end of restart 0 and resuming also works.
    let part_s = CmaesSettings {
        max_generations: first_len,
        ..s.clone()
    };
    let r0 = run(&obj, &x0, &part_s, &lines[..first_len], None);
    assert_eq!(r0.generations.len(), first_len);
    let resumed = run(&obj, &x0, &s, &lines[..first_len], None);
    assert_eq!(fingerprint(&resumed), fingerprint(&full));
}

#[test]
fn non_finite_objective_gets_the_penalty_and_does_not_abort() {
    let obj = Flaky {
        dim: 5,
        calls: AtomicUsize::new(0),
    };
    let s = CmaesSettings {
        sigma: 1.0,
        threads: 2,
        failure_penalty: 1234.5,
        ..settings(8, 10, 30)
    };
    let r = run(&obj, &[0.4; 5], &s, &[], None);
    assert_eq!(r.generations.len(), 30);
    assert_eq!(obj.calls.load(Ordering::Relaxed), 300);
    let penalised = r
        .generations
        .iter()
        .flat_map(|g| &g.fitness)
        .filter(|f| **f == 1234.5)
        .count();
    assert!(penalised > 0, "the test should hit NaN/inf");
    assert!(r
        .generations
        .iter()
        .all(|g| g.fitness.iter().all(|f| f.is_finite())));
    assert!(r.best_fitness < 1.0);
    // Same with the journal (values must be finite to be written) and a replay.
    let p = tmp("flaky.jsonl");
    let mut w = JournalWriter::create(&p).unwrap();
    let a = run(&obj, &[0.4; 5], &s, &[], Some(&mut w));
    drop(w);
    let lines = read_journal(&p).unwrap().lines;
    let b = run(&obj, &[0.4; 5], &s, &lines, None);
    assert_eq!(fingerprint(&a), fingerprint(&b));
    assert_eq!(fingerprint(&a), fingerprint(&r));
}

#[test]
fn journal_truncation_is_repaired() {
    let obj = Rosenbrock { dim: 6 };
    let x0 = [0.0; 6];
    let s = settings(77, 10, 20);
    let full_path = tmp("trunc_full.jsonl");
    let mut w = JournalWriter::create(&full_path).unwrap();
    let full = run(&obj, &x0, &s, &[], Some(&mut w));
    drop(w);
    let full_bytes = fs::read(&full_path).unwrap();

    // Simulate a crash while writing line 13: 12 complete lines and half of the 13th.
    let lines: Vec<&[u8]> = full_bytes.split_inclusive(|b| *b == b'\n').collect();
    assert_eq!(lines.len(), 20);
    let mut crashed: Vec<u8> = lines[..12].concat();
    crashed.extend_from_slice(&lines[12][..lines[12].len() / 2]);
    let p = tmp("trunc.jsonl");
    fs::write(&p, &crashed).unwrap();

    let c = read_journal(&p).unwrap();
    assert_eq!(c.lines.len(), 12);
    let warning = c.warning.expect("a warning");
    assert!(warning.contains("line 13"), "{warning}");
    assert_eq!(c.valid_len as usize, lines[..12].concat().len());

    let (mut w, c) = JournalWriter::resume(&p).unwrap();
    assert!(c.warning.is_some());
    // The file was cut back to its valid prefix.
    assert_eq!(fs::read(&p).unwrap(), lines[..12].concat());
    let resumed = run(&obj, &x0, &s, &c.lines, Some(&mut w));
    drop(w);
    assert_eq!(fingerprint(&resumed), fingerprint(&full));
    assert_eq!(fs::read(&p).unwrap(), full_bytes);

    // A complete last line without its newline is kept, and the newline is added on resume.
    let mut no_nl: Vec<u8> = lines[..5].concat();
    no_nl.pop();
    fs::write(&p, &no_nl).unwrap();
    let (mut w, c) = JournalWriter::resume(&p).unwrap();
    assert!(c.warning.is_none());
    assert_eq!(c.lines.len(), 5);
    let resumed = run(&obj, &x0, &s, &c.lines, Some(&mut w));
    drop(w);
    assert_eq!(fingerprint(&resumed), fingerprint(&full));
    assert_eq!(fs::read(&p).unwrap(), full_bytes);

    // Garbage (e.g. zeros after a crash) as the last line is dropped too.
    let mut zeros: Vec<u8> = lines[..3].concat();
    zeros.extend_from_slice(&[0u8; 40]);
    let c = parse_journal(&zeros).unwrap();
    assert_eq!(c.lines.len(), 3);
    assert!(c.warning.is_some());

    // A bad line in the middle is an error naming its line number.
    let mut bad: Vec<u8> = lines[..4].concat();
    bad.extend_from_slice(b"{\"generation\":4,\"oops\n");
    bad.extend_from_slice(&lines[5..8].concat());
    match parse_journal(&bad) {
        Err(JournalError::Parse { line, .. }) => assert_eq!(line, 5),
        other => panic!("expected a parse error, got {other:?}"),
    }
    let err = parse_journal(&bad).unwrap_err().to_string();
    assert!(err.contains("line 5"), "{err}");

    // Empty journal.
    let c = parse_journal(b"").unwrap();
    assert!(c.lines.is_empty() && c.warning.is_none());
}

/// SplitMix64, for test data without extra dependencies.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

#[test]
fn journal_floats_round_trip_bitwise() {
    let mut rng = SplitMix(0xDEC0DE);
    let mut values = vec![
        1e6,
        -1e6,
        0.0,
        -0.0,
        1.0,
        0.1,
        1.0 / 3.0,
        f64::MAX,
        f64::MIN,
        f64::MIN_POSITIVE,
        f64::EPSILON,
        f64::from_bits(1),                     // smallest subnormal, 5e-324
        f64::from_bits(0x000F_FFFF_FFFF_FFFF), // largest subnormal
        f64::MIN_POSITIVE / 3.0,
        -f64::from_bits(12345),
        f64::from_bits(0x0010_0000_0000_0001),
        9_007_199_254_740_992.0,
        123_456_789_012_345_680.0,
        1e-300,
        1e300,
    ];
    // Random bit patterns (all exponents), random subnormals, and "typical" magnitudes.
    while values.len() < 20_000 {
        let b = rng.next();
        let v = f64::from_bits(b);
        if v.is_finite() {
            values.push(v);
        }
        values.push(f64::from_bits(rng.next() & 0x800F_FFFF_FFFF_FFFF));
        values.push((rng.next() >> 11) as f64 / (1u64 << 53) as f64 * 10.0 - 5.0);
    }
    let p = tmp("floats.jsonl");
    let mut w = JournalWriter::create(&p).unwrap();
    let mut written = Vec::new();
    for (g, chunk) in values.chunks(97).enumerate() {
        let line = JournalLine {
            generation: g,
            restart: g % 3,
            fitness: chunk.to_vec(),
            best_so_far: chunk[0],
            sample_hash: Some(format!("{:016x}", rng.next())),
            termination: if g % 5 == 0 {
                vec!["TolFun".to_string()]
            } else {
                vec![]
            },
        };
        w.write_line(&line).unwrap();
        written.push(line);
    }
    assert_eq!(w.lines_written(), written.len());
    drop(w);
    let read = read_journal(&p).unwrap();
    assert!(read.warning.is_none());
    assert_eq!(read.lines.len(), written.len());
    for (a, b) in written.iter().zip(&read.lines) {
        assert_eq!(a.generation, b.generation);
        assert_eq!(a.restart, b.restart);
        assert_eq!(a.sample_hash, b.sample_hash);
        assert_eq!(a.termination, b.termination);
        assert_eq!(a.best_so_far.to_bits(), b.best_so_far.to_bits());
        assert_eq!(a.fitness.len(), b.fitness.len());
        for (x, y) in a.fitness.iter().zip(&b.fitness) {
            assert_eq!(x.to_bits(), y.to_bits(), "{x:e} came back as {y:e}");
        }
    }

    // The documented line format.
    let line = JournalLine {
        generation: 3,
        restart: 1,
        fitness: vec![1e6, 0.5],
        best_so_far: 0.5,
        sample_hash: None,
        termination: vec![],
    };
    assert_eq!(
        to_json_line(&line).unwrap(),
        r#"{"generation":3,"restart":1,"fitness":[1000000.0,0.5],"best_so_far":0.5}"#
    );
    // Non-finite values are refused rather than written as null.
    let bad = JournalLine {
        fitness: vec![f64::NAN],
        ..line
    };
    assert!(matches!(
        to_json_line(&bad),
        Err(JournalError::NonFinite { generation: 3, .. })
    ));
    // Creating over an existing journal is refused.
    assert!(JournalWriter::create(&p).is_err());
}

#[test]
fn replay_detects_a_different_run() {
    let obj = Rosenbrock { dim: 6 };
    let x0 = [0.0; 6];
    let s = settings(5, 10, 12);
    let p = tmp("mismatch.jsonl");
    let mut w = JournalWriter::create(&p).unwrap();
    let _ = run(&obj, &x0, &s, &[], Some(&mut w));
    drop(w);
    let lines = read_journal(&p).unwrap().lines;

    // Other seed: the samples differ.
    let other_seed = CmaesSettings { seed: 6, ..s.clone() };
    let e = Optimizer::new(&obj, &x0)
        .settings(other_seed.clone())
        .replay(&lines)
        .run()
        .unwrap_err();
    assert!(
        matches!(e, DriverError::ReplayMismatch { generation: 0, .. }),
        "{e}"
    );

    // Other start point.
    let e = Optimizer::new(&obj, &[0.1; 6])
        .settings(s.clone())
        .replay(&lines)
        .run()
        .unwrap_err();
    assert!(matches!(e, DriverError::ReplayMismatch { .. }), "{e}");

    // Other population: sample count mismatch.
    let other_pop = CmaesSettings {
        population: 12,
        ..s.clone()
    };
    let e = Optimizer::new(&obj, &x0)
        .settings(other_pop.clone())
        .replay(&lines)
        .run()
        .unwrap_err();
    assert!(
        matches!(
            e,
            DriverError::SampleCountMismatch {
                generation: 0,
                expected: 12,
                found: 10
            }
        ),
        "{e}"
    );

    // A tampered sample count in one line.
    let mut tampered = lines.clone();
    tampered[4].fitness.pop();
    let e = Optimizer::new(&obj, &x0)
        .settings(s.clone())
        .replay(&tampered)
        .run()
        .unwrap_err();
    assert!(
        matches!(e, DriverError::SampleCountMismatch { generation: 4, .. }),
        "{e}"
    );

    // Changed objective: caught by re-evaluating the best journaled sample.
    let changed = ScaledRosenbrock { dim: 6, scale: 1.5 };
    let longer = CmaesSettings {
        max_generations: 20,
        ..s.clone()
    };
    let e = Optimizer::new(&changed, &x0)
        .settings(longer.clone())
        .replay(&lines)
        .run()
        .unwrap_err();
    assert!(matches!(e, DriverError::ReplayVerification { .. }), "{e}");
    let e = Optimizer::new(&changed, &x0)
        .settings(s.clone())
        .replay(&lines)
        .run()
        .unwrap_err();
    assert!(matches!(e, DriverError::ReplayVerification { .. }), "{e}");

    // A journal line that claims a different restart.
    let mut tampered = lines.clone();
    tampered[2].restart = 1;
    let e = Optimizer::new(&obj, &x0)
        .settings(s.clone())
        .replay(&tampered)
        .run()
        .unwrap_err();
    assert!(
        matches!(e, DriverError::ReplayMismatch { generation: 2, .. }),
        "{e}"
    );

    // The unmodified journal replays fine.
    assert!(Optimizer::new(&obj, &x0)
        .settings(longer.clone())
        .replay(&lines)
        .run()
        .is_ok());
}

#[test]
fn invalid_input_is_an_error_not_a_panic() {
    let obj = Sphere { dim: 3 };
    let ok = settings(0, 6, 5);
    let cases = [
        CmaesSettings {
            threads: 0,
            ..ok.clone()
        },
        CmaesSettings {
            population: 1,
            ..ok.clone()
        },
        CmaesSettings {
            sigma: 0.0,
            ..ok.clone()
        },
        CmaesSettings {
            sigma: f64::NAN,
            ..ok.clone()
        },
        CmaesSettings {
            max_generations: 0,
            ..ok.clone()
        },
        CmaesSettings {
            failure_penalty: f64::INFINITY,
            ..ok.clone()
        },
        CmaesSettings {
            ipop_restarts: 200,
            ..ok.clone()
        },
        CmaesSettings {
            max_generations_per_restart: Some(0),
            ..ok.clone()
        },
    ];
    for s in &cases {
        let e = Optimizer::new(&obj, &[0.0; 3])
            .settings(s.clone())
            .run()
            .unwrap_err();
        assert!(matches!(e, DriverError::InvalidSettings(_)), "{e}");
    }
    assert!(matches!(
        Optimizer::new(&obj, &[0.0; 2]).settings(ok.clone()).run(),
        Err(DriverError::DimensionMismatch { expected: 3, got: 2 })
    ));
    assert!(matches!(
        Optimizer::new(&obj, &[0.0, f64::NAN, 0.0])
            .settings(ok.clone())
            .run(),
        Err(DriverError::NonFiniteStart { index: 1, .. })
    ));
    assert!(matches!(
        Optimizer::new(&Sphere { dim: 0 }, &[]).settings(ok.clone()).run(),
        Err(DriverError::ZeroDimension)
    ));

    struct Panics;
    impl Objective for Panics {
        fn dim(&self) -> usize {
            2
        }
        fn evaluate(&self, _: &[f64]) -> f64 {
            panic!("objective exploded")
        }
    }
    let e = Optimizer::new(&Panics, &[0.0; 2])
        .settings(ok.clone())
        .run()
        .unwrap_err();
    assert!(e.to_string().contains("objective exploded"), "{e}");
    // Stepped, the failed generation ends the run.
    let mut run = Optimizer::new(&Panics, &[0.0; 2])
        .settings(ok.clone())
        .start()
        .unwrap();
    assert!(matches!(
        run.run_generation(),
        Err(DriverError::ObjectivePanicked(_))
    ));
    assert!(matches!(run.run_generation(), Err(DriverError::Internal(_))));
    assert!(run.finish().is_err());
}

#[test]
fn settings_serde_defaults() {
    // A missing field takes its default, except `bounds`: settings written before the bounds
    // existed read as unbounded, so those runs resume as they were made.
    let s: CmaesSettings = serde_json::from_str(r#"{"seed": 12}"#).unwrap();
    assert_eq!(
        s,
        CmaesSettings {
            seed: 12,
            bounds: None,
            ..CmaesSettings::default()
        }
    );
    assert_eq!(
        CmaesSettings::default().bounds,
        Some(jump_opt::cmaes_driver::DEFAULT_KNOT_BOUNDS)
    );
    let d = CmaesSettings::default();
    assert_eq!(
        (
            d.seed,
            d.population,
            d.sigma,
            d.max_generations,
            d.max_generations_per_restart,
            d.ipop_restarts,
            d.restart_growth,
            d.failure_penalty
        ),
        (1, 40, 0.4, 120, Some(30), 1000, 1, 1e6)
    );
    assert_eq!(d.threads, jump_opt::cmaes_driver::default_threads());
    let text = serde_json::to_string(&d).unwrap();
    let back: CmaesSettings = serde_json::from_str(&text).unwrap();
    assert_eq!(back, d);
}

#[test]
fn multi_start_keeps_the_population() {
    let obj = Sphere { dim: 4 };
    let s = CmaesSettings {
        ipop_restarts: 3,
        restart_growth: 1,
        max_generations_per_restart: Some(5),
        ..settings(1, 8, 100)
    };
    let r = run(&obj, &[0.5; 4], &s, &[], None);
    assert_eq!(r.restarts.len(), 4);
    assert!(r.restarts.iter().all(|i| i.population == 8));
    // Neighbouring seeds share no restart seed.
    let t = CmaesSettings { seed: 2, ..s.clone() };
    for i in 0..4 {
        for k in 0..4 {
            assert_ne!(s.seed_for_restart(i), t.seed_for_restart(k));
        }
    }
}

/// Sphere that marks failures with its own value (77) on part of the space, and fails with
/// NaN on another part (which the driver replaces by its penalty).
struct MarksFailures {
    dim: usize,
}

impl Objective for MarksFailures {
    fn dim(&self) -> usize {
        self.dim
    }
    fn evaluate(&self, x: &[f64]) -> f64 {
        if x[0] > 0.3 {
            77.0
        } else if x[1] > 0.8 {
            f64::NAN
        } else {
            x.iter().map(|v| v * v).sum()
        }
    }
    fn failure_value(&self) -> Option<f64> {
        Some(77.0)
    }
}

#[test]
fn the_failed_samples_are_kept_in_sample_order_up_to_the_cap_for_every_thread_count_and_replay() {
    use jump_opt::cmaes_driver::FAILED_SAMPLES_KEPT;
    let obj = MarksFailures { dim: 4 };
    let failed_of = |r: &OptimizeResult| -> Vec<(usize, usize)> {
        r.failed.iter().map(|f| (f.generation, f.sample)).collect()
    };
    // What the generations' fitness says failed, in sample order.
    let expected = |r: &OptimizeResult, penalty: f64| -> Vec<(usize, usize)> {
        r.generations
            .iter()
            .flat_map(|g| {
                g.fitness
                    .iter()
                    .enumerate()
                    .filter(|(_, f)| **f == 77.0 || **f == penalty)
                    .map(move |(i, _)| (g.generation, i))
            })
            .take(FAILED_SAMPLES_KEPT)
            .collect()
    };
    let base = CmaesSettings {
        sigma: 0.6,
        failure_penalty: 1234.5,
        ..settings(5, 10, 25)
    };
    let mut reference = None;
    for threads in [1, 3] {
        let s = CmaesSettings {
            threads,
            ..base.clone()
        };
        let r = run(&obj, &[0.3; 4], &s, &[], None);
        let got = failed_of(&r);
        assert_eq!(got, expected(&r, 1234.5), "{threads} threads");
        assert!(
            got.len() > 10 && got.len() < r.evaluations,
            "both kinds and successes: {got:?}"
        );
        let both_kinds = r.failed.iter().any(|f| obj.evaluate(&f.x) == 77.0)
            && r.failed.iter().any(|f| obj.evaluate(&f.x).is_nan());
        assert!(
            both_kinds,
            "the objective's own mark and the NaN replaced by the penalty"
        );
        for f in &r.failed {
            let v = obj.evaluate(&f.x);
            assert!(v == 77.0 || v.is_nan(), "a kept sample fails again: {v}");
            assert_eq!(r.generations[f.generation].fitness[f.sample].to_bits(), {
                if v == 77.0 {
                    77.0f64.to_bits()
                } else {
                    1234.5f64.to_bits()
                }
            });
        }
        match &reference {
            None => reference = Some(r.failed.clone()),
            Some(a) => assert_eq!(
                a, &r.failed,
                "the same samples, bit for bit, on {threads} threads"
            ),
        }
    }
    // A run replayed from its journal keeps the same samples (replayed generations count).
    let p = tmp("marks_failures.jsonl");
    let mut w = JournalWriter::create(&p).unwrap();
    let a = run(&obj, &[0.3; 4], &base, &[], Some(&mut w));
    drop(w);
    let lines = read_journal(&p).unwrap().lines;
    let b = run(&obj, &[0.3; 4], &base, &lines[..12], None);
    assert_eq!(a.failed, b.failed);
    assert_eq!(Some(&a.failed), reference.as_ref());
    // Beyond the cap only the first are kept: start where every sample fails.
    let s = CmaesSettings {
        sigma: 0.01,
        ..settings(6, 20, 20)
    };
    let r = run(&obj, &[0.9; 4], &s, &[], None);
    let failed: usize = r
        .generations
        .iter()
        .flat_map(|g| &g.fitness)
        .filter(|f| **f == 77.0)
        .count();
    assert!(failed > FAILED_SAMPLES_KEPT, "{failed} failures");
    assert_eq!(r.failed.len(), FAILED_SAMPLES_KEPT);
    assert_eq!(failed_of(&r), expected(&r, s.failure_penalty));
    assert_eq!((r.failed[0].generation, r.failed[0].sample), (0, 0));
}

// ----- bounds -----

/// A sphere whose minimum lies partly outside [0, 1], recording every point it is asked about.
struct SeenSphere {
    target: Vec<f64>,
    seen: std::sync::Mutex<Vec<Vec<f64>>>,
}

impl Objective for SeenSphere {
    fn dim(&self) -> usize {
        self.target.len()
    }
    fn evaluate(&self, x: &[f64]) -> f64 {
        self.seen.lock().unwrap().push(x.to_vec());
        x.iter().zip(&self.target).map(|(v, t)| (v - t) * (v - t)).sum()
    }
}

fn seen_sphere() -> SeenSphere {
    SeenSphere {
        target: vec![-0.5, 0.3, 0.7, 1.7],
        seen: std::sync::Mutex::new(Vec::new()),
    }
}

#[test]
fn a_bounded_search_sees_only_feasible_points_and_settles_on_the_bounds() {
    let obj = seen_sphere();
    let s = CmaesSettings {
        bounds: Some(Bounds::UNIT),
        threads: 2,
        ..settings(4, 12, 150)
    };
    let r = run(&obj, &[0.3; 4], &s, &[], None);
    let seen = obj.seen.lock().unwrap();
    assert_eq!(seen.len(), r.evaluations);
    for x in seen.iter() {
        assert!(x.iter().all(|v| (0.0..=1.0).contains(v)), "outside [0, 1]: {x:?}");
    }
    // The best in the box: the bounds where the target lies beyond them, the target inside.
    let want = [0.0, 0.3, 0.7, 1.0];
    for (v, w) in r.best_x.iter().zip(want) {
        assert!((v - w).abs() < 1e-3, "best {:?}, want {want:?}", r.best_x);
    }
    let floor: f64 = [0.5f64, 0.7].iter().map(|d| d * d).sum();
    assert!(
        r.best_fitness - floor < 1e-5,
        "best {} vs {floor}",
        r.best_fitness
    );
    // Everything reported is feasible, and the step size did not run away out of sight.
    for e in &r.elite {
        assert!(e.x.iter().all(|v| (0.0..=1.0).contains(v)), "elite {:?}", e.x);
    }
    assert!(r.final_mean.iter().all(|v| (0.0..=1.0).contains(v)));
    let last = r.generations.last().unwrap();
    assert!(last.sigma < 0.3, "sigma grew to {}", last.sigma);
}

#[test]
fn a_bounded_run_resumes_bitwise_and_differs_from_the_unbounded_one() {
    let s = CmaesSettings {
        bounds: Some(Bounds::UNIT),
        ..settings(6, 10, 12)
    };
    let path = tmp("bounded.jsonl");
    let mut w = JournalWriter::create(&path).unwrap();
    let whole = run(&seen_sphere(), &[0.3; 4], &s, &[], Some(&mut w));
    drop(w);
    let lines = read_journal(&path).unwrap().lines;
    let resumed = run(&seen_sphere(), &[0.3; 4], &s, &lines[..5], None);
    assert_eq!(resumed.replayed_generations, 5);
    assert_eq!(fingerprint(&resumed), fingerprint(&whole));
    // Any thread count gives the same bits.
    let three = run(
        &seen_sphere(),
        &[0.3; 4],
        &CmaesSettings {
            threads: 3,
            ..s.clone()
        },
        &[],
        None,
    );
    assert_eq!(fingerprint(&three), fingerprint(&whole));
    // The journal of the bounded run does not replay into an unbounded one: the start point
    // in the search space differs (0.3 is inside, but the samples fold differently).
    let unbounded = CmaesSettings { bounds: None, ..s };
    let free = run(&seen_sphere(), &[0.3; 4], &unbounded, &[], None);
    assert_ne!(fingerprint(&free), fingerprint(&whole));
    assert!(
        free.best_x.iter().any(|v| !(0.0..=1.0).contains(v)),
        "{:?}",
        free.best_x
    );
}

#[test]
fn a_start_outside_the_bounds_and_empty_bounds_are_refused() {
    let s = CmaesSettings {
        bounds: Some(Bounds::UNIT),
        ..settings(1, 6, 2)
    };
    let e = Optimizer::new(&seen_sphere(), &[0.5, 1.2, 0.0, 1.0])
        .settings(s.clone())
        .run()
        .unwrap_err();
    assert!(
        matches!(e, DriverError::StartOutsideBounds { index: 1, value, .. } if value == 1.2),
        "{e}"
    );
    assert!(e.to_string().contains("[0, 1]"), "{e}");
    for (lower, upper) in [(1.0, 0.0), (0.0, 0.0), (0.0, f64::INFINITY), (f64::NAN, 1.0)] {
        let bad = CmaesSettings {
            bounds: Some(Bounds { lower, upper }),
            ..s.clone()
        };
        let e = Optimizer::new(&seen_sphere(), &[0.5; 4])
            .settings(bad)
            .run()
            .unwrap_err();
        assert!(matches!(e, DriverError::InvalidSettings(_)), "{e}");
        assert!(e.to_string().contains("bounds"), "{e}");
    }
}
