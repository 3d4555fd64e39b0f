"""Parameter studies: :func:`sweep` a scenario over grids or samples on any executor, resumably.

::

    import exu_floatbeam as fb
    points = fb.grid(**{"gains.position_gain": (0.5, 4.0, 8), "gains.velocity_gain": [1.0, 3.0, 9.0]})
    result = fb.sweep(fb.paper_scenario(), points, out="gains.csv")       # resumable: rerun to continue
    fig = result.heatmap("gains.position_gain", "gains.velocity_gain", "peak_error_after_e2")

Modules: :mod:`.points` (grid, latin_hypercube, dotted overrides), :mod:`.metrics`,
:mod:`.store` (the append-only CSV), :mod:`.runner` (local pool, executors, progress),
:mod:`.result` (SweepResult), :mod:`.plots`, :mod:`.spec` (TOML spec of the CLI).
"""

from ._errors import MissingDependencyError, SweepFileError, SweepInterrupted
from .api import sweep
from .metrics import DEFAULT as DEFAULT_METRICS
from .metrics import NAMED as NAMED_METRICS
from .metrics import LatePositionError, Metric, PeakError, ShapeGap
from .plotting import save_figure
from .points import grid, latin_hypercube, run_id
from .result import SweepResult
from .runner import LocalPool

__all__ = ["sweep", "grid", "latin_hypercube", "run_id", "SweepResult", "Metric", "PeakError",
           "LatePositionError", "ShapeGap", "DEFAULT_METRICS", "NAMED_METRICS", "LocalPool", "save_figure",
           "SweepFileError", "SweepInterrupted", "MissingDependencyError"]
