//! Stage 8, events: final q and the solve's active rows => contact bookkeeping. The friction
//! joint holds its point while that point bears on the ground (its ground row is active in the
//! step's solve, or it lies within [`IMPACT_GAP_MIN`] of the ground) and releases in the step
//! the point stops bearing; while the friction point is off the ground and a contact corner of
//! the friction body bears, the joint holds that corner instead (so the body never slides on a
//! frictionless corner). The friction body rising above `liftoff_height` is a takeoff, coming
//! back within it a touchdown (the "second collision").

use crate::geometry::body_point_sc;
use crate::model::Model;
use crate::state::{ContactState, State};

/// A point the friction joint can hold (`ContactState::pin_point`) and its x, m.
type Hold = (Option<usize>, f64);

/// Which of the friction body's points bear on the ground: any point within
/// [`IMPACT_GAP_MIN`] of it, and after a step also any point whose ground row is in the
/// solve's active set (indices into the inequality rows).
enum Bearing<'a> {
    /// After a step, with the solve's active rows.
    Solved(&'a [u32]),
    /// A fresh state, before any solve.
    Initial,
}

impl Bearing<'_> {
    /// Does the point of ground row `row`, at height `y`, bear on the ground?
    fn bears(&self, row: usize, y: f64) -> bool {
        y <= IMPACT_GAP_MIN
            || match self {
                Bearing::Initial => false,
                Bearing::Solved(active) => active.contains(&(row as u32)),
            }
    }
}

/// The friction body's lowest corner height, and the point the friction joint should hold
/// now: the pinned point if it still bears on the ground, else the friction point if it does,
/// else the lowest contact corner of the friction body that does.
fn foot(
    model: &Model,
    q: &[f64],
    rot: Option<&[(f64, f64)]>,
    pinned: Option<Option<usize>>,
    bearing: Bearing,
) -> Option<(f64, Option<Hold>)> {
    let g = model.rigid_ground()?;
    let base = model.layout.ground_row_base;
    let bears = |which: Option<usize>, y: f64| bearing.bears(base + which.map_or(0, |i| 1 + i), y);
    let sc = rot.map_or_else(|| q[3 * g.body + 2].sin_cos(), |r| r[g.body]);
    let at = |which: Option<usize>| body_point_sc(q, sc, g.body, g.pinned_point(which)).0;
    let p = at(None);
    let mut lowest = p[1];
    let mut corner: Option<(usize, [f64; 2])> = None;
    for (i, &(b, c)) in g.contacts.iter().enumerate() {
        if b == g.body {
            let pc = body_point_sc(q, sc, b, c).0;
            lowest = lowest.min(pc[1]);
            if bears(Some(i), pc[1]) && corner.is_none_or(|(_, best)| pc[1] < best[1]) {
                corner = Some((i, pc));
            }
        }
    }
    let hold = match pinned {
        Some(which) if bears(which, at(which)[1]) => Some((which, at(which)[0])),
        _ if bears(None, p[1]) => Some((None, p[0])),
        _ => corner.map(|(i, pc)| (Some(i), pc[0])),
    };
    Some((lowest, hold))
}

/// The corner a more friction body `body` (`Ground::more`) is pinned at: the pinned one
/// (`pinned`, an index into `Ground::contacts`) while it bears, else its lowest bearing corner,
/// with its x; none while no corner of the body bears.
fn more_hold(
    model: &Model,
    q: &[f64],
    rot: Option<&[(f64, f64)]>,
    body: usize,
    pinned: Option<usize>,
    bearing: &Bearing,
) -> Option<(usize, f64)> {
    let g = model.rigid_ground()?;
    let base = model.layout.ground_row_base;
    let sc = rot.map_or_else(|| q[3 * body + 2].sin_cos(), |r| r[body]);
    let bears = |i: usize, y: f64| bearing.bears(base + 1 + i, y);
    if let Some(i) = pinned {
        let p = body_point_sc(q, sc, body, g.contacts[i].1).0;
        if bears(i, p[1]) {
            return Some((i, f64::NAN));
        }
    }
    let mut best: Option<(usize, [f64; 2])> = None;
    for (i, &(b, c)) in g.contacts.iter().enumerate() {
        if b == body {
            let p = body_point_sc(q, sc, b, c).0;
            if bears(i, p[1]) && best.is_none_or(|(_, bp)| p[1] < bp[1]) {
                best = Some((i, p));
            }
        }
    }
    best.map(|(i, p)| (i, p[0]))
}

