"""Issue 10, item 3, candidate (c): the body as k FFRF substructures joined rigidly at their ends, measured.

The chain: k ``ObjectFFRFreducedOrder`` bodies, each a free-free Timoshenko segment of length 1/k (tail segment
first), joined at their ends by an ``ObjectJointGeneric`` that locks the planar coordinates (x, y and the
rotation about z) of two ``MarkerSuperElementRigid`` markers on the adjacent end sections. The loads are those
of ``validation/fine_beam_comparison.py``: the head PD on the last segment's head section
(``head_feedback="section"``, symbolic, C++-side) and the nodal springs on every segment's station axis points
(``shape_feedback="nodal"``, the C++-side hold), with the same spring weight per material point as the single
body (the segment's Gauss-Lobatto weights times its length). Compared with the 64-element
``ObjectBeamGeometricallyExact2D`` mesh (``validation/_reference_beam.py``) from the 0.02/0.03 start over
t in [0, 30]: the max position error of the tail, middle and head axis points.

**Units of a segment.** The package's numbers are those of a beam of length 1 (length l, force kAG, time
t_bar = l sqrt(rho / (kG))). A segment of length l/k of the same material has, in its own units (length l/k,
time t_bar/k, force kAG), alpha1 = E/(kG) unchanged and alpha2_s = I/(A (l/k)^2) = k^2 alpha2
(``dataclasses.replace(beam, length=beam.length / k)``). Its body (stations X_s in [0, 1], fields, Kbar_s) is
built in those units and converted to the chain's (the beam's) units by :func:`scaled_body`: lengths and
displacement fields times 1/k (the section radius sqrt(alpha2_s)/k = sqrt(alpha2), the rotation field psi is
dimensionless and unchanged), masses times 1/k; so with the same amplitudes q the strains are unchanged, the
curvature psi' gains a factor k, and the strain energy
(1/2) int_0^(1/k) (alpha1 eps^2 + gamma^2 + alpha1 alpha2 kappa^2) dx = (1/k) U_s(q), the kinetic energy
(1/k^3) T_s(q_dot): Kbar = Kbar_s / k, M_ff = M_ff,s / k^3, the elastic force of any law times 1/k
(:class:`ScaledElasticForce`), the frequencies k omega_s (a segment's time unit is t_bar/k).
``tests/cross_validation/test_segments.py`` checks it: a single scaled segment's Exudyn eigenvalues are k times
the analytic free-free frequencies of the short beam, a two-segment chain's lowest free-free bending
frequencies converge to the whole beam's, and the k = 1 chain reproduces the package's own Exudyn run.

    .venv/bin/python -m validation.segments_trial [--publish]     # about 20 min, one process
    .venv/bin/python -m validation.segments_trial --fast          # t in [0, 3], k <= 2, n <= 2, 16 elements
    .venv/bin/python -m validation.segments_trial --render results/validation/segments_trial.json --publish

(the raw results of a run go to results/validation/segments_trial.json; ``--render`` rewrites the markdown
from them without running again).
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

import exu_floatbeam as fb
from exu_floatbeam._validate import instance, integer
from exu_floatbeam.errors import ParameterError
from exu_floatbeam.exudyn_model import add_path_following, integrate
from exu_floatbeam.exudyn_model.body import add_floating_body
from exu_floatbeam.exudyn_model.options import HOLD_TOLERANCE
from exu_floatbeam.exudyn_model.shape_hold import HOLD_ADAPTERS, hold_schedule
from exu_floatbeam.model.basis import BasisFamily
from exu_floatbeam.model.body import FloatingBody, axis_shape_rows, make_body, rotation
from exu_floatbeam.model.elastic import ElasticForce, ElasticLaw
from exu_floatbeam.model.loads.feedback import FeedbackLoads
from validation._common import out_dir, parser, report, write_text
from validation._reference_beam import simulate_reference
from validation.fine_beam_comparison import POINTS, axis_errors, scenario

START = (0.02, 0.03)                 # head offset from the path, angle offset [rad]
IMPLICIT_STEP = 0.0025               # the step at which the single body's Exudyn run keeps its accuracy
SEGMENTS = (1, 2, 3, 4)
MODES = (1, 2, 4)
ELASTIC = ("linear", "exact_strain")
JOINTS = "joint_attachment"
"""Per-segment basis of the extra rows: the free-free modes plus the inertia-relief attachment fields of a force
and a moment where a segment is loaded by a joint or the head PD (``Attachment(points=...)`` at X_s = 1 on every
segment, also at X_s = 0 on all but the tail segment): free-interface component mode synthesis. At the free
tail no fields are added (the single body's Attachment(points=(0, 1)) with linear elasticity is 0.2 off the mesh
at t = 3, with the tail far off)."""
JOINTS_TAIL = "joint_attachment+tail"
"""As :data:`JOINTS` with what the single body's krylov basis found at the free tail: 2n axial modes per segment
and, on the tail segment, the free tail's axial end slope field (``free_end_axial``)."""
# (label, basis, elastic, k, n): the single body's best variant (k = 1), and the extra chains
BEST_SINGLE = tuple(("krylov", "krylov", "exact_strain", 1, n) for n in (1, 2, 4, 8))
EXTRA = (tuple((JOINTS, JOINTS, "exact_strain", k, 1) for k in (2, 3, 4)) + ((JOINTS, JOINTS, "exact_strain", 2, 2),)
         + ((JOINTS, JOINTS, "linear", 2, 1),)
         + tuple((JOINTS_TAIL, JOINTS_TAIL, "exact_strain", k, 1) for k in (2, 3, 4)))
