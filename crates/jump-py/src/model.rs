//! `jump.Model` and `jump.Simulation`: a model loaded as the CLI loads it, and one rollout of
//! it recorded as jump-report's [`Trajectory`] (what `jump simulate` writes), as numpy arrays.

use crate::convert::{floats, knots, rows, to_python, warn};
use crate::errors::{of, raise, Kind};
use jump_opt::rollout::{JumpProblem, Objective};
use jump_report::builtin::{LoadOptions, LoadedModel, BUILTIN};
use jump_report::run_folder::make_problem;
use jump_report::settings::SettingsRequest;
use jump_report::{ResultJson, RunSettings, Trajectory};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// A model: bodies, joints, muscles and measurement points (`jump.Model`). Immutable; load one
/// with `Model.builtin(name)` or `Model.load(path)`.
#[pyclass(module = "jump", frozen)]
pub struct Model {
    /// The model.
    pub model: Arc<strand_sim::Model>,
    /// `builtin:<name>` or the file it was read from (run.json's `model_source`).
    pub source: String,
}

impl Model {
    /// A loaded model, its notes and warnings shown as Python warnings.
    pub fn of_loaded(py: Python<'_>, loaded: LoadedModel) -> PyResult<Model> {
        for n in &loaded.notes {
            warn(py, &format!("note: {n}"))?;
        }
        for w in &loaded.warnings {
            warn(py, w)?;
        }
        Ok(Model {
            model: Arc::new(loaded.model),
            source: loaded.source,
        })
    }
}

/// A controls name (`"spline"`, `"piecewise-constant:2"`) as the kind, or a `ValueError`.
pub fn controls(name: Option<&str>) -> PyResult<Option<jump_opt::controls::ControlKind>> {
    name.map(|n| {
        n.parse().map_err(|e: jump_opt::controls::ControlKindError| {
            pyo3::exceptions::PyValueError::new_err(e.to_string())
        })
    })
    .transpose()
}

/// An initial state's name (`"model"`, `"scone"`) as the enum, or a `ValueError`.
pub fn initial_state(name: Option<&str>) -> PyResult<Option<jump_opt::rollout::InitialState>> {
    use jump_opt::rollout::InitialState;
    name.map(|n| {
        [InitialState::Model, InitialState::Scone]
            .into_iter()
            .find(|s| s.name() == n)
            .ok_or_else(|| {
                pyo3::exceptions::PyValueError::new_err(format!(
                    "initial_state {n:?}: use \"model\" or \"scone\""
                ))
            })
    })
    .transpose()
}

/// An objective's name (`"height"`, `"distance"`, `"peak-com"`) as the enum, or a `ValueError`.
pub fn objective(name: Option<&str>) -> PyResult<Option<Objective>> {
    name.map(|n| {
        Objective::ALL.into_iter().find(|o| o.name() == n).ok_or_else(|| {
            pyo3::exceptions::PyValueError::new_err(format!(
                "objective {n:?}: use \"height\", \"distance\" or \"peak-com\""
            ))
        })
    })
    .transpose()
}

#[pymethods]
impl Model {
    /// A built-in model by name: `"human"`, `"human-calibrated"`, `"human-full"`, `"ostrich"` or `"fish"`.
    /// `starts_airborne`: the model starts in the air on purpose (a drop jump), as
    /// `--starts-airborne`.
    #[staticmethod]
    #[pyo3(signature = (name, *, starts_airborne=false))]
    fn builtin(py: Python<'_>, name: &str, starts_airborne: bool) -> PyResult<Model> {
        if !BUILTIN.iter().any(|(n, _)| *n == name) {
            let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
            return Err(raise(
                Kind::Model,
                format!(
                    "no built-in model named \"{name}\"; built-in models: {}",
                    names.join(", ")
                ),
            ));
        }
        let options = LoadOptions {
            starts_airborne,
            ..Default::default()
        };
        let loaded = jump_report::builtin::load_with(name, options).map_err(of(Kind::Model))?;
        Model::of_loaded(py, loaded)
    }

