//! Muscle excitation controls: natural cubic splines through uniformly spaced knots.
//!
//! Each muscle's excitation over a rollout of duration `T` is described by `K` knot values at
//! the uniformly spaced times `t_i = i * T / (K - 1)`, `i = 0..K`. A [`NaturalSpline`] passes
//! through every knot exactly, is twice continuously differentiable, and has zero second
//! derivative at both ends (the "natural" boundary condition). Special cases: `K == 2` is the
//! straight line through the two knots and `K == 1` is a constant.
//!
//! [`Controls`] holds one spline per muscle, built from a flat optimiser parameter vector laid
//! out muscle-major (muscle `i`'s knots are `params[i * K..(i + 1) * K]`), and writes the
//! excitations, clamped to `[0, 1]`, into a caller-provided buffer.
//!
//! All work (the tridiagonal solve for the second derivatives) happens at construction;
//! evaluation is a fixed sequence of floating-point operations without allocation, so the same
//! inputs always give bitwise-identical outputs.

use thiserror::Error;

/// Errors from building a [`NaturalSpline`] or [`Controls`]. Each names what is wrong.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlsError {
    /// A spline needs at least one knot.
    #[error("a spline needs at least one knot (got 0 knots)")]
    NoKnots,
    /// Controls need at least one muscle.
    #[error("controls need at least one muscle (got 0 muscles)")]
    NoMuscles,
    /// The duration `T` must be finite and strictly positive.
    #[error("the control duration must be finite and > 0 s (got {0})")]
    BadDuration(f64),
    /// `n_muscles * knots` does not fit in `usize`.
    #[error("{n_muscles} muscles x {knots} knots overflows the parameter count")]
    TooManyParameters {
        /// Requested number of muscles.
        n_muscles: usize,
        /// Requested number of knots per muscle.
        knots: usize,
    },
    /// The parameter vector has the wrong length.
    #[error("expected {expected} control parameters ({n_muscles} muscles x {knots} knots), got {got}")]
    WrongLength {
        /// `n_muscles * knots`.
        expected: usize,
        /// Length of the vector supplied.
        got: usize,
        /// Number of muscles requested.
        n_muscles: usize,
        /// Number of knots per muscle requested.
        knots: usize,
    },
    /// A search vector that does not fit the knots shared between a model's sides
    /// ([`crate::symmetry`]): its length.
    #[error(transparent)]
    Sharing(#[from] crate::symmetry::SharingError),
    /// A knot value of a single spline is NaN or infinite.
    #[error("knot {knot} is not finite ({value})")]
    NonFiniteKnot {
        /// Knot index.
        knot: usize,
        /// The offending value.
        value: f64,
    },
    /// A control parameter is NaN or infinite.
    #[error("control parameter {index} (muscle {muscle}, knot {knot}) is not finite ({value})")]
    NonFinite {
        /// Index into the flat parameter vector.
        index: usize,
        /// Muscle the parameter belongs to.
        muscle: usize,
        /// Knot index within that muscle.
        knot: usize,
        /// The offending value.
        value: f64,
    },
}

/// A natural cubic spline through `K` knots uniformly spaced over `[0, T]`.
///
/// Evaluation clamps the time to `[0, T]` (a NaN time is treated as 0), so the spline is held
/// constant outside its interval.
#[derive(Debug, Clone, PartialEq)]
pub struct NaturalSpline {
    /// Knot values `y_i`.
    values: Vec<f64>,
    /// Second derivatives `M_i` at the knots (`M_0 = M_{K-1} = 0`).
    second: Vec<f64>,
    /// Duration `T`.
    duration: f64,
    /// Knot spacing `h = T / (K - 1)` (equal to `T` when `K == 1`).
    h: f64,
}

impl NaturalSpline {
    /// Builds the spline through `values` (the knot values at `t_i = i * T / (K - 1)`) over
    /// `[0, duration]`.
    ///
    /// Errors if there are no knots, a knot value is not finite, or the duration is not finite
    /// and positive.
    pub fn new(values: &[f64], duration: f64) -> Result<Self, ControlsError> {
        if values.is_empty() {
            return Err(ControlsError::NoKnots);
        }
        if !(duration.is_finite() && duration > 0.0) {
            return Err(ControlsError::BadDuration(duration));
        }
        if let Some((knot, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ControlsError::NonFiniteKnot { knot, value });
        }
        let k = values.len();
        let h = if k > 1 {
            duration / (k - 1) as f64
        } else {
            duration
        };
        let second = natural_second_derivatives(values, h);
        Ok(Self {
            values: values.to_vec(),
            second,
            duration,
            h,
        })
    }

