"""The simulation scenario: everything that defines one run, shared by both engines.

A :class:`Scenario` names its model variants by string or object
(``head_feedback="section"``); they are converted once, in
``Scenario.__post_init__``, into the variant objects of
:mod:`exu_floatbeam.model` that the engines ask for what they need. The
target timing ``s = speed * t`` (:meth:`Scenario.path_parameter`) and the output
grid (:meth:`Scenario.output_times`) live here.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from . import _validate
from ._validate import finite_float, integer, known_fields, positive, vector2
from .errors import ParameterError, ParameterTypeError
from .model.basis import Basis, BasisFamily, resolve_basis
from .model.deformation import Deformation
from .model.elastic import ElasticLaw
from .model.head import HeadFeedback
from .model.loads.body_forces import PlaneFrictionLaw, gravity_vector
from .model.loads.contact import Contact
from .model.loads.feedback import conforming_terms
from .model.loads.muscle import MuscleTorques
from .model.shape import ShapeFeedback
from .model.target import MeanAxis, OrientationTarget
from .parameters import BeamParameters, ControlGains, paper_beam
from .substrate import Curve, PaperPath, curve_from_dict
from .variant_choices import variant_choices

INTEGRATORS = ("auto", "DOP853", "RK45", "Radau", "BDF", "LSODA")
# Modes per field. Above the cut-off frequency 1/sqrt(alpha2) the free-free modes' w- and psi-parts, which the
# basis moves with separate amplitudes, nearly repeat each other: for the paper's beam the FFRF mass matrix is
# singular beyond 27 modes (model/body.py refuses it), and beyond 16 its conditioning stalls the dynamic runs'
# integrators (DOP853 and Radau exceed their budget within t = 1); 16 runs in both deformations and every basis.
MAX_MODES = 16
MAX_OUTPUT_TIMES = 5_000_000
MIN_RTOL = 100 * float(np.finfo(float).eps)


_VARIANT_FIELDS = {"deformation": Deformation, "head_feedback": HeadFeedback, "shape_feedback": ShapeFeedback,
                   "elastic": ElasticLaw, "orientation_target": OrientationTarget}


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """Everything that defines one simulation, shared by both engines.

    The defaults are the package's recommended settings; :func:`paper_scenario`
    pins the paper's Sec. 5 choices (today they coincide).

    Parameters
    ----------
    beam : BeamParameters
        The robot body.
    substrate : Curve
        The path eta(s) (global coordinates, nondimensional).
    gains : ControlGains
        Feedback gains.
    n_modes : int
        Modes per field (u, w, psi) of the basis, 1 to ``MAX_MODES`` = 16 (a beam stubbier than the paper's
        allows fewer: the body's error names the n that works).
    deformation : {"quasi_static", "dynamic"} or Deformation
        ``"dynamic"`` integrates eq. (9); ``"quasi_static"`` drops the
        deformation inertia (paper Sec. 5).
    speed : float
        Forward speed ``s_dot`` of the target point, ``s = speed * t`` (:meth:`path_parameter`).
    t_end : float
        End time (nondimensional, units of t_bar).
    output_step : float
        Spacing of the stored output times (:meth:`output_times`).
    rtol, atol : float or None
        Tolerances of the standalone solver's time integrator (relative, and absolute per state component),
        honoured exactly when given. None (the default): the engine's own choice by the accuracy the run
        needs (:func:`exu_floatbeam.galerkin.tolerances.default_tolerances`: rtol 1e-3 and atol
        ``1e-5 min(1, (4/n)^2)`` for the implicit dynamic runs, rtol 1e-6 and atol 1e-8 for the explicit ones,
        rtol 1e-8 and atol 1e-10 for the quasi-static deformation;
        docs/performance.md), recorded in ``Solution.info.rtol`` and ``atol``. The Exudyn engine honours them in
        its own terms, None being its default (:mod:`exu_floatbeam.exudyn_model.options`).
    integrator : str
        ``scipy.integrate.solve_ivp`` method of the standalone solver, or
        ``"auto"``: DOP853 for ``dynamic`` (undamped elastic modes); for
        ``quasi_static`` Radau on the compiled backend and BDF on the numpy one
        (the closed loop has a fast real pole near -56 for the paper's gains, which
        makes explicit methods take ~20x more steps); Radau for a stiff head
        feedback (``"section"``: the PD acting on the head section's small rotary
        inertia puts a pole near -1e4). On the compiled backend DOP853 and Radau
        are the package's own compiled loops (:mod:`exu_floatbeam.galerkin.dop853`,
        :mod:`exu_floatbeam.galerkin.radau`); the other methods are scipy's with the
        compiled right-hand side and Jacobian.
    n_stations : int or None
        Gauss-Lobatto stations along X1 for the inertia and load quadrature
        (None: the basis' choice, which integrates the mode products to ~1e-12).
    gap : (float, float)
        The gap vector g in body-frame components (paper Sec. 4).
    initial_head_offset : (float, float)
        Head start offset from eta(0) along the unit tangent and along its left normal.
    initial_angle_offset : float
        Added to theta_eta(0) for the initial body angle [rad].
    head_feedback : {"frame", "section"} or HeadFeedback
        Where (10a, 10b) measure and act: the reference frame (paper) or the head cross-section.
    shape_feedback : {"modal", "nodal"} or ShapeFeedback
        (10c) as a generalized force on the w-amplitudes (paper) or as physical
        springs at the stations pulling the axis toward the substrate.
    basis : {"free_free", "curvature", "attachment", "krylov"}, BasisFamily or Basis
        The fields' basis: the paper's free-free modes, another family (``"curvature"``: the free-free
        modes plus one constant-curvature field, :mod:`~exu_floatbeam.model.curvature`), or a
        basis object built for ``beam`` (:class:`~exu_floatbeam.model.basis.Basis`).
    orientation_target : {"head_tangent", "mean_axis"} or OrientationTarget
        The pose the head PD (10a), (10b) tracks: the target point and the substrate's tangent there (the
        paper), or the pose of the least-squares chord of the substrate arc of length 1 behind the target
        (:mod:`~exu_floatbeam.model.target`); ``MeanAxis(acceleration_feedforward=k)`` adds k times the
        commanded motion's rigid-body inverse dynamics to the head loads (0 by default: the PD laws alone).
    curvature_feedforward : float
        Gain >= 0 of a preferred curvature, the substrate's at the closest points, as a bending moment on the
        psi-amplitudes (:mod:`~exu_floatbeam.model.conform`); 0 (default): off. Needs ``shape_feedback="modal"``.
    spring_reaction : bool
        The modal spring line load (10c) also acts on the frame rows d, theta (default False, the paper's
        (10c) loads the w-amplitudes only). Needs ``shape_feedback="modal"``.
    elastic : {"linear"} or ElasticLaw
        The elastic forces: the paper's ``-Kbar q``, or another law.
    gravity : float
        g of a uniform gravity field (per unit mass; 0: none, the paper's model).
    gravity_direction : (float, float)
        Its direction (normalized), default -y.
    contact : Contact, dict or None
        Unilateral contact with ``substrate`` and friction (:class:`~exu_floatbeam.model.loads.contact.Contact`);
        None (default): the body does not touch the substrate.
    plane_friction : PlaneFrictionLaw, dict or None
        Anisotropic friction on a horizontal plane, the body's plane of motion
        (:class:`~exu_floatbeam.model.loads.body_forces.PlaneFrictionLaw`); None: none.
    modal_damping : float
        Damping ratio of every elastic mode (0: undamped, the paper's model).
    muscle_torques : MuscleTorques, dict or None
        A travelling wave of active internal couples (:class:`~exu_floatbeam.model.loads.muscle.MuscleTorques`,
        a continuum snake's muscles); None: none.
    rotation_damping : float
        Rate c >= 0 of a torque density -alpha2 c phi_dot on the section rotations
        (:class:`~exu_floatbeam.model.loads.muscle.RotationDamping`, PyElastica's damper); 0: none.
    initial_velocity : (float, float)
        Initial global velocity of the whole body (a rigid translation).
    path_following : bool
        False: no feedback loads (10a)-(10c) (a body left to gravity, contact and friction).
    head_ramp : float
        A band-limited start: the head loads (10a), (10b) ramp in smoothly from zero over this time
        (:func:`~exu_floatbeam.model.control.head_ramp`), so that a start off the path does not hit the body
        with a step that excites its whole spectrum; 0 (default): the paper's PD from t = 0. The standalone
        engine only (the Exudyn engine refuses it).
    """

    beam: BeamParameters = field(default_factory=paper_beam)
    substrate: Curve = field(default_factory=PaperPath)
    gains: ControlGains = field(default_factory=ControlGains)
    n_modes: int = 1
    deformation: Literal["quasi_static", "dynamic"] | Deformation = "quasi_static"
    speed: float = 0.03
    t_end: float = 500.0
    output_step: float = 0.5
    rtol: float | None = None
    atol: float | None = None
    integrator: Literal["auto", "DOP853", "RK45", "Radau", "BDF", "LSODA"] = "auto"
    n_stations: int | None = None
    gap: tuple[float, float] = (0.0, 0.0)
    initial_head_offset: tuple[float, float] = (0.0, 0.0)
    initial_angle_offset: float = 0.0
    head_feedback: Literal["frame", "section"] | HeadFeedback = "frame"
    shape_feedback: Literal["modal", "nodal"] | ShapeFeedback = "modal"
    basis: Literal["free_free"] | BasisFamily | Basis = "free_free"
    elastic: Literal["linear"] | ElasticLaw = "linear"
    orientation_target: Literal["head_tangent", "mean_axis"] | OrientationTarget = "head_tangent"
    curvature_feedforward: float = 0.0
    spring_reaction: bool = False
    gravity: float = 0.0
    gravity_direction: tuple[float, float] = (0.0, -1.0)
    contact: Contact | None = None
    plane_friction: PlaneFrictionLaw | None = None
    modal_damping: float = 0.0
    muscle_torques: MuscleTorques | None = None
    rotation_damping: float = 0.0
    initial_velocity: tuple[float, float] = (0.0, 0.0)
    path_following: bool = True
    head_ramp: float = 0.0

    def __post_init__(self) -> None:
        _validate.instance("beam", self.beam, BeamParameters)
        _validate.instance("substrate", self.substrate, Curve, "substrate Curve")
        _validate.instance("gains", self.gains, ControlGains)
        if integer("n_modes", self.n_modes, 1) > MAX_MODES:
            raise ParameterError(f"n_modes must be <= {MAX_MODES} (beyond it the free-free modes' w- and psi-parts "
                                 f"nearly repeat each other: the body's mass matrix becomes singular and the "
                                 f"dynamic runs stall), got {self.n_modes!r}")
        for name, family in _VARIANT_FIELDS.items():
            object.__setattr__(self, name, family.resolve(name, getattr(self, name)))
        object.__setattr__(self, "basis", resolve_basis(self.basis))
        self.deformation.check(self.head_feedback, self.shape_feedback, self.elastic)
        self._check_conforming()
        _validate.choice("integrator", self.integrator, INTEGRATORS)
        for name in ("speed", "t_end", "output_step"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        for name in ("rtol", "atol"):        # None: the engine's default (its choice by accuracy)
            value = getattr(self, name)
            if value is not None:
                if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
                        or not (np.isfinite(value) and value > 0.0):
                    raise ParameterError(f"{name} must be None (the engine's default) or a finite number > 0, "
                                         f"got {value!r}")
                object.__setattr__(self, name, float(value))
        if self.rtol is not None and self.rtol < MIN_RTOL:
            raise ParameterError(f"rtol must be >= {MIN_RTOL:.3g} (100 machine epsilons; below it no integrator "
                                 f"can deliver the tolerance), got {self.rtol!r}")
        if self.output_step > self.t_end:
            raise ParameterError(f"output_step must be <= t_end={self.t_end!r}, got {self.output_step!r}")
        if self.t_end / self.output_step > MAX_OUTPUT_TIMES:
            raise ParameterError(f"t_end / output_step = {self.t_end / self.output_step:.3g} output times, more than "
                                 f"{MAX_OUTPUT_TIMES:.0e}; raise output_step")
        if self.n_stations is not None:
            integer("n_stations", self.n_stations, 3, 100_000)
        object.__setattr__(self, "gap", vector2("gap", self.gap))
        object.__setattr__(self, "initial_head_offset", vector2("initial_head_offset", self.initial_head_offset))
        object.__setattr__(self, "initial_angle_offset", finite_float("initial_angle_offset",
                                                                      self.initial_angle_offset))
        self._check_environment()

    def _check_conforming(self) -> None:
        """The orientation target on the substrate, the feedforward gain, the springs' reaction."""
        gain, _ = conforming_terms(self.curvature_feedforward, self.spring_reaction, self.shape_feedback)
        object.__setattr__(self, "curvature_feedforward", gain)
        self.orientation_target.check(self.substrate, self.speed)

    def _check_environment(self) -> None:
        """Gravity, contact, plane friction, modal damping, initial velocity, path following."""
        gravity_vector(self.gravity, self.gravity_direction)
        object.__setattr__(self, "gravity", float(self.gravity))
        object.__setattr__(self, "gravity_direction", vector2("gravity_direction", self.gravity_direction))
        for name, cls in (("contact", Contact), ("plane_friction", PlaneFrictionLaw),
                          ("muscle_torques", MuscleTorques)):
            value = getattr(self, name)
            if isinstance(value, dict):
                object.__setattr__(self, name, cls.from_dict(value))
            elif value is not None:
                _validate.instance(name, value, cls, f"{cls.__name__}, a dict of its fields or None")
        object.__setattr__(self, "modal_damping", _validate.nonnegative("modal_damping", self.modal_damping))
        object.__setattr__(self, "rotation_damping", _validate.nonnegative("rotation_damping",
                                                                           self.rotation_damping))
        object.__setattr__(self, "initial_velocity", vector2("initial_velocity", self.initial_velocity))
        object.__setattr__(self, "head_ramp", _validate.nonnegative("head_ramp", self.head_ramp))
        if not isinstance(self.path_following, bool):
            raise ParameterTypeError(f"path_following must be True or False, got {self.path_following!r}")
        if self.environment_loads() and not self.deformation.inertia:
            raise ParameterError(f"{', '.join(self.environment_loads())} need deformation='dynamic', "
                                 f"got deformation={self.deformation.name!r}")

    def environment_loads(self) -> tuple[str, ...]:
        """Names of the loads beyond the feedback this scenario asks for (empty for the paper's model).

        Returns
        -------
        tuple of str
        """
        names = [("gravity", self.gravity > 0.0), ("substrate contact", self.contact is not None),
                 ("plane friction", self.plane_friction is not None), ("modal damping", self.modal_damping > 0.0),
                 ("muscle couples", self.muscle_torques is not None),
                 ("rotation damping", self.rotation_damping > 0.0)]
        return tuple(n for n, on in names if on)

    def controller_options(self) -> dict:
        """The controller's choices (the paper's: head_tangent, no feedforward, no reaction, free_free, frame, modal).

        Returns
        -------
        dict
            JSON-serializable.
        """
        return {"orientation_target": self.orientation_target.to_dict(),
                "curvature_feedforward": self.curvature_feedforward, "spring_reaction": self.spring_reaction,
                "basis": self.basis.to_dict(), "head_feedback": self.head_feedback.to_dict(),
                "shape_feedback": self.shape_feedback.to_dict()}

    def variant_choices(self) -> dict[str, str]:
        """The choice this scenario makes in every field an engine may or may not support.

        The keys are those of an engine's ``SUPPORTED_VARIANTS``
        (:data:`exu_floatbeam.exudyn_model.SUPPORTED_VARIANTS`): the variant's name for ``deformation``,
        ``head_feedback``, ``shape_feedback``, ``basis``, ``elastic`` and ``orientation_target``; ``"on"`` or
        ``"off"`` for ``curvature_feedforward``, ``spring_reaction``, ``gravity``, ``contact``,
        ``plane_friction``, ``modal_damping``, ``muscle_torques``, ``rotation_damping`` and ``path_following``.

        Returns
        -------
        dict of str to str
            A variant's name, or ``"user-defined"`` for a user's own variant class; ``"off"``/``"on"``.
        """
        return variant_choices(self)

    # ------------------------------------------------------------------ timing
    def path_parameter(self, t):
        """The target's path parameter ``s = speed * t``.

        Parameters
        ----------
        t : float or ndarray

        Returns
        -------
        float or ndarray
        """
        return self.speed * np.asarray(t, dtype=float) if np.ndim(t) else self.speed * float(t)

    def output_times(self) -> np.ndarray:
        """Output grid ``0, dt, 2 dt, ..., t_end`` (``t_end`` always included).

        Returns
        -------
        ndarray, shape (N,)
        """
        n = int(np.floor(self.t_end / self.output_step + 1e-9))
        t = np.arange(n + 1) * self.output_step
        if t[-1] < self.t_end - 1e-12:
            t = np.append(t, self.t_end)
        return t

    def breakpoint_times(self) -> tuple[float, ...]:
        """Times in ``(0, t_end)`` at which the target passes a curvature jump of the substrate.

        Returns
        -------
        tuple of float
        """
        return tuple(sorted(bp / self.speed for bp in self.substrate.breakpoints if 0.0 < bp / self.speed < self.t_end))

    def initial_placement(self) -> tuple[np.ndarray, float]:
        """Start head position and body angle: ``eta(0)`` plus the offsets, ``theta_eta(0)`` plus the offset.

        Returns
        -------
        head : ndarray, shape (2,)
        angle : float
        """
        s0 = self.path_parameter(0.0)
        tangent = self.substrate.tangent(s0)
        normal = np.array([-tangent[1], tangent[0]])
        along, across = self.initial_head_offset
        head = self.substrate.position(s0) + along * tangent + across * normal
        return head, float(self.substrate.angle(s0)) + self.initial_angle_offset

    # ------------------------------------------------------------- variants
    def replace(self, **changes) -> Scenario:
        """A copy with some fields changed (``dataclasses.replace``).

        Parameters
        ----------
        **changes
            Field names and new values.

        Returns
        -------
        Scenario
        """
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """JSON-serializable dict; inverse :meth:`from_dict`.

        Returns
        -------
        dict
        """
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        d["beam"] = self.beam.to_dict()
        d["substrate"] = self.substrate.to_dict()
        d["gains"] = self.gains.to_dict()
        for name in (*_VARIANT_FIELDS, "basis"):
            d[name] = d[name].to_dict()
        d["gap"] = list(self.gap)
        d["initial_head_offset"] = list(self.initial_head_offset)
        for key in ("gravity_direction", "initial_velocity"):
            d[key] = list(d[key])
        for key in ("contact", "plane_friction", "muscle_torques"):
            if d[key] is not None:
                d[key] = d[key].to_dict()
        if not self.head_ramp:          # off: the dict (and any key made of it) of a scenario before the field
            del d["head_ramp"]
        return d

    @classmethod
    def from_dict(cls, data: dict) -> Scenario:
        """A Scenario from :meth:`to_dict` output (also files written before the renaming of ``n`` and ``mode``).

        Parameters
        ----------
        data : dict

        Returns
        -------
        Scenario
        """
        if not isinstance(data, dict):
            raise ParameterTypeError(f"Scenario data must be a dict, got {type(data).__name__}")
        d = dict(data)
        for old, new in (("n", "n_modes"), ("mode", "deformation")):
            if old in d and new not in d:
                d[new] = d.pop(old)
        known_fields(cls, d, "Scenario")
        if "beam" in d:
            d["beam"] = BeamParameters.from_dict(d["beam"])
        if "substrate" in d:
            d["substrate"] = curve_from_dict(d["substrate"])
        if "gains" in d:
            d["gains"] = ControlGains.from_dict(d["gains"])
        for key in ("gap", "initial_head_offset", "gravity_direction", "initial_velocity"):
            if key in d and isinstance(d[key], list):
                d[key] = tuple(d[key])
        return cls(**d)


# The paper's Sec. 5 choices (and those the paper left open, docs/model.md); Scenario's defaults are the
# package's recommended ones, which may move away from these where the evidence says so.
PAPER_CHOICES = dict(n_modes=1, deformation="quasi_static", speed=0.03, t_end=500.0, head_feedback="frame",
                     shape_feedback="modal", basis="free_free", elastic="linear", gap=(0.0, 0.0),
                     orientation_target="head_tangent", curvature_feedforward=0.0, spring_reaction=False)


def paper_scenario(**overrides: Any) -> Scenario:
    """The simulation of the paper's Sec. 5, fields overridable.

    It pins the paper's choices whatever :class:`Scenario`'s defaults are: the
    free-free basis with n = 1, linear elasticity, quasi-static deformation,
    speed 0.03 (so that s = 10 at t = 333 and s = 15 at t = 500), the head
    feedback at the frame and the modal shape feedback, gains 2, 3, 3, 4, 10,
    g = 0, the parabola-then-line path on s in [0, 15], start at rest and
    undeformed with the head at eta(0) and theta = theta_eta(0). The paper's
    beam (:func:`paper_beam`): nu = 0.3, k = 5/6, l/h = 10.

    Parameters
    ----------
    **overrides
        Scenario fields to change.

    Returns
    -------
    Scenario
    """
    known = {f.name for f in dataclasses.fields(Scenario)}
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ParameterError(f"paper_scenario got unknown fields {unknown}; known fields: {sorted(known)}")
    return Scenario(**{"beam": paper_beam(), "substrate": PaperPath(), "gains": ControlGains(), **PAPER_CHOICES,
                       **overrides})


# The conforming controller (issue 15; docs/model.md#the-conforming-controller): the best combination measured
# by validation/shape_adaptation.py on the paper's substrate.
CONFORMING_CHOICES = dict(orientation_target=MeanAxis(acceleration_feedforward=1.0), curvature_feedforward=1.0,
                          spring_reaction=True, basis="curvature", n_modes=2)


def conforming_scenario(**overrides: Any) -> Scenario:
    """The paper's scenario with the conforming controller (:data:`CONFORMING_CHOICES`), fields overridable.

    The head PD tracks the mean-axis pose with the commanded motion's rigid-body inverse dynamics fed forward
    (``MeanAxis(acceleration_feedforward=1.0)``), the body is given the substrate's curvature (feedforward gain 1,
    on the free-free modes plus the constant-curvature field, n = 2), and the springs' line load acts on the frame.

    Parameters
    ----------
    **overrides
        Scenario fields to change.

    Returns
    -------
    Scenario
    """
    return paper_scenario(**{**CONFORMING_CHOICES, **overrides})