    /// A model file: our JSON format, or an OpenSim 4 model (`.osim`, its planar subset,
    /// imported as `jump import` and every command's MODEL import it; its notes become
    /// warnings). `starts_airborne`: as `--starts-airborne`. `contact`: an `.osim` file's
    /// ground as `jump import --contact` takes it: `None` the file's own (its Hunt-Crossley
    /// spheres where it has them), `"hard"` the rigid ground, `"hunt-crossley"` the compliant
    /// one or an error.
    #[staticmethod]
    #[pyo3(signature = (path, *, starts_airborne=false, contact=None))]
    fn load(py: Python<'_>, path: PathBuf, starts_airborne: bool, contact: Option<&str>) -> PyResult<Model> {
        use jump_osim::import::Contact;
        let contact = match contact {
            None => Contact::File,
            Some("hard") => Contact::Hard,
            Some("hunt-crossley") => Contact::HuntCrossley,
            Some(other) => {
                return Err(raise(
                    Kind::Model,
                    format!("contact={other:?}: use None (the file's), \"hard\" or \"hunt-crossley\""),
                ))
            }
        };
        let options = LoadOptions {
            starts_airborne,
            contact,
        };
        let loaded = jump_report::builtin::load_file(&path, options).map_err(of(Kind::Model))?;
        Model::of_loaded(py, loaded)
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> String {
        self.model.name().to_string()
    }

    /// `builtin:<name>` or the path it was loaded from.
    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }

    /// The bodies' names, in the model's order.
    #[getter]
    fn bodies(&self) -> Vec<String> {
        self.model.bodies.iter().map(|b| b.name.clone()).collect()
    }

    /// The joints' names, in the model's order.
    #[getter]
    fn joints(&self) -> Vec<String> {
        self.model.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// The muscles' names, in the model's order (the rows of `params`, the columns of
    /// `activations` and `tensions`).
    #[getter]
    fn muscles(&self) -> Vec<String> {
        self.model.muscles.iter().map(|m| m.name.clone()).collect()
    }

    /// The measurement points' names (the first is the default `measure`).
    #[getter]
    fn measures(&self) -> Vec<String> {
        self.model.measures.iter().map(|m| m.name.clone()).collect()
    }

    /// Generalised coordinates: 3 per body (x, y, angle), then one per sliding node and two
    /// per free node (the columns of `q` and `v`).
    #[getter]
    fn n_dof(&self) -> usize {
        self.model.n_dof()
    }

    /// The model's time step, s.
    #[getter]
    fn timestep(&self) -> f64 {
        self.model.spec.timestep
    }

    /// The model in our JSON format (every field, defaults resolved).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.model.spec)
            .map_err(|e| raise(Kind::Model, format!("serialising the model: {e}")))
    }

    fn __repr__(&self) -> String {
        format!(
            "Model({:?}: {} bodies, {} joints, {} muscles, measures {:?})",
            self.model.name(),
            self.model.bodies.len(),
            self.model.joints.len(),
            self.model.muscles.len(),
            self.measures()
        )
    }

