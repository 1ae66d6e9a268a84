//! Knots shared between the two sides of a two-legged model: the map between the optimiser's
//! search vector and the muscles' knots.
//!
//! A model imported from OpenSim with both legs names its muscles `NAME_r` and `NAME_l`. With
//! [`JumpSettings::symmetric`](crate::rollout::JumpSettings::symmetric) (`jump optimize
//! --symmetric`) the search holds one knot vector per *control*: a pair `NAME_r` + `NAME_l`
//! (both present), or a muscle of its own (one without a partner: an `_r` without its `_l`, or
//! a name without either suffix). Both muscles of a pair then get the same knots, so the same
//! spline and bit for bit the same excitation.
//!
//! The controls are numbered in the order of their first muscle in the model, and the search
//! vector is laid out control-major (control `c`'s knots are `x[c * K..(c + 1) * K]`), as the
//! per-muscle vector is muscle-major. [`KnotSharing::expand`] turns a search vector into every
//! muscle's knots; [`KnotSharing::reduce`] goes back (refusing a pair whose two muscles were
//! given different knots). Without sharing ([`KnotSharing::per_muscle`]) both are the identity.
//!
//! ```
//! use jump_opt::symmetry::KnotSharing;
//! let names = ["soleus_r", "vasti_r", "soleus_l", "vasti_l", "trunk"];
//! let sharing = KnotSharing::symmetric(&names);
//! assert_eq!((sharing.n_controls(), sharing.pairs().count()), (3, 2));
//! // Two knots per control: soleus, vasti, trunk.
//! let x = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
//! let knots = sharing.expand(&x, 2).unwrap();
//! assert_eq!(knots, [0.1, 0.2, 0.3, 0.4, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
//! assert_eq!(sharing.reduce(&knots, 2).unwrap(), x);
//! ```

use thiserror::Error;

/// The suffix of a right-side muscle's name.
pub const RIGHT_SUFFIX: &str = "_r";
/// The suffix of a left-side muscle's name.
pub const LEFT_SUFFIX: &str = "_l";

/// Why a vector does not fit a [`KnotSharing`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SharingError {
    /// A search vector of the wrong length.
    #[error(
        "expected {expected} control parameters ({controls} knot vectors, each muscle pair \
         NAME_r/NAME_l sharing one, x {knots} knots), got {got}"
    )]
    SearchLength {
        /// `controls * knots`.
        expected: usize,
        /// The length given.
        got: usize,
        /// Knot vectors searched.
        controls: usize,
        /// Knots per muscle.
        knots: usize,
    },
    /// A per-muscle vector of the wrong length.
    #[error("expected {expected} knot values ({muscles} muscles x {knots} knots), got {got}")]
    MuscleLength {
        /// `muscles * knots`.
        expected: usize,
        /// The length given.
        got: usize,
        /// Muscles of the model.
        muscles: usize,
        /// Knots per muscle.
        knots: usize,
    },
    /// The two muscles of a pair were given different knots, which a shared search cannot
    /// represent.
    #[error(
        "muscle \"{left}\" has knot {knot} = {left_value} but \"{right}\" has {right_value}: with \
         symmetric knots (--symmetric) a pair's two muscles share every knot; give both the same \
         values (or one of them), or replay without --symmetric"
    )]
    PairDiffers {
        /// The pair's first muscle in the model.
        right: String,
        /// Its partner.
        left: String,
        /// The first knot that differs.
        knot: usize,
        /// The first muscle's value there.
        right_value: f64,
        /// The partner's.
        left_value: f64,
    },
}

/// How the search vector maps to the muscles: which control drives each muscle.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KnotSharing {
    /// The muscles' names, in model order.
    names: Vec<String>,
    /// For each muscle, the control whose knots it gets.
    control_of: Vec<usize>,
    /// For each control, its muscles in model order (one, or a pair).
    muscles_of: Vec<Vec<usize>>,
}

