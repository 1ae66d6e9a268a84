"""Type stubs of the package `jump` (the compiled module `jump._jump`)."""

import os
from typing import Any, Callable, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
BUILTIN_MODELS: List[str]
"""The names `Model.builtin` takes: human, human-calibrated, human-full, ostrich, fish."""

PathLike = Union[str, "os.PathLike[str]"]
ArrayLike = npt.ArrayLike
F64 = npt.NDArray[np.float64]

class JumpError(Exception):
    """Every error of jump; the message is the CLI's (the error, then `  caused by: ...` lines)."""

class ModelError(JumpError):
    """A model that does not load: its file, the item, the field and the fix."""

class SimulationError(JumpError):
    """A rollout that cannot be made: its settings or parameters, and the fix."""

class OptimizeError(JumpError):
    """An optimisation that cannot run (its settings, its run folder) or in which every
    evaluation failed (the message lists why)."""

class RunFolderError(JumpError):
    """A run folder that cannot be read: the file and what is wrong with it."""

class Model:
    """A model: bodies, joints, muscles and measurement points. Immutable."""

    @staticmethod
    def builtin(name: str, *, starts_airborne: bool = False) -> "Model":
        """A built-in model: "human", "human-full", "ostrich" or "fish" (`BUILTIN_MODELS`).
        starts_airborne: the model starts in the air on purpose (`--starts-airborne`)."""
    @staticmethod
    def load(path: PathLike, *, starts_airborne: bool = False, contact: Optional[str] = None) -> "Model":
        """A model file: our JSON format, or an OpenSim 4 `.osim` file (its planar subset, read
        by `jump import`'s importer; its notes become `UserWarning`s). contact: an `.osim`
        file's ground as `jump import --contact` takes it: None the file's own (its
        Hunt-Crossley spheres where it has them), "hard" the rigid ground, "hunt-crossley" the
        compliant one or an error. Raises `ModelError`."""
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str:
        """`builtin:<name>` or the path it was loaded from."""
    @property
    def bodies(self) -> List[str]: ...
    @property
    def joints(self) -> List[str]:
        """The joints' names (the columns of `Simulation.joint_angles`)."""
    @property
    def muscles(self) -> List[str]:
        """The muscles' names (the rows of `params`, the columns of `activations`, `tensions`)."""
    @property
    def measures(self) -> List[str]:
        """The measurement points' names; the first is the default `measure`."""
    @property
    def n_dof(self) -> int:
        """Generalised coordinates: 3 per body (x, y, angle), 1 per sliding node, 2 per free node."""
    @property
    def timestep(self) -> float:
        """The model's time step, s."""
    def to_json(self) -> str:
        """The model in our JSON format, every field with its default resolved."""
    def simulate(
        self,
        params: Optional[ArrayLike] = None,
        activations: Optional[ArrayLike] = None,
        h: Optional[float] = None,
        duration: Optional[float] = None,
        *,
        knots: Optional[int] = None,
        measure: Optional[str] = None,
        objective: Optional[str] = None,
        landings: Optional[int] = None,
        w_activation: Optional[float] = None,
        controls: Optional[str] = None,
        initial_state: Optional[str] = None,
    ) -> "Simulation":
        """One rollout, as `jump simulate` makes it.

        params: knot values of the excitation splines, shape (len(muscles), knots) or flat,
            muscle-major. activations: instead, a constant excitation: one number or one per
            muscle. Neither: every knot at the optimisation's initial mean (0.3).
        h: another time step, s. duration: the splines' span, s (default 0.8).
        knots, measure, objective ("height", "distance" or "peak-com"), landings, w_activation,
            controls ("spline" or "piecewise-constant:N": params then (len(muscles), 2N - 1),
            each muscle's Y0, DT0, Y1, ...), initial_state ("model" or "scone"): as the flags
            of `jump simulate` / `jump optimize`.
        Raises `SimulationError` (bad arguments), `ValueError` (an unknown objective)."""