PUBLISHED = {("free_free", "linear", 1): 1.29e-2, ("free_free", "linear", 2): 1.54e-2,
             ("free_free", "linear", 4): 1.22e-2, ("free_free", "exact_strain", 1): 1.25e-2,
             ("free_free", "exact_strain", 2): 1.54e-2, ("free_free", "exact_strain", 4): 1.22e-2,
             ("krylov", "exact_strain", 1): 9.58e-4, ("krylov", "exact_strain", 2): 5.03e-4,
             ("krylov", "exact_strain", 4): 2.51e-4, ("krylov", "exact_strain", 8): 5.04e-5}
"""The single body's published max errors (validation/out/fine_beam_comparison.md, 0.02/0.03 start; the
standalone solver's, which the Exudyn engine at h = 0.0025 matches to the digits shown for n = 4)."""


def segment_family(basis, j: int, k: int) -> BasisFamily:
    """The basis family of segment ``j`` (0: the tail) of ``k``.

    Parameters
    ----------
    basis : str or BasisFamily
        A family for every segment, or :data:`JOINTS` (:data:`JOINTS_TAIL`): the attachment fields at the
        segment's loaded ends (and the tail's axial end slope).
    j, k : int

    Returns
    -------
    BasisFamily
    """
    if isinstance(basis, str) and basis == JOINTS:
        return fb.Attachment(points=(1.0,) if j == 0 else (0.0, 1.0))
    if isinstance(basis, str) and basis == JOINTS_TAIL:
        if j == 0:
            return fb.Attachment(points=(1.0,), axial_modes=2, free_end_axial=True)
        return fb.Attachment(points=(0.0, 1.0), axial_modes=2)
    return BasisFamily.resolve("basis", basis)


def segment_beam(beam: fb.BeamParameters, k: int) -> fb.BeamParameters:
    """The beam of one of ``k`` equal segments: the same section and material, length ``beam.length / k``.

    Parameters
    ----------
    beam : BeamParameters
    k : int
        Number of segments (>= 1).

    Returns
    -------
    BeamParameters
        Its ``alpha1`` is the beam's, its ``alpha2`` ``k**2`` times the beam's.
    """
    instance("beam", beam, fb.BeamParameters)
    return dataclasses.replace(beam, length=beam.length / integer("k", k, 1))