impl KnotSharing {
    /// [`KnotSharing::symmetric`] if `symmetric`, else [`KnotSharing::per_muscle`]: the
    /// sharing of a run's `symmetric` setting.
    ///
    /// ```
    /// use jump_opt::symmetry::KnotSharing;
    /// assert_eq!(KnotSharing::of(&["a_r", "a_l"], true).n_controls(), 1);
    /// assert_eq!(KnotSharing::of(&["a_r", "a_l"], false).n_controls(), 2);
    /// ```
    pub fn of<S: AsRef<str>>(names: &[S], symmetric: bool) -> KnotSharing {
        if symmetric {
            KnotSharing::symmetric(names)
        } else {
            KnotSharing::per_muscle(names)
        }
    }

    /// No sharing: one control per muscle, in model order (the search vector is the
    /// per-muscle vector).
    pub fn per_muscle<S: AsRef<str>>(names: &[S]) -> KnotSharing {
        KnotSharing {
            names: names.iter().map(|n| n.as_ref().to_string()).collect(),
            control_of: (0..names.len()).collect(),
            muscles_of: (0..names.len()).map(|m| vec![m]).collect(),
        }
    }

    /// Every pair `NAME_r` + `NAME_l` shares one control; every other muscle has its own. The
    /// controls are in the order of their first muscle in `names`.
    pub fn symmetric<S: AsRef<str>>(names: &[S]) -> KnotSharing {
        let names: Vec<String> = names.iter().map(|n| n.as_ref().to_string()).collect();
        let partner = |m: usize| -> Option<usize> {
            let name = &names[m];
            let other = if let Some(base) = name.strip_suffix(RIGHT_SUFFIX) {
                format!("{base}{LEFT_SUFFIX}")
            } else if let Some(base) = name.strip_suffix(LEFT_SUFFIX) {
                format!("{base}{RIGHT_SUFFIX}")
            } else {
                return None;
            };
            // A bare suffix ("_r") names no muscle of a side.
            if name.len() == RIGHT_SUFFIX.len() {
                return None;
            }
            names.iter().position(|n| *n == other)
        };
        let mut control_of = vec![usize::MAX; names.len()];
        let mut muscles_of: Vec<Vec<usize>> = Vec::new();
        for m in 0..names.len() {
            if control_of[m] != usize::MAX {
                continue;
            }
            let c = muscles_of.len();
            control_of[m] = c;
            let mut group = vec![m];
            if let Some(p) = partner(m).filter(|&p| p != m && control_of[p] == usize::MAX) {
                control_of[p] = c;
                group.push(p);
            }
            muscles_of.push(group);
        }
        KnotSharing {
            names,
            control_of,
            muscles_of,
        }
    }

    /// Number of knot vectors searched.
    pub fn n_controls(&self) -> usize {
        self.muscles_of.len()
    }

    /// Number of muscles.
    pub fn n_muscles(&self) -> usize {
        self.control_of.len()
    }

    /// The control that drives muscle `m`.
    pub fn control_of(&self, m: usize) -> usize {
        self.control_of[m]
    }

    /// The muscles control `c` drives, in model order.
    pub fn muscles_of(&self, c: usize) -> &[usize] {
        &self.muscles_of[c]
    }

