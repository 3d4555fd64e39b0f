"""The spatial scenario: everything that defines one run of the spatial model, shared by both engines.

A :class:`SpatialScenario` is the spatial twin of :class:`~exu_floatbeam.scenario.Scenario`: a spatial beam
(:class:`~exu_floatbeam.model.spatial_beam.SpatialBeamParameters`), a space curve
(:mod:`exu_floatbeam.substrate.space_curves`) with its orientation target, the gains of the planar model
(the angle gains act on the rotation error), the variants by the planar model's names, tolerances and output
times. It round-trips through :meth:`SpatialScenario.to_dict` / :meth:`SpatialScenario.from_dict` (the dict
carries ``"model": "spatial"``; :func:`scenario_from_dict` builds either kind), as the sweep workers need.
:func:`spatial_scenario` is the recommended helix case.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from . import _validate
from ._validate import integer, known_fields, positive, real_vector
from .errors import ParameterError, ParameterTypeError
from .model.basis import Basis, BasisFamily, resolve_basis
from .model.deformation import Deformation
from .model.elastic import ElasticLaw
from .model.head import HeadFeedback
from .model.loads.spatial_feedback import HEADS, SHAPES
from .model.rotations import exp_so3
from .model.shape import ShapeFeedback
from .model.spatial_beam import SpatialBeamParameters, paper_spatial_beam
from .parameters import ControlGains
from .scenario import INTEGRATORS, MAX_MODES, MAX_OUTPUT_TIMES, MIN_RTOL, Scenario
from .substrate.space_curves import Helix, SpaceCurve, space_curve_from_dict
from .variant_choices import OFF_ON, choice_name

MODEL = "spatial"
SPATIAL_VARIANT_FIELDS = ("deformation", "head_feedback", "shape_feedback", "basis", "elastic", "path_following")
_VARIANTS = {"deformation": Deformation, "head_feedback": HeadFeedback, "shape_feedback": ShapeFeedback,
             "elastic": ElasticLaw}


def _vector3(name: str, value) -> tuple[float, float, float]:
    return tuple(float(v) for v in real_vector(name, value, 3))


@dataclass(frozen=True, kw_only=True)
class SpatialScenario:
    """Everything that defines one simulation of the spatial model (docs/spatial.md).

    Parameters
    ----------
    beam : SpatialBeamParameters
        The robot body (default the paper's beam with a circular section).
    substrate : SpaceCurve
        The space curve and its orientation target (global coordinates, nondimensional).
    gains : ControlGains
        ``position_gain``, ``velocity_gain`` (the head force), ``angle_gain``, ``angular_velocity_gain`` (the head
        torque on the rotation error), ``shape_gain`` (the distributed springs).
    n_modes : int
        Modes per field of the basis (each of the six fields).
    deformation : {"dynamic"}
        The full equations (the quasi-static deformation of the planar model's Sec. 5 is not offered in space).
    speed, t_end, output_step : float
        Forward speed of the target (``s = speed t``), end time and output spacing.
    rtol, atol : float
        The standalone solver's tolerances.
    integrator : str
        As for :class:`~exu_floatbeam.scenario.Scenario` ("auto": DOP853, Radau for the section head).
    n_stations : int or None
        Gauss-Lobatto stations (None: the basis' choice).
    gap : (float, float, float)
        The gap vector in body-frame components.
    initial_head_offset : (float, float, float)
        The start head's offset from ``eta(0)`` in the target frame's components (along T, D2, D3).
    initial_rotation_offset : (float, float, float)
        The start orientation ``R_t(0) exp([offset]x)`` (a rotation vector in the target frame's components).
    initial_velocity : (float, float, float)
        Initial global velocity of the whole body.
    roll_gain_scale : "inertia" or float
        The factor of the orientation gains (``angle_gain``, ``angular_velocity_gain``) about the target's tangent,
        the body's roll axis: "inertia" (default) the ratio of the body's inertia about its axis to that about e3
        (:func:`~exu_floatbeam.model.loads.spatial_feedback.roll_inertia_ratio`), which gives the roll the
        closed loop of the other axes; 1.0 the same gains about every axis (a real pole near
        ``-kbt / (alpha2 + alpha3)``: a stiff system for explicit integrators).
    head_feedback : {"frame", "section"}
    shape_feedback : {"modal", "nodal"}
    basis : {"free_free", "attachment", "krylov", "curvature"} or BasisFamily
        The planar basis family built for each bending plane (:mod:`~exu_floatbeam.model.spatial_basis`).
    elastic : {"linear", "exact_strain"}
    path_following : bool
        False: no feedback loads.
    """

    beam: SpatialBeamParameters = field(default_factory=paper_spatial_beam)
    substrate: SpaceCurve = None
    gains: ControlGains = field(default_factory=ControlGains)
    n_modes: int = 1
    deformation: Literal["dynamic"] | Deformation = "dynamic"
    speed: float = 0.05
    t_end: float = 100.0
    output_step: float = 0.5
    rtol: float = 1e-8
    atol: float = 1e-10
    integrator: Literal["auto", "DOP853", "RK45", "Radau", "BDF", "LSODA"] = "auto"
    n_stations: int | None = None
    gap: tuple = (0.0, 0.0, 0.0)
    initial_head_offset: tuple = (0.0, 0.0, 0.0)
    initial_rotation_offset: tuple = (0.0, 0.0, 0.0)
    initial_velocity: tuple = (0.0, 0.0, 0.0)
    roll_gain_scale: Literal["inertia"] | float = "inertia"
    head_feedback: Literal["frame", "section"] | HeadFeedback = "frame"
    shape_feedback: Literal["modal", "nodal"] | ShapeFeedback = "modal"
    basis: Literal["free_free", "attachment", "krylov", "curvature"] | BasisFamily = "free_free"
    elastic: Literal["linear", "exact_strain"] | ElasticLaw = "linear"
    path_following: bool = True

    def __post_init__(self) -> None:
        _validate.instance("beam", self.beam, SpatialBeamParameters)
        if self.substrate is None:
            object.__setattr__(self, "substrate", default_helix())
        _validate.instance("substrate", self.substrate, SpaceCurve, "SpaceCurve (exu_floatbeam.substrate.space_curves)")
        _validate.instance("gains", self.gains, ControlGains)
        integer("n_modes", self.n_modes, 1, MAX_MODES)
        for name, family in _VARIANTS.items():
            object.__setattr__(self, name, family.resolve(name, getattr(self, name)))
        self._check_variants()
        _validate.choice("integrator", self.integrator, INTEGRATORS)
        for name in ("speed", "t_end", "output_step", "rtol", "atol"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        if self.rtol < MIN_RTOL:
            raise ParameterError(f"rtol must be >= {MIN_RTOL:.3g} (100 machine epsilons), got {self.rtol!r}")
        if self.output_step > self.t_end:
            raise ParameterError(f"output_step must be <= t_end={self.t_end!r}, got {self.output_step!r}")
        if self.t_end / self.output_step > MAX_OUTPUT_TIMES:
            raise ParameterError(f"t_end / output_step = {self.t_end / self.output_step:.3g} output times, more than "
                                 f"{MAX_OUTPUT_TIMES:.0e}; raise output_step")
        if self.n_stations is not None:
            integer("n_stations", self.n_stations, 3, 100_000)
        for name in ("gap", "initial_head_offset", "initial_rotation_offset", "initial_velocity"):
            object.__setattr__(self, name, _vector3(name, getattr(self, name)))
        if not isinstance(self.path_following, bool):
            raise ParameterTypeError(f"path_following must be True or False, got {self.path_following!r}")
        if isinstance(self.roll_gain_scale, str) and self.roll_gain_scale != "inertia":
            raise ParameterError(f"roll_gain_scale must be 'inertia' or a number >= 0, got {self.roll_gain_scale!r}")
        if self.roll_gain_scale != "inertia":
            object.__setattr__(self, "roll_gain_scale", _validate.nonnegative("roll_gain_scale", self.roll_gain_scale))

    def _check_variants(self) -> None:
        if self.deformation.name != "dynamic":
            raise ParameterError(f"the spatial model integrates the full equations only, deformation='dynamic'; got "
                                 f"deformation={self.deformation.name!r} (the quasi-static deformation is the planar "
                                 f"model's)")
        for name, allowed in (("head_feedback", HEADS), ("shape_feedback", SHAPES),
                              ("elastic", ("linear", "exact_strain"))):
            variant = getattr(self, name)
            if choice_name(variant) not in allowed:
                raise ParameterError(f"the spatial model has {name} in {allowed}, got {variant.name!r} "
                                     f"({type(variant).__name__})")
        if isinstance(self.basis, Basis):
            raise ParameterError("the spatial basis is built per bending plane from a basis family; give the family "
                                 "(e.g. 'free_free' or Krylov()), not a planar Basis object")
        object.__setattr__(self, "basis", resolve_basis(self.basis))
        if self.basis.name == "custom":
            raise ParameterError("the spatial model takes a basis family, not a user's Basis object")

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
        """Output grid ``0, dt, ..., t_end`` (``t_end`` always included).

        Returns
        -------
        ndarray, shape (N,)
        """
        return Scenario.output_times(self)

    def breakpoint_times(self) -> tuple[float, ...]:
        """Times in ``(0, t_end)`` at which the target passes a curvature jump of the substrate.

        Returns
        -------
        tuple of float
        """
        return tuple(sorted(bp / self.speed for bp in self.substrate.breakpoints if 0.0 < bp / self.speed < self.t_end))

    def initial_placement(self) -> tuple[np.ndarray, np.ndarray]:
        """Start head position and orientation: ``eta(0)`` plus the offset, ``R_t(0) exp([offset]x)``.

        Returns
        -------
        head : ndarray, shape (3,)
        rotation : ndarray, shape (3, 3)
        """
        f = self.substrate.frame(self.path_parameter(0.0))
        head = f.position + f.rotation @ np.array(self.initial_head_offset)
        return head, f.rotation @ exp_so3(np.array(self.initial_rotation_offset))

    # ------------------------------------------------------------- variants
    def variant_choices(self) -> dict[str, str]:
        """The choice in every field an engine may or may not support (:data:`SPATIAL_VARIANT_FIELDS`).

        Returns
        -------
        dict of str to str
        """
        out = {name: choice_name(getattr(self, name)) for name in SPATIAL_VARIANT_FIELDS[:-1]}
        out["path_following"] = OFF_ON[self.path_following]
        return out

    def controller_options(self) -> dict:
        """The controller's choices (JSON-serializable).

        Returns
        -------
        dict
        """
        return {"basis": self.basis.to_dict(), "head_feedback": self.head_feedback.to_dict(),
                "shape_feedback": self.shape_feedback.to_dict()}

    def replace(self, **changes) -> SpatialScenario:
        """A copy with some fields changed (``dataclasses.replace``).

        Parameters
        ----------
        **changes

        Returns
        -------
        SpatialScenario
        """
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """JSON-serializable dict with ``"model": "spatial"``; inverse :meth:`from_dict`.

        Returns
        -------
        dict
        """
        d = {"model": MODEL, **{f.name: getattr(self, f.name) for f in dataclasses.fields(self)}}
        d["beam"] = self.beam.to_dict()
        d["substrate"] = self.substrate.to_dict()
        d["gains"] = self.gains.to_dict()
        for name in (*_VARIANTS, "basis"):
            d[name] = d[name].to_dict()
        for name in ("gap", "initial_head_offset", "initial_rotation_offset", "initial_velocity"):
            d[name] = list(d[name])
        return d

    @classmethod
    def from_dict(cls, data: dict) -> SpatialScenario:
        """A SpatialScenario from :meth:`to_dict` output.

        Parameters
        ----------
        data : dict

        Returns
        -------
        SpatialScenario
        """
        if not isinstance(data, dict):
            raise ParameterTypeError(f"SpatialScenario data must be a dict, got {type(data).__name__}")
        d = dict(data)
        model = d.pop("model", MODEL)
        if model != MODEL:
            raise ParameterError(f"the dict is of a {model!r} scenario, not a spatial one")
        known_fields(cls, d, "SpatialScenario")
        if "beam" in d:
            d["beam"] = SpatialBeamParameters.from_dict(d["beam"])
        if "substrate" in d:
            d["substrate"] = space_curve_from_dict(d["substrate"])
        if "gains" in d:
            d["gains"] = ControlGains.from_dict(d["gains"])
        return cls(**d)


def default_helix() -> Helix:
    """The spatial scenario's default substrate: one turn of a helix of radius 3 and pitch 4 about the z axis.

    Its frame keeps ``D2`` on the principal normal (toward the axis: ``twist_rate`` = the helix's torsion), the
    frame of a body wound around a cylinder. The curvature 0.32 and the torsion 0.068 are of the order of the
    planar paper path's largest curvature (0.2).

    Returns
    -------
    Helix
    """
    radius, pitch = 3.0, 4.0
    rise = pitch / (2.0 * math.pi)
    return Helix(radius=radius, pitch=pitch, turns=1.0, twist_rate=rise / (radius ** 2 + rise ** 2))


def spatial_scenario(**overrides: Any) -> SpatialScenario:
    """The recommended spatial case: the paper's beam (circular section) following a helix, fields overridable.

    The beam of :func:`~exu_floatbeam.model.spatial_beam.paper_spatial_beam`, the helix of
    :func:`default_helix`, the paper's gains, n = 2 modes per field, the dynamic deformation, the head at the
    frame, the modal springs, speed 0.05, 100 time units (a quarter turn).

    Parameters
    ----------
    **overrides
        SpatialScenario fields to change.

    Returns
    -------
    SpatialScenario
    """
    known = {f.name for f in dataclasses.fields(SpatialScenario)}
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ParameterError(f"spatial_scenario got unknown fields {unknown}; known fields: {sorted(known)}")
    return SpatialScenario(**{"beam": paper_spatial_beam(), "substrate": default_helix(), "n_modes": 2, **overrides})


def spatial_from_planar(scenario: Scenario, *, second_moment_3: float | None = None,
                        torsion_constant: float | None = None, **overrides: Any) -> SpatialScenario:
    """The planar scenario lifted into space: its substrate in the plane z = 0, its motion an exact special case.

    The beam gets a second bending plane and torsion (:class:`SpatialBeamParameters`, defaults as there); the
    substrate becomes an :class:`~exu_floatbeam.substrate.space_curves.EmbeddedPlanarCurve`; the gap, the head
    offset and the angle offset gain a zero out-of-plane part. On it the spatial model's motion stays in the
    plane and equals the planar model's (tests/unit/test_spatial_engine.py).

    Parameters
    ----------
    scenario : Scenario
        A planar scenario with the paper's controller (``orientation_target="head_tangent"``, no curvature
        feedforward, no springs' reaction) and no environment loads, ``deformation="dynamic"``.
    second_moment_3, torsion_constant : float, optional
        Of :class:`SpatialBeamParameters`.
    **overrides
        SpatialScenario fields to change.

    Returns
    -------
    SpatialScenario
    """
    from .substrate.space_curves import EmbeddedPlanarCurve

    _validate.instance("scenario", scenario, Scenario)
    extra = [name for name, on in (("orientation_target", scenario.orientation_target != "head_tangent"),
                                   ("curvature_feedforward", scenario.curvature_feedforward > 0.0),
                                   ("spring_reaction", scenario.spring_reaction),
                                   ("environment loads", bool(scenario.environment_loads()))) if on]
    if extra:
        raise ParameterError(f"the spatial model has the paper's controller without environment loads; the planar "
                             f"scenario has {', '.join(extra)}")
    beam = SpatialBeamParameters(planar=scenario.beam, second_moment_3=second_moment_3,
                                 torsion_constant=torsion_constant)
    (g1, g2), (along, across) = scenario.gap, scenario.initial_head_offset
    fields = dict(beam=beam, substrate=EmbeddedPlanarCurve(curve=scenario.substrate), gains=scenario.gains,
                  n_modes=scenario.n_modes, deformation=scenario.deformation, speed=scenario.speed,
                  t_end=scenario.t_end, output_step=scenario.output_step, rtol=scenario.rtol, atol=scenario.atol,
                  integrator=scenario.integrator, n_stations=scenario.n_stations, gap=(g1, g2, 0.0),
                  initial_head_offset=(along, across, 0.0), initial_rotation_offset=(0.0, 0.0,
                                                                                     scenario.initial_angle_offset),
                  initial_velocity=(*scenario.initial_velocity, 0.0), head_feedback=scenario.head_feedback,
                  shape_feedback=scenario.shape_feedback, basis=scenario.basis, elastic=scenario.elastic,
                  path_following=scenario.path_following)
    return SpatialScenario(**{**fields, **overrides})


def scenario_from_dict(data: dict) -> Scenario | SpatialScenario:
    """A planar :class:`~exu_floatbeam.scenario.Scenario` or a :class:`SpatialScenario` from its ``to_dict()``.

    Parameters
    ----------
    data : dict
        With ``"model": "spatial"`` for a spatial scenario.

    Returns
    -------
    Scenario or SpatialScenario
    """
    if isinstance(data, dict) and data.get("model") == MODEL:
        return SpatialScenario.from_dict(data)
    return Scenario.from_dict(data)


def is_spatial(scenario) -> bool:
    """True for a :class:`SpatialScenario`.

    Parameters
    ----------
    scenario : object

    Returns
    -------
    bool
    """
    return isinstance(scenario, SpatialScenario)

