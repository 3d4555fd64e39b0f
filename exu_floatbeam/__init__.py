"""exu_floatbeam: a slender floating Timoshenko beam (snake robot) for Exudyn.

Public API: parameters (:class:`BeamParameters`, :class:`ControlGains`,
:class:`Scenario`, :func:`paper_scenario`; contact and friction: :class:`Contact`,
:class:`PlaneFrictionLaw`), the modal basis
(:func:`modal_basis`, :func:`bending_frequencies`, :func:`axial_frequencies`,
the FE checks :func:`fe_bending_frequencies`, :func:`fe_axial_frequencies`),
substrate curves (:mod:`exu_floatbeam.substrate`), :func:`simulate`,
:class:`Solution` and :func:`agreement`. The discrete model is in
:mod:`exu_floatbeam.model`, the Exudyn plug-in in :mod:`exu_floatbeam.exudyn_model`.
"""

__version__ = "0.3.0"

from .analysis import Agreement, agreement
from .errors import (
                     CurveError,
                     FloatBeamError,
                     OutputError,
                     ParameterError,
                     ParameterTypeError,
                     SolutionFileError,
                     SolverError,
)
from .model.attachment import Attachment, Krylov
from .model.basis import Basis, FieldLayout
from .model.fe import fe_axial_frequencies, fe_bending_frequencies
from .model.loads.body_forces import PlaneFrictionLaw
from .model.loads.contact import Contact
from .model.loads.muscle import MuscleTorques
from .model.modes import ModalBasis, axial_frequencies, bending_frequencies, euler_bernoulli_roots, modal_basis
from .model.target import MeanAxis
from .parameters import BeamParameters, ControlGains, paper_beam
from .results import RunInfo, Solution
from .scenario import Scenario, conforming_scenario, paper_scenario
from .simulation import ENGINES, simulate
from .substrate import CircularArc, Curve, PaperPath, SplineCurve, StraightLine
from .sweeps import SweepResult, grid, halton, latin_hypercube, sobol, sweep

__all__ = [
    "BeamParameters", "ControlGains", "Scenario", "paper_beam", "paper_scenario", "conforming_scenario",
    "Basis", "FieldLayout", "Attachment", "Krylov", "ModalBasis", "modal_basis", "bending_frequencies",
    "axial_frequencies",
    "euler_bernoulli_roots", "fe_bending_frequencies", "fe_axial_frequencies",
    "Curve", "PaperPath", "StraightLine", "CircularArc", "SplineCurve",
    "Solution", "RunInfo", "simulate", "ENGINES", "agreement", "Agreement",
    "FloatBeamError", "ParameterError", "ParameterTypeError", "CurveError", "SolverError", "SolutionFileError",
    "OutputError", "sweep", "grid", "latin_hypercube", "sobol", "halton", "SweepResult", "Contact", "PlaneFrictionLaw",
    "MuscleTorques", "MeanAxis",
]