class Simulation:
    """One rollout: one row per state, the initial state first, and the figures of
    `jump simulate`'s result.json."""

    def __len__(self) -> int: ...
    @property
    def time(self) -> F64:
        """(n,) s."""
    @property
    def q(self) -> F64:
        """(n, model.n_dof): generalised coordinates."""
    @property
    def v(self) -> F64:
        """(n, model.n_dof): generalised speeds (the mean over the step that ended there)."""
    @property
    def activations(self) -> F64:
        """(n, len(muscles)): muscle activations."""
    @property
    def tensions(self) -> F64:
        """(n, len(muscles)): each muscle's first-segment tension, N."""
    @property
    def com(self) -> F64:
        """(n, 2): the centre of mass (x, y), m."""
    @property
    def measure(self) -> F64:
        """(n, 2): the measurement point (x, y), m."""
    @property
    def grf(self) -> F64:
        """(n, 2): the ground reaction force (horizontal, vertical), N."""
    @property
    def joint_angles(self) -> F64:
        """(n, len(joints)): child angle minus parent angle, rad."""
    @property
    def phase(self) -> npt.NDArray[np.str_]:
        """(n,): "stance", "flight", "apex", "descent", "landing" or "falling"."""
    @property
    def params(self) -> F64:
        """(len(muscles), knots): the knot values simulated."""
    @property
    def muscles(self) -> List[str]: ...
    @property
    def joints(self) -> List[str]: ...
    @property
    def objective(self) -> float:
        """The objective (minimised): -w1 H + w2 mean(a), plus penalties."""
    @property
    def height_m(self) -> float:
        """H: the measurement point's highest point, m."""
    @property
    def flight_height_m(self) -> Optional[float]:
        """The centre of mass's rise in the first flight, m; None without a takeoff."""
    @property
    def took_off(self) -> bool: ...
    @property
    def takeoff_time_s(self) -> Optional[float]: ...
    @property
    def takeoff_velocity_m_s(self) -> Optional[float]:
        """The centre of mass's vertical velocity at takeoff, m/s."""
    @property
    def stop_reason(self) -> str: ...
    @property
    def result(self) -> Dict[str, Any]:
        """Every figure of `jump simulate`'s result.json."""

GenerationCallback = Callable[[int, float, float, float], Optional[bool]]

def optimize(
    model: Model,
    generations: Optional[int] = None,
    population: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    out: Optional[PathLike] = None,
    callback: Optional[GenerationCallback] = None,
    *,
    force: bool = False,
    objective: Optional[str] = None,
    measure: Optional[str] = None,
    sigma: Optional[float] = None,
    knots: Optional[int] = None,
    duration: Optional[float] = None,
    initial_mean: Union[float, str, None] = None,
    landings: Optional[int] = None,
    restarts: Optional[int] = None,
    restart_growth: Optional[int] = None,
    run_generations: Optional[int] = None,
    w_activation: Optional[float] = None,
    unbounded: bool = False,
    knot_bounds: Optional[Tuple[float, float]] = None,
    symmetric: bool = False,
    controls: Optional[str] = None,
    initial_state: Optional[str] = None,
) -> "OptimizeResult":
    """Optimise the jump with CMA-ES: `jump optimize` (the same settings give the same bits,
    whatever `threads`). With `out`, the run folder is written there (`force=True` reuses a
    folder that holds files); without, in a temporary folder removed afterwards.

    callback(generation, best, mean, sigma) is called after every generation (numbered from
    1); returning False stops the run there (`OptimizeResult.interrupted`). The GIL is
    released while the generations run; Ctrl-C stops the run at the next generation boundary,
    writes the folder's files of the best so far and raises KeyboardInterrupt.
    symmetric=True (`--symmetric`, two-legged models): the muscles NAME_r and NAME_l share
    every knot (one knot vector per pair is searched; a muscle without its partner keeps its
    own); a model with no such pair raises `OptimizeError`.
    controls="piecewise-constant:2", objective="peak-com", initial_state="scone",
    initial_mean="scone": SCONE's standing-high-jump parametrisation (`--controls`,
    `--objective`, `--initial-state`, `--initial-mean`; README, "OpenSim and SCONE models").
    initial_mean="PATH" (a params file, a result.json or a run folder, e.g. an earlier
    `optimize(..., out=PATH)`): a warm start from its best knots (`--initial-mean FILE`).
    Raises `OptimizeError` (its message is the CLI's), `ModelError`."""

