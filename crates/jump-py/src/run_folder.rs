//! `jump.RunFolder`: a run folder of `jump optimize` (or `jump.optimize`) read through
//! jump-report: run.json, result.json, the journal, and the best rollout replayed as `jump view`
//! and `jump simulate --from` replay it (the numbers of its trajectory.csv).

use crate::convert::{knots, to_python};
use crate::errors::{of, raise, Kind};
use crate::model::{Model, Simulation};
use jump_report::files::{JOURNAL, TRAJECTORY_CSV};
use jump_report::run_folder::{from_run, make_problem, read_result_json, read_run_json};
use jump_report::RunJson;
use numpy::PyArray2;
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A run folder (`jump.RunFolder(path)`): its run.json is read when it is opened.
#[pyclass(module = "jump", frozen)]
pub struct RunFolder {
    dir: PathBuf,
    manifest: RunJson,
    model: Arc<strand_sim::Model>,
}

impl RunFolder {
    /// Open the run folder `dir` (its run.json read and its model built).
    pub fn open(dir: &Path) -> PyResult<RunFolder> {
        let (manifest, model) = read_run_json(dir).map_err(of(Kind::RunFolder))?;
        Ok(RunFolder {
            dir: dir.to_path_buf(),
            manifest,
            model: Arc::new(model),
        })
    }
}

#[pymethods]
impl RunFolder {
    #[new]
    fn new(path: PathBuf) -> PyResult<RunFolder> {
        RunFolder::open(&path)
    }

    /// The folder's path.
    #[getter]
    fn path(&self) -> String {
        self.dir.display().to_string()
    }

    /// run.json: the command, the settings, the model copy, the sessions (a dict).
    #[getter]
    fn run(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_python(py, &self.manifest)
    }

    /// The run's settings (run.json's `settings`, a dict).
    #[getter]
    fn settings(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_python(py, &self.manifest.settings)
    }

    /// The run's own copy of its model.
    #[getter]
    fn model(&self) -> Model {
        Model {
            model: self.model.clone(),
            source: self.manifest.model_source.clone(),
        }
    }

    /// result.json (a dict): the best rollout's figures and every generation's. A run that
    /// has none yet (it was stopped before its first generation) raises `RunFolderError`.
    #[getter]
    fn result(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let result = read_result_json(&self.dir).map_err(of(Kind::RunFolder))?;
        to_python(py, &result)
    }

    /// The best knot values: `(len(model.muscles), knots)`, every muscle's (result.json's
    /// `best_params`; a symmetric run's pairs have equal rows).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let run = from_run(&self.dir).map_err(of(Kind::RunFolder))?;
        Ok(knots(py, &run.knots, run.model.muscles.len()))
    }

    /// journal.jsonl: one dict per generation (`generation`, `restart`, `fitness` in sample
    /// order, `best_so_far`, ...).
    #[getter]
    fn journal(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let path = self.dir.join(JOURNAL);
        let contents = jump_opt::journal::read_journal(&path).map_err(|e| {
            raise(
                Kind::RunFolder,
                format!("{}: {}", path.display(), crate::errors::message(&e)),
            )
        })?;
        to_python(py, &contents.lines)
    }

    /// The best rollout, replayed from run.json and result.json (`jump view`'s replay: the
    /// numbers of trajectory.csv), as a `jump.Simulation`.
    fn trajectory(&self, py: Python<'_>) -> PyResult<Simulation> {
        let run = from_run(&self.dir).map_err(of(Kind::RunFolder))?;
        let problem = make_problem(&run.model, &run.settings).map_err(of(Kind::RunFolder))?;
        Simulation::record(py, problem, run.settings, run.knots)
    }

    /// trajectory.csv as a pandas DataFrame (pandas must be installed), one column per field
    /// of the file.
    fn dataframe(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let pandas = py.import("pandas").map_err(|_| {
            pyo3::exceptions::PyImportError::new_err(
                "RunFolder.dataframe() needs pandas: pip install pandas (RunFolder.trajectory() \
                 gives the same numbers as numpy arrays)",
            )
        })?;
        let csv = self.dir.join(TRAJECTORY_CSV);
        if !csv.exists() {
            return Err(raise(
                Kind::RunFolder,
                format!(
                    "{}: no such file (has the run finished a generation?)",
                    csv.display()
                ),
            ));
        }
        // The file's numbers are round-trip text: pandas 3 reads them back to the same bits by
        // default, older versions when asked to.
        let kwargs = pyo3::types::PyDict::new(py);
        let version: String = pandas.getattr("__version__")?.extract()?;
        if version
            .split('.')
            .next()
            .and_then(|m| m.parse::<u32>().ok())
            .is_some_and(|m| m < 3)
        {
            kwargs.set_item("float_precision", "round_trip")?;
        }
        Ok(pandas
            .call_method("read_csv", (csv.display().to_string(),), Some(&kwargs))?
            .unbind())
    }

    fn __repr__(&self) -> String {
        format!("RunFolder({:?})", self.dir.display().to_string())
    }
}