def scaled_body(body: FloatingBody, k: int) -> FloatingBody:
    """A segment's body (built in its own units) in the units of the whole beam, ``k`` times longer.

    Lengths, the point cloud and the displacement fields scale by 1/k, masses by 1/k (module docstring); the
    stations become the frame-relative ``1 + (X_s - 1)/k``, so that ``stations - 1`` is the axis points'
    offset from the frame origin (the segment's head end), as the FFRF builder reads it.

    Parameters
    ----------
    body : FloatingBody
        Built with :func:`~exu_floatbeam.model.body.make_body` for :func:`segment_beam` ``(beam, k)``.
    k : int

    Returns
    -------
    FloatingBody
        Its ``beam`` and ``basis`` stay the segment's (in the segment's units); its ``stiffness`` is
        ``Kbar_s / k``.
    """
    instance("body", body, FloatingBody)
    s = 1.0 / integer("k", k, 1)
    return dataclasses.replace(
        body, stations=1.0 + s * (body.stations - 1.0), weights=s * body.weights, radius=s * body.radius,
        point_mass=s * body.point_mass, local_positions=s * body.local_positions, shapes=s * body.shapes,
        axis_shapes=s * body.axis_shapes, head_shape=s * body.head_shape, stiffness=s * body.stiffness,
        mass=s * body.mass, first_moment=s ** 2 * body.first_moment, shape_sum=s ** 2 * body.shape_sum,
        modal_mass=s ** 3 * body.modal_mass, inertia0=s ** 3 * body.inertia0, h0=s ** 3 * body.h0,
        g0=s ** 3 * body.g0, gyro=s ** 3 * body.gyro)


class ScaledElasticForce(ElasticForce):
    """An elastic law bound in a segment's units, in the whole beam's: forces, energy and stiffness times ``factor``.

    Parameters
    ----------
    inner : ElasticForce
        Bound to the segment's body in its own units.
    factor : float
        ``1/k`` (the strain energy of the same amplitudes in the beam's units, module docstring).
    """

    def __init__(self, inner: ElasticForce, factor: float):
        self.inner, self.factor = instance("inner", inner, ElasticForce), float(factor)
        self.stiffness = self.factor * np.asarray(inner.stiffness, dtype=float)
        self.linear = inner.linear

    def force(self, q: np.ndarray) -> np.ndarray:
        """``factor`` times the inner law's force.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        ndarray, shape (m,)
        """
        return self.factor * self.inner.force(q)

    def energy(self, q: np.ndarray) -> float:
        """``factor`` times the inner law's energy.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        float
        """
        return self.factor * self.inner.energy(q)


@dataclass(frozen=True)
class Chain:
    """What :func:`add_chain` added.

    Attributes
    ----------
    k : int
    segments : tuple of FloatBeamItems
        Tail segment first; the last one carries the head (X = 1).
    bases : tuple of Basis
        Each segment's basis, in the segment's units (its fields at X_s in [0, 1]).
    joints : tuple of int
        The ``ObjectJointGeneric`` between segment j (its head end) and j + 1 (its tail end).
    joint_markers : tuple of (int, int)
        Their ``MarkerSuperElementRigid`` pairs.
    """

    k: int
    segments: tuple
    bases: tuple
    joints: tuple
    joint_markers: tuple

    @property
    def n_coordinates(self) -> int:
        """Planar coordinates of all bodies, ``k (3 + m)``."""
        return sum(s.body.n_coordinates for s in self.segments)

    @property
    def n_dof(self) -> int:
        """Degrees of freedom: the coordinates less the 3 joint constraints per joint."""
        return self.n_coordinates - 3 * len(self.joints)

    def points(self, mbs, x) -> np.ndarray:
        """Global positions of the axis material points ``x`` (of the whole beam, in [0, 1]) now.

        Parameters
        ----------
        mbs : exudyn.MainSystem
        x : array_like, shape (p,)

        Returns
        -------
        ndarray, shape (p, 2)
        """
        states = [s.coordinates(mbs)[0] for s in self.segments]
        return self.points_of(states, x)

    def points_of(self, states, x) -> np.ndarray:
        """Global positions of the axis points ``x`` from the segments' coordinates ``states``.

        Parameters
        ----------
        states : sequence of ndarray
            ``zeta_j = (d1, d2, theta, q)`` of every segment, tail first.
        x : array_like, shape (p,)
            Material coordinates of the whole beam; a joint point belongs to the segment ahead of it.

        Returns
        -------
        ndarray, shape (p, 2)
        """
        x = np.asarray(x, dtype=float)
        out = np.empty((len(x), 2))
        for i, xi in enumerate(x):
            j = min(int(np.floor(xi * self.k)), self.k - 1)
            local = xi * self.k - j                       # X_s of the segment
            zeta = states[j]
            shape = axis_shape_rows(self.bases[j], np.array([local]))[0] / self.k
            ubar = np.array([(local - 1.0) / self.k, 0.0]) + shape @ zeta[3:]
            out[i] = zeta[:2] + rotation(zeta[2]) @ ubar
        return out