    /// The pairs that share their knots, as `(first, second)` muscle indices in model order.
    pub fn pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.muscles_of.iter().filter_map(|g| match g.as_slice() {
            [a, b] => Some((*a, *b)),
            _ => None,
        })
    }

    /// Whether any two muscles share a control.
    pub fn shares(&self) -> bool {
        self.n_controls() < self.n_muscles()
    }

    /// The name of control `c`: its muscle's, or `NAME_r/NAME_l` for a pair.
    pub fn control_name(&self, c: usize) -> String {
        self.muscles_of[c]
            .iter()
            .map(|&m| self.names[m].as_str())
            .collect::<Vec<_>>()
            .join("/")
    }

    /// Every muscle's knots (muscle-major, `knots` each) from a search vector `x`
    /// (control-major): each muscle gets a copy of its control's knots.
    pub fn expand(&self, x: &[f64], knots: usize) -> Result<Vec<f64>, SharingError> {
        let expected = self.n_controls() * knots;
        if x.len() != expected {
            return Err(SharingError::SearchLength {
                expected,
                got: x.len(),
                controls: self.n_controls(),
                knots,
            });
        }
        let mut out = Vec::with_capacity(self.n_muscles() * knots);
        for &c in &self.control_of {
            out.extend_from_slice(&x[c * knots..(c + 1) * knots]);
        }
        Ok(out)
    }

    /// The search vector of every muscle's knots `per_muscle` (muscle-major): each control's
    /// knots are its first muscle's; a pair whose second muscle differs in any bit is refused
    /// ([`SharingError::PairDiffers`]).
    pub fn reduce(&self, per_muscle: &[f64], knots: usize) -> Result<Vec<f64>, SharingError> {
        let expected = self.n_muscles() * knots;
        if per_muscle.len() != expected {
            return Err(SharingError::MuscleLength {
                expected,
                got: per_muscle.len(),
                muscles: self.n_muscles(),
                knots,
            });
        }
        let row = |m: usize| &per_muscle[m * knots..(m + 1) * knots];
        let mut out = Vec::with_capacity(self.n_controls() * knots);
        for group in &self.muscles_of {
            let first = row(group[0]);
            for &other in &group[1..] {
                if let Some(k) = (0..knots).find(|&k| first[k].to_bits() != row(other)[k].to_bits()) {
                    return Err(SharingError::PairDiffers {
                        right: self.names[group[0]].clone(),
                        left: self.names[other].clone(),
                        knot: k,
                        right_value: first[k],
                        left_value: row(other)[k],
                    });
                }
            }
            out.extend_from_slice(first);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_r_without_its_l_is_a_muscle_of_its_own() {
        let s = KnotSharing::symmetric(&["a_r", "b_r", "a_l", "c_l", "_r", "_l", "d"]);
        // a_r/a_l pair; b_r, c_l, the bare suffixes and d stand alone.
        assert_eq!(s.n_controls(), 6);
        assert_eq!(s.pairs().collect::<Vec<_>>(), vec![(0, 2)]);
        assert_eq!(s.control_name(0), "a_r/a_l");
        assert_eq!(s.control_of(2), 0);
        assert_eq!(s.control_name(1), "b_r");
        assert!(s.shares());
    }

    #[test]
    fn a_left_first_pair_is_ordered_as_the_model() {
        let s = KnotSharing::symmetric(&["x_l", "y", "x_r"]);
        assert_eq!(s.pairs().collect::<Vec<_>>(), vec![(0, 2)]);
        assert_eq!(s.expand(&[1.0, 2.0], 1).unwrap(), vec![1.0, 2.0, 1.0]);
    }

    #[test]
    fn per_muscle_is_the_identity() {
        let s = KnotSharing::per_muscle(&["a_r", "a_l"]);
        assert!(!s.shares());
        let x = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(s.expand(&x, 2).unwrap(), x);
        assert_eq!(s.reduce(&x, 2).unwrap(), x);
    }

    #[test]
    fn reduce_refuses_a_pair_that_differs_and_lengths_that_do_not_fit() {
        let s = KnotSharing::symmetric(&["a_r", "a_l"]);
        let e = s.reduce(&[1.0, 2.0, 1.0, 2.5], 2).unwrap_err();
        assert!(
            matches!(&e, SharingError::PairDiffers { knot: 1, left, .. } if left == "a_l"),
            "{e}"
        );
        assert!(e.to_string().contains("\"a_l\" has knot 1 = 2.5"), "{e}");
        assert!(matches!(
            s.reduce(&[1.0], 2),
            Err(SharingError::MuscleLength { .. })
        ));
        assert!(matches!(
            s.expand(&[1.0; 4], 2),
            Err(SharingError::SearchLength { expected: 2, .. })
        ));
    }
}
