//! The step allocates nothing: after a warm-up, thousands of steps of the human model under a
//! time-varying excitation make no heap allocation (counted by a wrapping global allocator,
//! on this test's thread only), the projection's release of a pulling row among them.
//!
//! Only the Clarabel fallback allocates (it builds a solver per QP). The counted window must not
//! use it: if the excitations below ever make the fast path fail, the test says so instead of
//! reporting allocations.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use strand_sim::{step, Model, Workspace};

/// `System`, counting the allocations of threads that switched counting on.
struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: the thread-locals may be gone while a thread shuts down.
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        }
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations_in(f: impl FnOnce()) -> u64 {
    ALLOCATIONS.with(|n| n.set(0));
    COUNTING.with(|on| on.set(true));
    f();
    COUNTING.with(|on| on.set(false));
    ALLOCATIONS.with(|n| n.get())
}

/// Smooth excitations in [0, 1], a different frequency and phase per muscle.
fn excitation(t: f64, u: &mut [f64]) {
    for (i, ui) in u.iter_mut().enumerate() {
        let (f, ph) = (1.3 + 0.37 * i as f64, 0.9 * i as f64);
        *ui = 0.5 + 0.45 * (std::f64::consts::TAU * f * t + ph).sin();
    }
}

#[test]
fn human_steps_do_not_allocate() {
    let model = Model::from_json_str(include_str!("../../../models/human-calibrated.json"))
        .expect("models/human-calibrated.json");
    let released = steps_do_not_allocate(&model, excitation);
    // The window covers the projection's active-set step (20 releases when written).
    assert!(released > 0, "no projection released a row in the counted window");
}

/// A 16-segment fish lying on the ground: the sparse KKT factorisation (the default at its
/// size), whose buffers grow to the largest factor in the warm-up and are reused after it.
#[test]
fn sparse_kkt_steps_do_not_allocate() {
    let model = Model::from_json_str(include_str!("fixtures/fish_16s.json")).expect("fish_16s fixture");
    assert_eq!(
        Workspace::new(&model).kkt_method(),
        strand_sim::KktMethod::SparseLdl
    );
    // A steady 0.3 on every muscle (the benchmark's): the smooth excitations above drive this
    // generated chain's thin tail segments into the ground faster than the step resolves
    // (2.4 mm at 0.85 s, with either KKT method).
    let _ = steps_do_not_allocate(&model, |_, u| u.fill(0.3));
}

/// A thigh held fixed, its shank swinging on a translating knee under two strands with a
/// moving insertion and conditional via points (tests/fixtures/knee.json): the functions, the
/// extra Jacobian column and the nodes leaving and rejoining the path allocate nothing.
#[test]
fn moving_and_conditional_node_steps_do_not_allocate() {
    let text = include_str!("fixtures/knee.json").replacen(
        r#""position": [0, 0.589150945], "angle": -1.4 }"#,
        r#""position": [0, 0.589150945], "angle": -1.4, "fixed": true }"#,
        1,
    );
    let model = Model::from_json_str(&text).expect("knee fixture");
    let _ = steps_do_not_allocate(&model, excitation);
}

/// Warm up, then count the allocations of 2000 steps of `model` under `excitation`; returns
/// how many held inequality rows the projections of those steps released.
fn steps_do_not_allocate(model: &Model, excitation: impl Fn(f64, &mut [f64])) -> u64 {
    let mut state = model.initial_state();
    let mut ws = Workspace::new(model);
    let mut u = vec![0.0; model.muscles.len()];
    // Warm-up: the state's and the workspace's active-set vectors reach their capacity.
    for _ in 0..200 {
        excitation(state.time, &mut u);
        step(model, &mut state, &mut ws, &u).expect("warm-up step");
    }
    let before = ws.stats();
    let steps = 2000;
    let mut failure = None;
    let allocations = allocations_in(|| {
        for _ in 0..steps {
            excitation(state.time, &mut u);
            if let Err(e) = step(model, &mut state, &mut ws, &u) {
                failure = Some(e);
                break;
            }
        }
    });
    if let Some(e) = failure {
        panic!("a step failed in the counted window: {e}");
    }
    let after = ws.stats();
    assert_eq!(after.steps - before.steps, steps);
    assert_eq!(
        after.fallbacks,
        before.fallbacks,
        "the Clarabel fallback (which allocates) ran {} times in the counted window: choose \
         excitations the fast path solves, the count below would not be about the step",
        after.fallbacks - before.fallbacks
    );
    assert!(state.is_finite());
    assert_eq!(allocations, 0, "{allocations} heap allocations in {steps} steps");
    // The counter does see allocations.
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 64]))) >= 1);
    after.projection_releases - before.projection_releases
}

/// The human with every muscle on one of OpenSim's curve families (their MuJoCo shape fields
/// back at the defaults), pennated for De Groote's.
fn human_with(curves: strand_sim::curves::Curves, pennation: f64) -> Model {
    let mut spec: strand_sim::ModelSpec =
        serde_json::from_str(include_str!("../../../models/human-calibrated.json"))
            .expect("models/human-calibrated.json");
    let d = strand_sim::MuscleParams::default();
    for m in &mut spec.muscles {
        m.curves = curves.name().to_string();
        (m.fl_min, m.fl_max, m.fv_max, m.fp_max) = (d.fl_min, d.fl_max, d.fv_max, d.fp_max);
        m.pennation = pennation;
    }
    Model::from_spec(spec).expect("the human on other curves")
}

/// The Bezier curves (built once, in static storage) and the Newton solves allocate nothing
/// either.
#[test]
fn opensim_curve_steps_do_not_allocate() {
    use strand_sim::curves::Curves;
    steps_do_not_allocate(&human_with(Curves::Millard2012, 0.0), excitation);
    steps_do_not_allocate(&human_with(Curves::DeGroote2016, 0.2), excitation);
}