def add_chain(mbs, beam: fb.BeamParameters, k: int, basis="free_free", n_modes: int = 1, *, head=(0.0, 0.0),
              angle: float = 0.0, elastic="linear", n_stations: int | None = None) -> Chain:
    """Add the beam as ``k`` FFRF segments joined rigidly at their ends, straight and at rest.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    beam : BeamParameters
        The whole beam (length 1 in its units).
    k : int
        Segments (>= 1); k = 1 is the package's single body.
    basis : str or BasisFamily
        Each segment's basis family (``"free_free"``, ``"krylov"``, ...), built for :func:`segment_beam`, or
        :data:`JOINTS` (:func:`segment_family`).
    n_modes : int
        Modes per field of each segment.
    head : (float, float)
        The head's (X = 1) initial position.
    angle : float
        Initial angle [rad]: the body lies along ``-(cos angle, sin angle)`` behind the head.
    elastic : str or ElasticLaw
        Each segment's elastic law (bound in the segment's units and scaled by :class:`ScaledElasticForce`).
    n_stations : int, optional
        Gauss-Lobatto stations per segment (default the basis').

    Returns
    -------
    Chain
    """
    k = integer("k", k, 1)
    families = [segment_family(basis, j, k) for j in range(k)]
    law = ElasticLaw.resolve("elastic", elastic)
    short = segment_beam(beam, k)
    e1 = np.array([np.cos(angle), np.sin(angle)])
    head = np.asarray(head, dtype=float)
    segments, bases = [], []
    for j in range(k):
        b = families[j].build(short, n_modes)
        own = make_body(short, b, n_stations=n_stations)
        body = scaled_body(own, k)
        force = ScaledElasticForce(law.bind(own), 1.0 / k)
        origin = head + ((j + 1) / k - 1.0) * e1              # the segment's head end
        segments.append(add_floating_body(mbs, body, force, position=origin, angle=angle))
        bases.append(b)
    joints, markers = [], []
    for a, b in zip(segments[:-1], segments[1:]):
        n_a, n_b = len(a.body.stations), len(b.body.stations)
        # the end sections' two cloud points (X2 = -r, +r): rows -r (0..N-1) and +r (N..2N-1)
        m_a = mbs.AddMarker(eii.MarkerSuperElementRigid(bodyNumber=a.object, meshNodeNumbers=[n_a - 1, 2 * n_a - 1],
                                                        weightingFactors=[0.5, 0.5], useAlternativeApproach=False,
                                                        visualization=eii.VMarkerSuperElementRigid(show=False)))
        m_b = mbs.AddMarker(eii.MarkerSuperElementRigid(bodyNumber=b.object, meshNodeNumbers=[0, n_b],
                                                        weightingFactors=[0.5, 0.5], useAlternativeApproach=False,
                                                        visualization=eii.VMarkerSuperElementRigid(show=False)))
        joints.append(mbs.AddObject(eii.ObjectJointGeneric(markerNumbers=[m_a, m_b], constrainedAxes=[1, 1, 0, 0, 0, 1],
                                                           visualization=eii.VObjectJointGeneric(show=False))))
        markers.append((m_a, m_b))
    return Chain(k=k, segments=tuple(segments), bases=tuple(bases), joints=tuple(joints), joint_markers=tuple(markers))


