"""Parameter studies: :func:`sweep` a scenario over grids or samples on any executor, resumably.

::

    import exu_floatbeam as fb
    points = fb.grid(**{"gains.position_gain": (0.5, 4.0, 8), "gains.velocity_gain": [1.0, 3.0, 9.0]})
    result = fb.sweep(fb.paper_scenario(), points, out="gains.csv")       # resumable: rerun to continue
    fig = result.heatmap("gains.position_gain", "gains.velocity_gain", "peak_error_after_e2")

Modules: :mod:`.points` (grid, dotted overrides, run ids), :mod:`.sampling` (Latin hypercube,
Sobol and Halton samples from scipy.stats.qmc), :mod:`.metrics`, :mod:`.store` (one record
file per finished run, the run folder), :mod:`.runner` (local pool, executors),
:mod:`.progress`, :mod:`.result` (SweepResult, the CSV and Parquet exports),
:mod:`.plotting`, :mod:`.spec` (the TOML spec of the CLI), :mod:`.cli`, :mod:`.optimize` (CMA-ES over
scenario parameters, one sweep per generation).
"""

from ._errors import MissingDependencyError, OptimizationError, SweepFileError, SweepInterrupted
from .api import sweep
from .metrics import DEFAULT as DEFAULT_METRICS
from .metrics import NAMED as NAMED_METRICS
from .metrics import LatePositionError, Metric, PeakError, ShapeGap
from .optimize import OptimizationResult, optimize
from .plotting import save_figure
from .points import grid, run_id
from .result import SweepResult
from .runner import LocalPool
from .sampling import halton, latin_hypercube, sobol
from .store import run_folder

__all__ = ["sweep", "optimize", "OptimizationResult", "OptimizationError",
           "grid", "latin_hypercube", "sobol", "halton", "run_id", "run_folder", "SweepResult", "Metric",
           "PeakError", "LatePositionError", "ShapeGap", "DEFAULT_METRICS", "NAMED_METRICS", "LocalPool",
           "save_figure", "SweepFileError", "SweepInterrupted", "MissingDependencyError"]