def curriculum(
    model: Model,
    out: Optional[PathLike] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    callback: Optional[GenerationCallback] = None,
    *,
    force: bool = False,
    objective: Optional[str] = None,
    measure: Optional[str] = None,
    landings: Optional[int] = None,
    w_activation: Optional[float] = None,
    symmetric: bool = False,
    initial_state: Optional[str] = None,
) -> "OptimizeResult":
    """Search by the model's curriculum of start poses: `jump optimize MODEL --curriculum` (the
    same settings give the same bits, whatever `threads`). The first search starts from the
    model's named pose, each stage after it from a pose nearer the model's own, warm-started
    from the last accepted stage (README, "A curriculum of start poses"). With `out`, the
    curriculum folder is written there (a run folder per search, curriculum.json, the last
    stage's files in `out` itself; `jump optimize --resume OUT` goes on after a stop); without,
    in a temporary folder removed afterwards. The result is the last stage's (its settings,
    its knots, `folder` the curriculum folder read as that run).

    callback(generation, best, mean, sigma) is called after every generation of every search;
    returning False stops the search and the curriculum, which raises `OptimizeError` naming
    the stage (the folder resumes). Ctrl-C stops it at the next generation boundary and raises
    KeyboardInterrupt. A model without a "curriculum", or a curriculum that cannot go on,
    raises `OptimizeError` (its message is the CLI's); `ModelError`."""

class OptimizeResult:
    """What `optimize` found: the reported optimum and the figures of the run's result.json."""

    @property
    def objective(self) -> float: ...
    @property
    def params(self) -> F64:
        """(len(model.muscles), knots): the reported optimum's knot values, every muscle's
        (with symmetric=True a pair's two rows are equal)."""
    @property
    def height_m(self) -> float: ...
    @property
    def flight_height_m(self) -> Optional[float]: ...
    @property
    def took_off(self) -> bool: ...
    @property
    def takeoff_velocity_m_s(self) -> Optional[float]: ...
    @property
    def evaluations(self) -> int: ...
    @property
    def generations(self) -> int: ...
    @property
    def interrupted(self) -> bool: ...
    @property
    def stopped_by(self) -> Optional[str]:
        """"callback" when the callback returned False; else None."""
    @property
    def warnings(self) -> List[str]: ...
    @property
    def result(self) -> Dict[str, Any]:
        """The run's result.json."""
    @property
    def settings(self) -> Dict[str, Any]:
        """The run's settings (run.json's `settings`)."""
    @property
    def out(self) -> Optional[str]: ...
    @property
    def folder(self) -> Optional["RunFolder"]: ...
    @property
    def model(self) -> Model: ...
    def simulate(self) -> Simulation:
        """The reported optimum's rollout, recorded again (the run's trajectory.csv)."""

class RunFolder:
    """A run folder of `jump optimize` or `jump.optimize`."""

    def __init__(self, path: PathLike) -> None:
        """Reads its run.json; raises `RunFolderError`."""
    @property
    def path(self) -> str: ...
    @property
    def run(self) -> Dict[str, Any]:
        """run.json: command, settings, the model copy, sessions."""
    @property
    def settings(self) -> Dict[str, Any]: ...
    @property
    def model(self) -> Model:
        """The run's own copy of its model."""
    @property
    def result(self) -> Dict[str, Any]:
        """result.json; `RunFolderError` if the run has none yet."""
    @property
    def params(self) -> F64:
        """(len(model.muscles), knots): the best knot values."""
    @property
    def journal(self) -> List[Dict[str, Any]]:
        """journal.jsonl: one dict per generation (fitness values in sample order)."""
    def trajectory(self) -> Simulation:
        """The best rollout replayed (`jump view`'s replay: the numbers of trajectory.csv)."""
    def dataframe(self) -> Any:
        """trajectory.csv as a pandas DataFrame (needs pandas)."""