    /// Number of knots `K`.
    pub fn knots(&self) -> usize {
        self.values.len()
    }

    /// Duration `T`.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The knot values.
    pub fn knot_values(&self) -> &[f64] {
        &self.values
    }

    /// The second derivatives at the knots (first and last are exactly zero).
    pub fn knot_second_derivatives(&self) -> &[f64] {
        &self.second
    }

    /// Time of knot `i` (`i * T / (K - 1)`); `None` if `i >= K`.
    pub fn knot_time(&self, i: usize) -> Option<f64> {
        if i >= self.values.len() {
            None
        } else if i + 1 == self.values.len() {
            Some(self.duration)
        } else {
            Some(i as f64 * self.h)
        }
    }

    /// Number of cubic segments (`K - 1`, or 0 for a constant spline).
    pub fn segments(&self) -> usize {
        self.values.len().saturating_sub(1)
    }

    /// Locates the segment containing the clamped time `t` and the local coordinate
    /// `s in [0, 1]` within it.
    #[inline]
    fn locate(&self, t: f64) -> (usize, f64) {
        let k = self.values.len();
        if k < 2 {
            return (0, 0.0);
        }
        let t = if t.is_nan() {
            0.0
        } else {
            t.clamp(0.0, self.duration)
        };
        let u = t / self.h;
        let last = k - 2;
        // `u` is finite and in [0, K-1] (up to rounding), so the cast is well defined.
        let i = (u.floor() as usize).min(last);
        let s = (u - i as f64).clamp(0.0, 1.0);
        (i, s)
    }

    /// Value, first and second derivative of segment `i`'s cubic at local coordinate `s`
    /// (not clamped, so the piece can be extrapolated).
    #[inline]
    fn piece(&self, i: usize, s: f64) -> [f64; 3] {
        let y0 = self.values[i];
        let y1 = self.values[i + 1];
        let m0 = self.second[i];
        let m1 = self.second[i + 1];
        let h = self.h;
        let r = 1.0 - s;
        let h2_6 = h * h / 6.0;
        // Written so that s = 0 gives exactly y0 and s = 1 exactly y1.
        let value = y0 * r + y1 * s + h2_6 * (m0 * (r * r * r - r) + m1 * (s * s * s - s));
        let d1 = (y1 - y0) / h + h / 6.0 * (m0 * (1.0 - 3.0 * r * r) + m1 * (3.0 * s * s - 1.0));
        let d2 = m0 * r + m1 * s;
        [value, d1, d2]
    }

    /// The spline's value at `t` (clamped to `[0, T]`).
    #[inline]
    pub fn eval(&self, t: f64) -> f64 {
        if self.values.len() < 2 {
            return self.values[0];
        }
        let (i, s) = self.locate(t);
        self.piece(i, s)[0]
    }

    /// The spline's value at `t` (clamped to `[0, T]`), then clamped to `[0, 1]`.
    #[inline]
    pub fn eval_clamped01(&self, t: f64) -> f64 {
        self.eval(t).clamp(0.0, 1.0)
    }

    /// First derivative at `t` (clamped to `[0, T]`; one-sided at the ends).
    pub fn derivative(&self, t: f64) -> f64 {
        if self.values.len() < 2 {
            return 0.0;
        }
        let (i, s) = self.locate(t);
        self.piece(i, s)[1]
    }

    /// Second derivative at `t` (clamped to `[0, T]`). It is piecewise linear in `t` and
    /// exactly zero at `t = 0` and `t = T`.
    pub fn second_derivative(&self, t: f64) -> f64 {
        if self.values.len() < 2 {
            return 0.0;
        }
        let (i, s) = self.locate(t);
        self.piece(i, s)[2]
    }

    /// `[value, first derivative, second derivative]` of the cubic of segment `segment`
    /// (between knots `segment` and `segment + 1`) at time `t`, without clamping `t` to the
    /// segment (the cubic is extrapolated). Lets one compare the two pieces meeting at a knot.
    /// `None` if the segment does not exist.
    pub fn segment_derivatives(&self, segment: usize, t: f64) -> Option<[f64; 3]> {
        if segment + 1 >= self.values.len() {
            return None;
        }
        let s = (t - segment as f64 * self.h) / self.h;
        Some(self.piece(segment, s))
    }
}

