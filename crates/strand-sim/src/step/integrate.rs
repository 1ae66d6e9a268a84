//! Stage 6, integrate: q, v_new => q_new = q + h v_new (symplectic Euler / leapfrog).

use crate::error::StepError;
use crate::state::State;
use crate::workspace::Workspace;

/// Largest speed (m/s, rad/s or material m/s) a state may reach before it counts as diverged.
pub const MAX_SPEED: f64 = 1.0e4;

/// Position update with a divergence check.
pub(crate) fn advance(state: &State, h: f64, ws: &mut Workspace) -> Result<(), StepError> {
    for i in 0..ws.n {
        let v = ws.v_new[i];
        if !v.is_finite() || v.abs() > MAX_SPEED {
            return Err(StepError::Diverged {
                time: state.time,
                what: format!("velocity component {i} reached {v}"),
            });
        }
        ws.q_new[i] = state.q[i] + h * v;
    }
    if let Some(i) = ws.fibre_new.iter().position(|l| !l.is_finite()) {
        return Err(StepError::Diverged {
            time: state.time,
            what: format!("the fibre length of muscle {i} became {}", ws.fibre_new[i]),
        });
    }
    Ok(())
}