/// Set the more friction bodies' pins (`ContactState::more_pins`): a pin that still bears
/// keeps its anchor, a new one is pinned where its corner is.
fn update_more_pins(
    model: &Model,
    q: &[f64],
    rot: Option<&[(f64, f64)]>,
    bearing: Bearing,
    contact: &mut ContactState,
) {
    let Some(g) = model.rigid_ground() else { return };
    if contact.more_pins.len() != g.more.len() {
        contact.more_pins = vec![None; g.more.len()];
    }
    for (pin, &body) in contact.more_pins.iter_mut().zip(&g.more) {
        *pin = match more_hold(model, q, rot, body, pin.map(|p| p.0), &bearing) {
            Some((i, x)) if x.is_nan() => pin.map(|(_, x0)| (i, x0)),
            Some((i, x)) => Some((i, x)),
            None => None,
        };
    }
}

/// On a compliant ground: the lowest point of the friction body's spheres, m (below 0: the
/// foot sinks into the ground and bears on it; the loader requires one such sphere). `None`
/// on a rigid ground or without one.
fn sphere_foot(model: &Model, q: &[f64], rot: Option<&[(f64, f64)]>) -> Option<f64> {
    let g = model.ground.as_ref()?;
    let c = g.compliant.as_ref()?;
    let lowest = c
        .spheres
        .iter()
        .filter(|s| s.0 == g.body)
        .map(|&(b, centre, r)| {
            let sc = rot.map_or_else(|| q[3 * b + 2].sin_cos(), |r| r[b]);
            body_point_sc(q, sc, b, centre).0[1] - r
        })
        .fold(f64::INFINITY, f64::min);
    Some(lowest)
}

/// Contact state for a fresh initial state.
pub(crate) fn initialize_contact(model: &Model, state: &mut State) {
    state.contact = ContactState::default();
    if let Some(lowest) = sphere_foot(model, &state.q, None) {
        state.contact.on_ground = lowest <= model.solver.liftoff_height;
        return;
    }
    update_more_pins(model, &state.q, None, Bearing::Initial, &mut state.contact);
    if let Some((lowest, hold)) = foot(model, &state.q, None, None, Bearing::Initial) {
        if let Some((which, x)) = hold {
            state.contact.pin_point = which;
            state.contact.pin_x = Some(x);
        }
        state.contact.on_ground = lowest <= model.solver.liftoff_height;
    }
}

/// Update pin and events after a step to time `time`, with configuration `q` (its body
/// rotations `rot`) and the active inequality rows of the step's solve.
pub(crate) fn update_contact(
    model: &Model,
    q: &[f64],
    rot: &[(f64, f64)],
    active: &[u32],
    time: f64,
    contact: &mut ContactState,
) {
    if let Some(lowest) = sphere_foot(model, q, Some(rot)) {
        // A compliant ground: the foot is on it while a sphere touches it within the takeoff
        // height, as on the rigid ground (no pins).
        count_events(contact, lowest <= model.solver.liftoff_height, time);
        return;
    }
    let pinned = contact.pin_x.map(|_| contact.pin_point);
    let Some((lowest, hold)) = foot(model, q, Some(rot), pinned, Bearing::Solved(active)) else {
        return;
    };
    if !contact.more_pins.is_empty() || model.rigid_ground().is_some_and(|g| !g.more.is_empty()) {
        update_more_pins(model, q, Some(rot), Bearing::Solved(active), contact);
    }
    match hold {
        // The same point stays pinned at its anchor; a new one is pinned where it is.
        Some((which, _)) if pinned == Some(which) => {}
        Some((which, x)) => {
            contact.pin_point = which;
            contact.pin_x = Some(x);
        }
        None => {
            contact.pin_point = None;
            contact.pin_x = None;
        }
    }
    count_events(contact, lowest <= model.solver.liftoff_height, time);
}