def add_chain_following(mbs, chain: Chain, sc: fb.Scenario) -> tuple:
    """The loads of ``sc`` on the chain: the head PD on the last segment, the nodal springs on every segment.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    chain : Chain
    sc : Scenario
        ``head_feedback="section"``, ``shape_feedback="nodal"``.

    Returns
    -------
    tuple
        The head segment's ``PathFollowingItems`` first, then the other segments' spring holds (tail first):
        objects with ``check(t)`` for :func:`~exu_floatbeam.exudyn_model.integrate`'s ``watch``.
    """
    if (sc.head_feedback, sc.shape_feedback) != ("section", "nodal"):
        raise ParameterError(f"the chain takes the material-point loads head_feedback='section', "
                             f"shape_feedback='nodal'; got {sc.head_feedback!r}, {sc.shape_feedback!r}")
    head = add_path_following(mbs, chain.segments[-1], sc.substrate, sc.gains, sc.speed, head_feedback="section",
                              shape_feedback="nodal", closest_points="hold")
    holds = []
    for items in chain.segments[:-1]:
        feedback = FeedbackLoads(items.body, sc.substrate, sc.gains, sc.speed, head_feedback=sc.head_feedback,
                                 shape_feedback=sc.shape_feedback)
        holds.append(HOLD_ADAPTERS["nodal"](mbs, items, feedback, hold_schedule(feedback, HOLD_TOLERANCE)))
    return (head, *holds)


def simulate_chain(sc: fb.Scenario, k: int, basis="free_free", n_modes: int = 1, elastic="linear", *,
                   implicit_step: float = IMPLICIT_STEP) -> dict:
    """Run ``sc`` on a ``k``-segment chain in Exudyn (generalized-alpha at ``implicit_step``).

    Parameters
    ----------
    sc : Scenario
        Start, substrate, gains, output grid (its ``n_modes``, ``basis`` and ``elastic`` are not used).
    k, basis, n_modes, elastic
        See :func:`add_chain`.
    implicit_step : float

    Returns
    -------
    dict
        ``t`` (N,), ``points`` (N, 3, 2) the tail, middle and head axis points, ``wall`` (seconds in the
        solver), ``coordinates`` and ``dof`` of the chain, ``joint_gap`` the largest position and angle
        mismatch of the joint sections at the output times.
    """
    container = exu.SystemContainer()
    mbs = container.AddSystem()
    head, angle = sc.initial_placement()
    chain = add_chain(mbs, sc.beam, k, basis, n_modes, head=head, angle=angle, elastic=elastic,
                      n_stations=sc.n_stations)
    loads = add_chain_following(mbs, chain, sc)
    mbs.Assemble()
    t_eval = sc.output_times()
    samples = [_sample(mbs, chain)]
    start = time.perf_counter()
    integrate(mbs, chain.segments[-1], t_eval, solver="GeneralizedAlpha", implicit_step=implicit_step,
              breakpoints=sc.breakpoint_times(), watch=tuple(getattr(x, "hold", x) for x in loads),
              progress=lambda t: samples.append(_sample(mbs, chain)))
    wall = time.perf_counter() - start
    points = np.array([s[0] for s in samples])
    gaps = np.array([s[1] for s in samples])
    return {"t": t_eval, "points": points, "wall": wall, "coordinates": chain.n_coordinates, "dof": chain.n_dof,
            "joint_gap": gaps.max(axis=0).tolist() if gaps.size else [0.0, 0.0]}


def end_section(body: FloatingBody, zeta: np.ndarray, end: int) -> tuple[np.ndarray, float]:
    """Axis point and section angle ``theta + psi`` of a segment's end section (``end`` 0: tail, 1: head).

    Read from the section's two cloud points (X2 = -r, +r), whose e1-displacements differ by ``2 r psi``.

    Parameters
    ----------
    body : FloatingBody
        A segment's body (:func:`scaled_body`).
    zeta : ndarray, shape (3 + m,)
    end : {0, 1}

    Returns
    -------
    position : ndarray, shape (2,)
    angle : float
    """
    n = body.stations.size
    lower, upper = (0, n) if end == 0 else (n - 1, 2 * n - 1)
    points = body.point_positions(zeta)
    psi = (body.shapes[lower, 0] - body.shapes[upper, 0]) @ zeta[3:] / (2.0 * body.radius)
    return 0.5 * (points[lower] + points[upper]), float(zeta[2] + psi)