    /// One rollout, recorded state by state, as `jump simulate` makes it.
    ///
    /// `params`: knot values, shape `(len(muscles), knots)` (or flat, muscle-major);
    /// `activations`: instead, a constant excitation, one number or one per muscle; neither:
    /// the optimisation's default initial mean. `h`: another time step, s. `duration`,
    /// `knots`, `measure`, `objective`, `landings`, `w_activation`, `controls`,
    /// `initial_state`: as `jump simulate`'s flags (with `controls="piecewise-constant:2"`
    /// `params` has shape `(len(muscles), 3)`: Y0, DT0, Y1 per muscle).
    #[pyo3(signature = (params=None, activations=None, h=None, duration=None, *, knots=None, measure=None, objective=None, landings=None, w_activation=None, controls=None, initial_state=None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate(
        &self,
        py: Python<'_>,
        params: Option<&Bound<'_, PyAny>>,
        activations: Option<&Bound<'_, PyAny>>,
        h: Option<f64>,
        duration: Option<f64>,
        knots: Option<u64>,
        measure: Option<String>,
        objective: Option<&str>,
        landings: Option<u64>,
        w_activation: Option<f64>,
        controls: Option<&str>,
        initial_state: Option<&str>,
    ) -> PyResult<Simulation> {
        let nm = self.model.muscles.len();
        let controls = self::controls(controls)?;
        let piecewise = controls.is_some_and(|c| !c.is_spline());
        let bad = |text: String| raise(Kind::Simulation, text);
        let (given, knots) = match (params, activations) {
            (Some(_), Some(_)) => return Err(bad("give params or activations, not both".into())),
            (Some(p), None) => {
                let (values, shape) = floats(py, p)?;
                let k = match shape.as_slice() {
                    [m, k] if *m == nm => *k,
                    [n] if nm > 0 && n % nm == 0 => n / nm,
                    _ => {
                        return Err(bad(format!(
                            "params of shape {shape:?}: use one row of knot values per muscle, \
                             shape ({nm}, knots) (the muscles: {:?})",
                            self.muscles()
                        )))
                    }
                };
                if knots.is_some_and(|want| want as usize != k) {
                    return Err(bad(format!(
                        "params have {k} knots per muscle but knots={}: drop knots or give \
                         matching params",
                        knots.unwrap_or_default()
                    )));
                }
                (Some(values), Some(k as u64))
            }
            (None, Some(a)) => {
                let (values, shape) = floats(py, a)?;
                let per_muscle = match values.len() {
                    1 => vec![values[0]; nm],
                    n if n == nm => values,
                    _ => {
                        return Err(bad(format!(
                            "activations of shape {shape:?}: give one number, or one per muscle \
                             ({nm}: {:?})",
                            self.muscles()
                        )))
                    }
                };
                if let Some(kind) = controls.filter(|_| piecewise) {
                    // Every level at the activation (the switch times then change nothing).
                    let per = kind.params_per_muscle(0);
                    let flat = per_muscle
                        .iter()
                        .flat_map(|&a| {
                            (0..per).map(move |i| {
                                if kind.is_level(i) {
                                    a
                                } else {
                                    jump_report::settings::DEFAULT_SWITCH_S
                                }
                            })
                        })
                        .collect();
                    (Some(flat), None)
                } else {
                    let k = knots.unwrap_or(jump_opt::rollout::JumpSettings::default().knots as u64);
                    let flat = per_muscle.iter().flat_map(|&a| vec![a; k as usize]).collect();
                    (Some(flat), Some(k))
                }
            }
            (None, None) => (None, knots),
        };
        // `jump simulate`'s settings: its flags over the defaults, seed 0, one thread.
        let request = SettingsRequest {
            objective: self::objective(objective)?,
            measure,
            seed: Some(0),
            knots: if piecewise { None } else { knots },
            duration,
            threads: Some(1),
            landings,
            w_activation,
            controls,
            initial_state: self::initial_state(initial_state)?,
            ..SettingsRequest::default()
        };
        let resolved = RunSettings::resolve(&request, &self.model).map_err(of(Kind::Simulation))?;
        for w in &resolved.warnings {
            warn(py, w)?;
        }
        let settings = resolved.settings;
        let params = given.unwrap_or_else(|| settings.initial_mean.vector_for(nm, &settings.jump));
        let problem = make_problem(&self.model, &settings).map_err(of(Kind::Simulation))?;
        let problem = match h {
            None => problem,
            Some(h) if h.is_finite() && h > 0.0 => {
                jump_opt::step_check::at_timestep(&problem, h).map_err(|e| bad(crate::errors::message(&e)))?
            }
            Some(h) => return Err(bad(format!("h {h}: use a positive time step in s"))),
        };
        Simulation::record(py, problem, settings, params)
    }
}

/// One rollout, every state of it (`jump.Simulation`): the arrays have one row per state, the
/// initial state first; the figures are those of `jump simulate`'s result.json.
#[pyclass(module = "jump", frozen)]
pub struct Simulation {
    model: Arc<strand_sim::Model>,
    params: Vec<f64>,
    trajectory: Trajectory,
    result: ResultJson,
}

impl Simulation {
    /// Record the rollout of every muscle's knots `params` (muscle-major) in `problem` (the GIL
    /// released meanwhile); with `symmetric`, as the search vector of one knot vector per pair
    /// (a pair given two different sets of knots raises `SimulationError`).
    pub fn record(
        py: Python<'_>,
        problem: JumpProblem,
        settings: RunSettings,
        params: Vec<f64>,
    ) -> PyResult<Simulation> {
        let x = problem
            .search_params(&params)
            .map_err(|e| raise(Kind::Simulation, crate::errors::message(&e)))?;
        let (trajectory, params) = py
            .detach(|| Trajectory::record(&problem, &x).map(|t| (t, params)))
            .map_err(of(Kind::Simulation))?;
        let model = problem.model().clone();
        let result = ResultJson::from_trajectory(&model, &settings, &params, &trajectory);
        Ok(Simulation {
            model,
            params,
            trajectory,
            result,
        })
    }

    fn column<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&strand_sim::State) -> &[f64],
        width: usize,
    ) -> Bound<'py, PyArray2<f64>> {
        let r: Vec<&[f64]> = self.trajectory.states.iter().map(f).collect();
        rows(py, &r, width)
    }
}

