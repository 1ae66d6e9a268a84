//! Model => its initial state (the file's pose and velocities, contact state from the pose,
//! compliant fibres at equilibrium) and what in a valid model is probably a mistake
//! ([`Model::warnings`], judged from the relaxed initial state). It sits above the stages it
//! borrows (`step::events` for the contact state, `observe` for lengths and tensions); the
//! loader checks the initial state as its last build step.

use crate::model::{Model, ModelWarning, Node, PASSIVE_WARNING_MULTIPLE};
use crate::spec::NodeKind;
use crate::state::{ContactState, State};

impl Model {
    /// What in this valid model is probably a mistake, in file order:
    ///
    /// - a muscle whose relaxed fibre carries more than [`PASSIVE_WARNING_MULTIPLE`] times its
    ///   `max_force` in the initial pose (its path is much longer than `slack_length +
    ///   optimal_length`): it pulls hard with no excitation at all; the warning gives the slack
    ///   length that would put the relaxed fibre at its optimal length;
    /// - a muscle whose nodes all lie on one body: it spans no joint and cannot move anything.
    pub fn warnings(&self) -> Vec<ModelWarning> {
        let mut out = Vec::new();
        let mut relaxed = self.initial_state();
        relaxed.activation.iter_mut().for_each(|a| *a = 0.0);
        self.equilibrate_fibres(&mut relaxed);
        let mut ws = crate::Workspace::new(self);
        let segments = crate::observe::segments(self, &relaxed, &mut ws);
        for (i, m) in self.muscles.iter().enumerate() {
            let loc = format!("muscles[{i}] \"{}\"", crate::error::one_line(&m.name));
            let passive = segments
                .iter()
                .filter(|s| s.muscle == i)
                .map(|s| s.tension)
                .fold(0.0, f64::max);
            let p = &m.params;
            if passive > PASSIVE_WARNING_MULTIPLE * p.max_force {
                let path = crate::observe::muscle_length(self, &relaxed, i);
                out.push(ModelWarning {
                    location: loc.clone(),
                    problem: format!(
                        "relaxed, it already pulls with {passive:.0} N of passive force in the initial \
                         pose ({:.1} x max_force {}): its path is {path:.3} m but slack_length + \
                         optimal_length is {:.3} m, so the fibre starts at {:.1} x its optimal length",
                        passive / p.max_force,
                        p.max_force,
                        p.slack_length + p.optimal_length,
                        (path - p.slack_length) / p.optimal_length
                    ),
                    fix: format!(
                        "a slack_length of {:.3} m would put the relaxed fibre at its optimal length \
                         (or lengthen optimal_length, or reroute the nodes)",
                        (path - p.optimal_length).max(0.0)
                    ),
                });
            }
            let on_body = |n: &Node| (n.kind != NodeKind::Free).then_some(n.body);
            let bodies: Vec<usize> = m.nodes.iter().filter_map(on_body).collect();
            if bodies.len() == m.nodes.len() && bodies.iter().all(|&b| b == bodies[0]) {
                out.push(ModelWarning {
                    location: format!("{loc}.nodes"),
                    problem: format!(
                        "every node lies on body \"{}\": the muscle spans no joint and cannot move anything",
                        self.bodies[bodies[0]].name
                    ),
                    fix: "attach the origin and the insertion to different bodies".into(),
                });
            }
        }
        out
    }

    /// The initial state: the file's pose and velocities, initial activations, contact state
    /// derived from the pose.
    pub fn initial_state(&self) -> State {
        let mut state = State {
            time: 0.0,
            steps: 0,
            q: self.q0.clone(),
            v: self.v0.clone(),
            activation: self.muscles.iter().map(|m| m.initial_activation).collect(),
            fibre_length: vec![0.0; self.muscles.len()],
            // At rest the momentum is zero whatever the mass matrix (a moving start gets
            // M(q0) v0 from its first step).
            momentum: if self.v0.iter().all(|&x| x == 0.0) {
                crate::state::Momentum {
                    p: vec![0.0; self.n_dof],
                    v: self.v0.clone(),
                }
            } else {
                Default::default()
            },
            contact: ContactState::default(),
            active_rows: Vec::new(),
        };
        crate::step::events::initialize_contact(self, &mut state);
        self.equilibrate_fibres(&mut state);
        state
    }

    /// Set every compliant-tendon fibre of `state` to its static equilibrium (fibre at rest,
    /// fibre force equal to tendon force) at the state's pose and activations. Rigid-tendon
    /// muscles keep 0. `initial_state` calls this; call it after posing a state by hand.
    pub fn equilibrate_fibres(&self, state: &mut State) {
        state.fibre_length.resize(self.muscles.len(), 0.0);
        for (i, m) in self.muscles.iter().enumerate() {
            state.fibre_length[i] = if m.params.compliant_tendon() {
                let l = crate::observe::muscle_length(self, state, i);
                m.params.equilibrium_fibre_length(l, state.activation[i])
            } else {
                0.0
            };
        }
    }
}