def joint_mismatch(mbs, chain: Chain) -> tuple[float, float]:
    """Largest position and section-angle difference between the adjacent end sections of the chain now.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    chain : Chain

    Returns
    -------
    position, angle : float
    """
    worst = [0.0, 0.0]
    for a, b in zip(chain.segments[:-1], chain.segments[1:]):
        pa, angle_a = end_section(a.body, a.coordinates(mbs)[0], 1)
        pb, angle_b = end_section(b.body, b.coordinates(mbs)[0], 0)
        worst = [max(worst[0], float(np.linalg.norm(pa - pb))), max(worst[1], abs(angle_a - angle_b))]
    return worst[0], worst[1]


def _sample(mbs, chain: Chain):
    return chain.points(mbs, POINTS), joint_mismatch(mbs, chain) if chain.k > 1 else (0.0, 0.0)


def errors(run: dict, ref) -> np.ndarray:
    """Position differences of the tail, middle and head against the reference, shape (N, 3).

    Parameters
    ----------
    run : dict
        From :func:`simulate_chain`.
    ref : ReferenceResult

    Returns
    -------
    ndarray, shape (N, 3)
    """
    return axis_errors(run["points"], ref)


def _row(k, n, basis, elastic, run, ref, t_end):
    err = errors(run, ref)
    return {"k": k, "n": n, "basis": basis, "elastic": elastic, "coordinates": run["coordinates"],
            "dof": run["dof"], "error": float(err.max()), "points": err.max(axis=0).tolist(),
            "wall": run["wall"], "cost": run["wall"] / t_end, "joint_gap": run["joint_gap"]}


def compute(fast: bool = False, n_elements: int = 64, progress=print) -> dict:
    """The measured table.

    Parameters
    ----------
    fast : bool
        t in [0, 3], k = 1, 2, n = 1, 2, 16 elements (a smoke run).
    n_elements : int
        Elements of the reference mesh.
    progress : callable
        Called with a line per finished run.

    Returns
    -------
    dict
    """
    t_end = 3.0 if fast else 30.0
    mesh = 16 if fast else n_elements
    segments, modes = ((1, 2), (1, 2)) if fast else (SEGMENTS, MODES)
    best = BEST_SINGLE[:1] if fast else BEST_SINGLE
    extra = EXTRA[:1] if fast else EXTRA
    variants = [("free_free", "free_free", elastic, k, n) for elastic in ELASTIC for k in segments for n in modes]
    variants += list(best) + list(extra)
    sc = scenario(*START, t_end=t_end)
    start = time.perf_counter()
    ref = simulate_reference(sc, n_elements=mesh)
    progress(f"reference mesh ({mesh} elements): {time.perf_counter() - start:.1f} s")
    rows = []
    for label, basis, elastic, k, n in variants:
        try:
            run = simulate_chain(sc, k, basis, n, elastic)
        except fb.SolverError as err:
            rows.append({"k": k, "n": n, "basis": label, "elastic": elastic, "failed": str(err)})
            progress(f"k = {k}, n = {n}, {label}/{elastic}: failed: {err}")
            continue
        rows.append(_row(k, n, label, elastic, run, ref, t_end))
        progress(_line(rows[-1]))
    return {"t_end": t_end, "n_elements": mesh, "start": START, "step": IMPLICIT_STEP, "rows": rows,
            "fast": fast}


def _line(row: dict) -> str:
    return (f"k = {row['k']}, n = {row['n']}, {row['basis']}/{row['elastic']}: {row['coordinates']} coordinates, "
            f"error {row['error']:.3e}, {row['wall']:.1f} s")


def _ok(rows):
    return [row for row in rows if "failed" not in row]


