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
        for (a, m) in relaxed.activation.iter_mut().zip(&self.muscles) {
            *a = m.params.floor_activation(0.0);
        }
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

    /// On a compliant ground ([`crate::model::Ground::compliant`]): the static load its
    /// spheres carry, N, with the model in `state`'s configuration moved up by `dy` m (the
    /// Hertz force of each sphere's depth, at rest). `None` on a rigid ground or without one.
    ///
    /// ```
    /// use strand_sim::Model;
    /// let json = r#"{ "name": "puck",
    ///   "bodies": [ { "name": "puck", "mass": 10.0, "inertia": 0.1, "size": [0.2, 0.08], "position": [0, 0.04] } ],
    ///   "ground": { "friction_body": "puck", "friction_point": [0, -0.04], "hunt_crossley": {
    ///     "stiffness": 2e6, "dissipation": 1.0, "static_friction": 0.9, "dynamic_friction": 0.8,
    ///     "viscous_friction": 0.6, "transition_velocity": 0.1,
    ///     "spheres": [ { "name": "ball", "body": "puck", "centre": [0, 0], "radius": 0.04 } ] } } }"#;
    /// let model = Model::from_json_str(json).unwrap();
    /// let s = model.initial_state();
    /// assert_eq!(model.compliant_ground_load(&s, 0.0), Some(0.0)); // touching, not sunk
    /// assert!((model.compliant_ground_load(&s, -0.01).unwrap() - 188.6).abs() < 0.5);
    /// ```
    pub fn compliant_ground_load(&self, state: &State, dy: f64) -> Option<f64> {
        let c = self.ground.as_ref()?.compliant.as_ref()?;
        let load = c
            .spheres
            .iter()
            .map(|&(b, centre, r)| {
                let p = crate::geometry::pose_point(state.body_pose(b), centre);
                c.hertz(r - (p[1] + dy), r)
            })
            .sum();
        Some(load)
    }

    /// Move the model in `state` up by `dy` m (every body but the fixed ones, and the free
    /// strand nodes) and derive its contact state again; velocities and activations stay. (A
    /// joint to a fixed body would open: callers move only models without fixed bodies.)
    ///
    /// ```
    /// let model = strand_sim::Model::from_json_str(r#"{ "name": "ball", "bodies": [
    ///     { "name": "box", "mass": 1.0, "inertia": 0.01, "size": [0.1, 0.1], "position": [0, 1] } ] }"#).unwrap();
    /// let mut s = model.initial_state();
    /// model.translate_vertically(&mut s, -0.25);
    /// assert_eq!(s.q[1], 0.75);
    /// ```
    pub fn translate_vertically(&self, state: &mut State, dy: f64) {
        for (b, body) in self.bodies.iter().enumerate() {
            if body.fixed.is_none() {
                state.q[3 * b + 1] += dy;
            }
        }
        for m in &self.muscles {
            for n in &m.nodes {
                if let (NodeKind::Free, Some(c)) = (n.kind, n.dof) {
                    state.q[c + 1] += dy;
                }
            }
        }
        crate::step::events::initialize_contact(self, state);
    }

    /// The initial state: the file's pose and velocities, initial activations, contact state
    /// derived from the pose.
    pub fn initial_state(&self) -> State {
        let mut state = State {
            time: 0.0,
            steps: 0,
            q: self.q0.clone(),
            v: self.v0.clone(),
            activation: self
                .muscles
                .iter()
                .map(|m| m.params.floor_activation(m.initial_activation))
                .collect(),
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
