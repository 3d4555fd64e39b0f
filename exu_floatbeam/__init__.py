"""exu_floatbeam: a slender floating Timoshenko beam (snake robot) for Exudyn.

Public API: parameters (:class:`BeamParameters`, :class:`ControlGains`,
:class:`Scenario`, :func:`paper_scenario`), the modal basis
(:func:`modal_basis`, :func:`bending_frequencies`, :func:`axial_frequencies`),
substrate curves (:mod:`exu_floatbeam.substrate`), :func:`simulate` and
:class:`Solution`. The Exudyn plug-in lives in :mod:`exu_floatbeam.exudyn_model`.
"""

from .errors import CurveError, FloatBeamError, ParameterError, SolverError
from .modes import ModalBasis, axial_frequencies, bending_frequencies, euler_bernoulli_roots, modal_basis
from .parameters import BeamParameters, ControlGains, Scenario, paper_beam, paper_scenario
from .results import Solution
from .simulation import ENGINES, simulate
from .substrate import CircularArc, Curve, PaperPath, SplineCurve, StraightLine
from .sweep import SweepResult, grid, latin_hypercube, sweep  # fb.sweep is the function

__version__ = "0.1.0"

__all__ = [
    "BeamParameters", "ControlGains", "Scenario", "paper_beam", "paper_scenario",
    "ModalBasis", "modal_basis", "bending_frequencies", "axial_frequencies", "euler_bernoulli_roots",
    "Curve", "PaperPath", "StraightLine", "CircularArc", "SplineCurve",
    "Solution", "simulate", "ENGINES",
    "FloatBeamError", "ParameterError", "CurveError", "SolverError",
    "sweep", "grid", "latin_hypercube", "SweepResult",
]