def markdown(r: dict) -> str:
    """The measurement as markdown: the table, the k = 1 check and what the numbers show.

    Parameters
    ----------
    r : dict
        From :func:`compute`.

    Returns
    -------
    str
    """
    rows = r["rows"]
    lines = ["# Candidate (c): the body as k FFRF segments joined at their ends", "",
             f"Start {tuple(r['start'])} (head offset, angle); t in [0, {r['t_end']:g}]; reference: "
             f"ObjectBeamGeometricallyExact2D, {r['n_elements']} elements. Every row: Exudyn, generalized-alpha at "
             f"h = {r['step']:g}; k segments of length 1/k, each an ObjectFFRFreducedOrder with n modes per field "
             f"of its own basis (k = 1: the package's single body), joined by ObjectJointGeneric on "
             f"MarkerSuperElementRigid of the end sections (x, y and the rotation locked). Loads: the head PD on "
             f"the last segment's head section, the nodal springs on every segment's stations. Error: max over t of "
             f"the tail, middle and head position difference. Coordinates: k (3 + m) of the bodies (dof: less the "
             f"3 constraints per joint). Joint gap: the largest position / section-angle mismatch of the joined "
             f"end sections at the output times. Wall: seconds in the solver for the whole run (one run at a "
             f"time, other jobs on the machine). {JOINTS}: the free-free modes plus the attachment fields of a "
             f"force and a moment at the segment's ends loaded by a joint or the head PD (not at the free tail); "
             f"{JOINTS_TAIL}: the same with 2n axial modes and, on the tail segment, the free tail's axial end "
             f"slope field (what the single body's krylov basis adds at the tail).",
             "",
             "| k | n | basis/elastic | coordinates (dof) | max error | tail / middle / head | wall [s] "
             "| s per unit | joint gap (pos, angle) |", "|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        if "failed" in row:
            lines.append(f"| {row['k']} | {row['n']} | {row['basis']}/{row['elastic']} | | failed | | | | |")
            continue
        gap = "" if row["k"] == 1 else f"{row['joint_gap'][0]:.0e}, {row['joint_gap'][1]:.0e}"
        lines.append(f"| {row['k']} | {row['n']} | {row['basis']}/{row['elastic']} | {row['coordinates']} "
                     f"({row['dof']}) | {row['error']:.2e} | "
                     + " / ".join(f"{v:.1e}" for v in row["points"])
                     + f" | {row['wall']:.1f} | {row['cost']:.2f} | {gap} |")
    lines += ["", "## The k = 1 check: the chain code with one segment against the published single body", "",
              "The published errors are the standalone solver's (adaptive Radau, rtol 1e-9); the rows here are "
              f"Exudyn's at h = {r['step']:g}, whose own time-step error shows where the error is small (n = 8).", "",
              "| variant | n | this run | published (fine_beam_comparison.md) |", "|---|---|---|---|"]
    for row in _ok(rows):
        published = PUBLISHED.get((row["basis"], row["elastic"], row["n"]))
        if row["k"] == 1 and published is not None:
            lines.append(f"| {row['basis']}/{row['elastic']} | {row['n']} | {row['error']:.2e} | {published:.2e} |")
    lines += ["", "## Error against coordinates (every run, fewest coordinates first)", "",
              "| coordinates | k | n | basis/elastic | max error | s per unit |", "|---|---|---|---|---|---|"]
    for row in sorted(_ok(rows), key=lambda row: (row["coordinates"], row["error"])):
        lines.append(f"| {row['coordinates']} | {row['k']} | {row['n']} | {row['basis']}/{row['elastic']} | "
                     f"{row['error']:.2e} | {row['cost']:.2f} |")
    lines += ["", "## What the numbers show", "", reading(r)]
    return "\n".join(lines) + "\n"


def reading(r: dict) -> str:
    """A paragraph read off the table: the chains against the single body at equal coordinates.

    Parameters
    ----------
    r : dict
        From :func:`compute`.

    Returns
    -------
    str
    """
    rows = _ok(r["rows"])
    chains = [row for row in rows if row["k"] > 1]
    singles = [row for row in rows if row["k"] == 1]
    if not chains or not singles:
        return "Nothing to compare (runs missing or failed)."
    text = []
    checked = [(row, PUBLISHED[row["basis"], row["elastic"], row["n"]]) for row in singles
               if (row["basis"], row["elastic"], row["n"]) in PUBLISHED]
    if checked and r["t_end"] == 30.0:
        worst = max(checked, key=lambda c: abs(c[0]["error"] / c[1] - 1.0))
        text.append(f"The k = 1 chain reproduces the published single body: the largest deviation is "
                    f"{abs(worst[0]['error'] / worst[1] - 1.0):.0%} ({worst[0]['basis']}/{worst[0]['elastic']} "
                    f"n = {worst[0]['n']}: {worst[0]['error']:.2e} against {worst[1]:.2e}).")
    for basis in dict.fromkeys(row["basis"] for row in chains):
        for elastic in ELASTIC:
            sub = [row for row in chains if (row["basis"], row["elastic"]) == (basis, elastic)]
            if sub:
                cells = ", ".join(f"k = {row['k']} n = {row['n']}: {row['error']:.1e} ({row['coordinates']})"
                                  for row in sub)
                text.append(f"Chains of {basis}/{elastic} segments (error, coordinates): {cells}.")
    winners = [row for row in chains
               if all(row["error"] < s["error"] for s in singles if s["coordinates"] <= row["coordinates"])]
    text.append(f"{len(winners)} of the {len(chains)} chains {'is' if len(winners) == 1 else 'are'} more accurate "
                f"than every single body of this table with no more coordinates"
                + (": " + ", ".join(f"k = {row['k']} n = {row['n']} {row['basis']}/{row['elastic']} "
                                    f"({row['error']:.2e}, {row['coordinates']})" for row in winners)
                   if winners else "") + ".")
    for s in sorted((row for row in singles if row["basis"] == "krylov"), key=lambda row: row["n"]):
        equal = [row for row in chains if row["coordinates"] <= s["coordinates"]]
        if not equal:
            text.append(f"No chain has as few coordinates as the single body's krylov/exact_strain n = {s['n']} "
                        f"({s['coordinates']}, {s['error']:.2e}).")
            continue
        b = min(equal, key=lambda row: row["error"])
        ratio = b["error"] / s["error"]
        text.append(f"At no more coordinates than the single body's krylov/exact_strain n = {s['n']} "
                    f"({s['coordinates']}: {s['error']:.2e}, {s['wall']:.0f} s) the best chain is k = {b['k']}, "
                    f"n = {b['n']} {b['basis']}/{b['elastic']} ({b['coordinates']}: {b['error']:.2e}, "
                    f"{b['wall']:.0f} s), {ratio:.2g}x the single body's error.")
    best = min(chains, key=lambda row: row["error"])
    best_single = min(singles, key=lambda row: row["error"])
    text.append(f"The most accurate chain overall: k = {best['k']}, n = {best['n']} {best['basis']}/"
                f"{best['elastic']}, {best['error']:.2e} with {best['coordinates']} coordinates in "
                f"{best['wall']:.0f} s;"
                f" the most accurate single body: {best_single['basis']}/{best_single['elastic']} "
                f"n = {best_single['n']}, {best_single['error']:.2e} with {best_single['coordinates']} coordinates in "
                f"{best_single['wall']:.0f} s.")
    return " ".join(text)


def main(argv=None) -> None:
    p = parser(__doc__)
    p.add_argument("--n-elements", type=int, default=64)
    p.add_argument("--fast", action="store_true")
    p.add_argument("--render", type=Path, default=None, metavar="JSON",
                   help="only rewrite the markdown from the raw results of an earlier run (segments_trial.json)")
    args = p.parse_args(argv)
    folder = out_dir(args)
    if args.render is not None:
        result = json.loads(args.render.read_text())
    else:
        result = compute(fast=args.fast, n_elements=args.n_elements)
        print(f"wrote {write_text('segments_trial.json', json.dumps(result, indent=1))}")
    report({"segments_trial.md": markdown(result)}, folder)


if __name__ == "__main__":
    main()