/// Second derivatives of the natural cubic spline through `y` with uniform spacing `h`:
/// `M_0 = M_{K-1} = 0` and, for the interior knots,
/// `M_{i-1} + 4 M_i + M_{i+1} = 6 / h^2 (y_{i-1} - 2 y_i + y_{i+1})`,
/// solved with the Thomas algorithm in a fixed order.
fn natural_second_derivatives(y: &[f64], h: f64) -> Vec<f64> {
    let k = y.len();
    let mut m = vec![0.0; k];
    if k < 3 {
        return m;
    }
    let n = k - 2;
    let scale = 6.0 / (h * h);
    // Forward sweep: c' (super-diagonal after elimination) and d' (right-hand side).
    let mut c_prime = vec![0.0; n];
    let mut d_prime = vec![0.0; n];
    for j in 0..n {
        let i = j + 1;
        let rhs = scale * (y[i - 1] - 2.0 * y[i] + y[i + 1]);
        if j == 0 {
            c_prime[0] = 1.0 / 4.0;
            d_prime[0] = rhs / 4.0;
        } else {
            let denom = 4.0 - c_prime[j - 1];
            c_prime[j] = 1.0 / denom;
            d_prime[j] = (rhs - d_prime[j - 1]) / denom;
        }
    }
    // Back substitution.
    m[n] = d_prime[n - 1];
    for j in (0..n - 1).rev() {
        m[j + 1] = d_prime[j] - c_prime[j] * m[j + 2];
    }
    m
}

/// Per-muscle excitation controls: one [`NaturalSpline`] per muscle, sharing `K` and `T`.
#[derive(Debug, Clone, PartialEq)]
pub struct Controls {
    splines: Vec<NaturalSpline>,
    knots: usize,
    duration: f64,
}

impl Controls {
    /// Builds the controls from a flat parameter vector laid out muscle-major: muscle `i`'s
    /// knot values are `params[i * knots..(i + 1) * knots]`.
    ///
    /// Errors (naming the problem) if `n_muscles == 0`, `knots == 0`, the duration is not finite
    /// and positive, `params.len() != n_muscles * knots`, or any parameter is not finite.
    pub fn from_params(
        params: &[f64],
        n_muscles: usize,
        knots: usize,
        duration: f64,
    ) -> Result<Self, ControlsError> {
        if knots == 0 {
            return Err(ControlsError::NoKnots);
        }
        if n_muscles == 0 {
            return Err(ControlsError::NoMuscles);
        }
        if !(duration.is_finite() && duration > 0.0) {
            return Err(ControlsError::BadDuration(duration));
        }
        let expected = n_muscles
            .checked_mul(knots)
            .ok_or(ControlsError::TooManyParameters { n_muscles, knots })?;
        if params.len() != expected {
            return Err(ControlsError::WrongLength {
                expected,
                got: params.len(),
                n_muscles,
                knots,
            });
        }
        if let Some((index, &value)) = params.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ControlsError::NonFinite {
                index,
                muscle: index / knots,
                knot: index % knots,
                value,
            });
        }
        let splines = params
            .chunks_exact(knots)
            .map(|chunk| NaturalSpline::new(chunk, duration))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            splines,
            knots,
            duration,
        })
    }

    /// Number of muscles.
    pub fn n_muscles(&self) -> usize {
        self.splines.len()
    }

    /// Knots per muscle `K`.
    pub fn knots(&self) -> usize {
        self.knots
    }

    /// Duration `T`.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The per-muscle splines, in muscle order.
    pub fn splines(&self) -> &[NaturalSpline] {
        &self.splines
    }

    /// Writes every muscle's excitation at time `t`, clamped to `[0, 1]`, into `out`
    /// (`out[i]` for muscle `i`). Does not allocate. If `out` is shorter than
    /// [`n_muscles`](Self::n_muscles) only its length is filled; extra entries are untouched.
    #[inline]
    pub fn excitations_into(&self, t: f64, out: &mut [f64]) {
        for (o, s) in out.iter_mut().zip(&self.splines) {
            *o = s.eval_clamped01(t);
        }
    }

    /// Like [`excitations_into`](Self::excitations_into), returning a new vector.
    pub fn excitations(&self, t: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.splines.len()];
        self.excitations_into(t, &mut out);
        out
    }
}