#[pymethods]
impl Simulation {
    /// Time of each state, s: shape `(n,)`.
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.trajectory.states.iter().map(|s| s.time).collect())
    }

    /// Generalised coordinates of each state: shape `(n, model.n_dof)`.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.column(py, |s| &s.q, self.model.n_dof())
    }

    /// Generalised speeds (the mean over the step that ended at the state): `(n, n_dof)`.
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.column(py, |s| &s.v, self.model.n_dof())
    }

    /// Muscle activations: shape `(n, len(model.muscles))`.
    #[getter]
    fn activations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.column(py, |s| &s.activation, self.model.muscles.len())
    }

    /// Each muscle's first-segment tension, N: `(n, len(model.muscles))`.
    #[getter]
    fn tensions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows(py, &self.trajectory.forces, self.model.muscles.len())
    }

    /// Centre of mass (x, y), m: `(n, 2)`.
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows(py, &self.trajectory.com, 2)
    }

    /// The measurement point (x, y), m: `(n, 2)`.
    #[getter]
    fn measure<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows(py, &self.trajectory.measure, 2)
    }

    /// Ground reaction force (horizontal, vertical), N: `(n, 2)`.
    #[getter]
    fn grf<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let grf: Vec<[f64; 2]> = self.trajectory.kinetics.iter().map(|k| k.grf).collect();
        rows(py, &grf, 2)
    }

    /// Each joint's angle (child minus parent), rad: `(n, len(model.joints))`.
    #[getter]
    fn joint_angles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let a: Vec<&[f64]> = self
            .trajectory
            .kinetics
            .iter()
            .map(|k| k.joint_angle.as_slice())
            .collect();
        rows(py, &a, self.model.joints.len())
    }

    /// The phase of each state (`"stance"`, `"flight"`, `"apex"`, `"descent"`, `"landing"`,
    /// `"falling"`), a numpy array of str: `(n,)`.
    #[getter]
    fn phase<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let names: Vec<&str> = self.trajectory.phases.iter().map(|p| p.name()).collect();
        py.import("numpy")?.call_method1("array", (names,))
    }

    /// The knot values simulated: `(len(model.muscles), knots)`.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        knots(py, &self.params, self.model.muscles.len())
    }

    /// The objective (minimised): `-w1 H + w2 mean(a)` plus penalties.
    #[getter]
    fn objective(&self) -> f64 {
        self.result.objective
    }

    /// H: the measurement point's highest point, m.
    #[getter]
    fn height_m(&self) -> f64 {
        self.result.height_m
    }

    /// Flight height: the centre of mass's rise in the first flight, m (None without one).
    #[getter]
    fn flight_height_m(&self) -> Option<f64> {
        self.result.flight_height_m
    }

    /// Whether the model took off (a flight of at least 20 ms, the centre of mass rising).
    #[getter]
    fn took_off(&self) -> bool {
        self.result.took_off
    }

    /// Takeoff time, s (None without a takeoff).
    #[getter]
    fn takeoff_time_s(&self) -> Option<f64> {
        self.result.takeoff_time_s
    }

    /// The centre of mass's vertical velocity at takeoff, m/s (None without a takeoff).
    #[getter]
    fn takeoff_velocity_m_s(&self) -> Option<f64> {
        self.result.takeoff_com_vy_m_s
    }

    /// Why the rollout stopped (`"landing"`, `"time_limit"`, `"fallen"`, ...).
    #[getter]
    fn stop_reason(&self) -> String {
        self.result.stop_reason.clone()
    }

    /// Every figure of `jump simulate`'s result.json, as a dict.
    #[getter]
    fn result(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_python(py, &self.result)
    }

    /// The muscles' names (the columns of `activations` and `tensions`).
    #[getter]
    fn muscles(&self) -> Vec<String> {
        self.model.muscles.iter().map(|m| m.name.clone()).collect()
    }

    /// The joints' names (the columns of `joint_angles`).
    #[getter]
    fn joints(&self) -> Vec<String> {
        self.model.joints.iter().map(|j| j.name.clone()).collect()
    }

    fn __len__(&self) -> usize {
        self.trajectory.states.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation({:?}: {} states, {})",
            self.model.name(),
            self.trajectory.states.len(),
            jump_report::trajectory::jump_caption(&self.trajectory.report)
        )
    }
}