/// The takeoff or touchdown at `time` when the foot's contact goes to `on`.
fn count_events(contact: &mut ContactState, on: bool, time: f64) {
    if contact.on_ground && !on {
        contact.takeoffs += 1;
        contact.first_takeoff_time.get_or_insert(time);
        contact.last_takeoff_time = Some(time);
    } else if !contact.on_ground && on {
        contact.touchdowns += 1;
        contact.last_touchdown_time = Some(time);
    }
    contact.on_ground = on;
}

/// A contact point must be this far above the ground (m) for its approach to split a step: a
/// point resting on the ground (within the post-stabilisation's 1e-10 m and the O(h^2 w^2 r)
/// of a rotating body) never does.
pub(crate) const IMPACT_GAP_MIN: f64 = 1e-6;

/// Sub-steps shorter than this fraction of the step are not split off.
const SPLIT_FRACTION_MIN: f64 = 1e-3;

/// A joint angle must be this far inside its limit (rad) for its approach to split a step: a
/// joint resting at its limit (within the post-stabilisation's 1e-10 rad) never does.
pub(crate) const LIMIT_GAP_MIN: f64 = 1e-6;

/// The moment within the coming step of length `h` at which a contact point now above the
/// ground reaches it, or a joint angle now inside its limits reaches one, moving with the
/// present velocities (the earliest over the friction point, every contact corner and every
/// limited joint), if it falls inside the step; `rot` holds the bodies' rotations at the
/// state's configuration.
///
/// Without the split, a velocity row `d_dot >= -d / h` lands the point exactly at the step's
/// end but spreads the impact over the step: the rest of the body moves with a velocity
/// between the pre- and post-impact ones for the whole step, an error of h times the velocity
/// jump, and the pin engages where the point is at the step's end, not where it landed. Both
/// made an optimised ostrich's jump height move by centimetres between time steps. A joint
/// limit's row `(theta_c - theta_p)_dot >= -(angle - lo) / h` spreads its impact the same way.
pub(crate) fn time_of_impact(model: &Model, state: &State, rot: &[(f64, f64)], h: f64) -> Option<f64> {
    let (q, v) = (&state.q, &state.v);
    let mut earliest = f64::INFINITY;
    // A gap closing at `rate` (> 0) that closes within the step.
    let mut closes = |gap: f64, rate: f64, gap_min: f64| {
        if gap > gap_min && rate > 0.0 && gap < rate * h {
            earliest = earliest.min(gap / rate);
        }
    };
    if let Some(g) = model.rigid_ground() {
        let mut check = |b: usize, r: [f64; 2]| {
            let (p, d) = body_point_sc(q, rot[b], b, r);
            let vy = v[3 * b + 1] + v[3 * b + 2] * d[0];
            closes(p[1], -vy, IMPACT_GAP_MIN);
        };
        check(g.body, g.point);
        for &(b, c) in &g.contacts {
            check(b, c);
        }
    }
    for j in &model.joints {
        if let Some([lo, hi]) = j.limits {
            let (c, p) = (3 * j.child + 2, 3 * j.parent + 2);
            let (ang, rate) = (q[c] - q[p], v[c] - v[p]);
            closes(ang - lo, -rate, LIMIT_GAP_MIN);
            closes(hi - ang, rate, LIMIT_GAP_MIN);
        }
    }
    (earliest > SPLIT_FRACTION_MIN * h && earliest < (1.0 - SPLIT_FRACTION_MIN) * h).then_some(earliest)
}
