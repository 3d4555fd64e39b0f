"""Peer benchmark: the reduced model against PyElastica's Cosserat rod at equal accuracy (issue 21's case).

The case: the physical feedback (``head_feedback="section"``, ``shape_feedback="nodal"``), the head started
0.02 off the paper's path and turned by 0.03 rad, t in [0, 30]. Error = max over the output times (step 0.5)
and over the tail, middle and head axis points (X1 = 0, 0.5, 1) of the position difference to the package's
converged geometrically exact reference (Exudyn ``ObjectBeamGeometricallyExact2D``, 128 quadratic elements,
``validation/_lib/reference_beam.py``; the 64-element mesh's distance to it is printed as the reference's own
accuracy). The reference is computed once and cached (``--cache-dir``, default the user cache folder).

PyElastica's side (``pip install -e ".[peer]"``) is the same beam and the same controller on a Cosserat rod:

* the beam of :func:`exu_floatbeam.paper_beam` (nondimensional): unit length, mass per length 1,
  EA = alpha1, GA = 1 (shear correction included), EI = alpha1 alpha2, rotary inertia per length alpha2;
  straight and at rest at the start, placed as the package places it (``Scenario.initial_placement``);
* (10a) a PD force on the head node, ``kd (eta(s) - x_h) + kbd (s_dot eta'(s) - v_h)``, and (10b) a PD torque
  on the head element, ``kt (theta_eta(s) - phi_h) + kbt (s_dot dtheta_eta/ds - phi_h_dot)``, s = speed * t,
  with ``phi_h`` the head section's angle extrapolated from the directors d3 of the two head elements
  (:data:`HEAD_SECTION`: the head element's own angle lies h/2 from the section and costs first-order
  convergence);
* (10c, nodal) a spring ``kb l_i (eta(s_bar(x_i)) - x_i)`` at every node toward its closest substrate point
  (the package's ``Curve.project``), ``l_i`` the nodes' length shares (h/2 at the ends, h inside);
* the rate terms of the head PD, ``-kbd v_h`` and ``-kbt phi_h_dot``, act on the head node's mass ``h/2`` and on
  the head element's rotary inertia ``alpha2 h``: poles near ``-kbt / (alpha2 h)`` (-3e5 at 64 elements) that
  no explicit step resolves. They are integrated exactly over each step (a PyElastica damper, like its
  ``AnalyticalLinearDamper``) with the rest of the step's acceleration held fixed, so that the step is set by
  the rod's elastic waves as in any PyElastica run;
* PyElastica's position Verlet at a fixed step; for each resolution the largest stable step is found by
  halving from 0.05 (stable: the run stays finite and within 0.1 of the reference).

Two constitutive laws: PyElastica's stock ``CosseratRod`` (it divides the internal force by the stretch e,
the couple by the cube of the Voronoi dilatation and the rotary inertia by e: an incompressible rod, another
beam than the Simo-Reissner beam of the reference and the package), and the Simo-Reissner linear law
(``SimoReissnerRod`` below: the same discrete strains, without those factors), registered with PyElastica's
``enable_block_supports``.

The package: ``fb.simulate(scenario)`` with ``basis="krylov"``, ``elastic="exact_strain"``, n = 2, 4, 8 at its
default tolerances (the standalone engine's choice by accuracy, ``exu_floatbeam.galerkin.tolerances``: here
rtol 1e-3 and atol 1e-5 for n <= 4, 2.5e-6 for n = 8), at rtol 1e-8 and atol 1e-10 (tight: the former
defaults) and at rtol 1e-3 with atol 1e-5 for every n, and the paper's model (free_free/linear) n = 8 at its
default for scale. Wall times are
warm (each code runs the case once first, to compile) and the minimum of ``--repeat`` runs, measured around
the whole call (set-up included). The table prints code, model,
wall and error; then the speed ratio at equal accuracy: the package's fastest run with error <= 3e-4 against
PyElastica's fastest, and at other error levels from the log-log interpolated Pareto fronts (cheapest wall
for a given error) of both codes.

    python bench/bench_vs_pyelastica.py [--repeat 2] [--json FILE] [--cache-dir DIR]   # ~5 min, 2 cores
    python bench/bench_vs_pyelastica.py --fast                                           # smoke run, ~1 min

``--fast``: t in [0, 5], a 32-element reference, PyElastica at 8, 16, 32 elements, the package at n = 2.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import exu_floatbeam as fb

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:   # the reference mesh lives in the repository's validation/, not in the package
    sys.path.insert(0, str(ROOT))

START = (0.02, 0.03)            # head offset along the normal, angle offset [rad]
POINTS = np.array([0.0, 0.5, 1.0])
OUTPUT_STEP = 0.5
FIRST_STEP = 0.05               # PyElastica: the step halving starts here (divides OUTPUT_STEP)
STABLE_ERROR = 0.1              # a PyElastica run farther than this from the reference counts as unstable
EQUAL_ACCURACY = 3e-4           # the issue's error level for the speed ratio
LEVELS = (2e-3, 1e-3, 5e-4, 3e-4, 2e-4, 1e-4)


@dataclass(frozen=True)
class Settings:
    """What one benchmark run covers.

    Attributes
    ----------
    t_end : float
        End time (nondimensional).
    reference_elements, reference_check_elements : int
        Elements of the reference mesh and of the coarser mesh whose distance to it is printed.
    rod_elements : tuple of int
        PyElastica resolutions.
    package_runs : tuple of (str, str, int, float or None, float or None)
        (basis, elastic, n, rtol, atol) of the package runs; None: the package's default.
    confirm_step : bool
        Also run PyElastica at half the largest stable step (shows the step does not set the error).
    """

    t_end: float
    reference_elements: int
    reference_check_elements: int
    rod_elements: tuple
    package_runs: tuple
    confirm_step: bool


_TOLERANCES = ((None, None), (1e-8, 1e-10), (1e-3, 1e-5))
_ACCURATE = tuple(("krylov", "exact_strain", n, *tol) for n in (2, 4, 8) for tol in _TOLERANCES)
FULL = Settings(t_end=30.0, reference_elements=128, reference_check_elements=64, rod_elements=(16, 32, 64, 128),
                package_runs=_ACCURATE + (("free_free", "linear", 8, None, None),), confirm_step=True)
FAST = Settings(t_end=5.0, reference_elements=32, reference_check_elements=16, rod_elements=(8, 16, 32),
                package_runs=(("krylov", "exact_strain", 2, None, None), ("krylov", "exact_strain", 2, 1e-3, 1e-5)),
                confirm_step=False)


def case(t_end: float, **changes) -> fb.Scenario:
    """The issue's scenario (the reduced-model fields default to the package's).

    Parameters
    ----------
    t_end : float
    **changes
        Further Scenario fields (basis, elastic, n_modes, rtol).

    Returns
    -------
    Scenario
    """
    return fb.paper_scenario(deformation="dynamic", t_end=t_end, output_step=OUTPUT_STEP, head_feedback="section",
                             shape_feedback="nodal", initial_head_offset=(0.0, START[0]),
                             initial_angle_offset=START[1], **changes)


def max_error(points: np.ndarray, reference) -> float:
    """Max over the output times and the tail/middle/head of the position difference.

    Parameters
    ----------
    points : ndarray, shape (T, 3, 2)
        Tail, middle and head positions at the reference's output times.
    reference : Reference

    Returns
    -------
    float
    """
    return float(np.linalg.norm(points - reference.points, axis=2).max())


# ------------------------------------------------------------------------------------------------ reference
@dataclass(frozen=True)
class Reference:
    """The reference solution: tail, middle and head positions, shape (T, 3, 2), at the times t, shape (T,)."""

    t: np.ndarray
    points: np.ndarray
    n_elements: int
    wall_time: float


def default_cache_dir() -> Path:
    """``$XDG_CACHE_HOME`` (or ``~/.cache``) ``/exu_floatbeam/bench_vs_pyelastica``; the temp folder if unusable.

    Returns
    -------
    pathlib.Path
    """
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    folder = base / "exu_floatbeam" / "bench_vs_pyelastica"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        if os.access(folder, os.W_OK):
            return folder
    except OSError:
        pass
    folder = Path(tempfile.gettempdir()) / "exu_floatbeam_bench_vs_pyelastica"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def reference(scenario: fb.Scenario, n_elements: int, cache_dir: Path) -> Reference:
    """The reference mesh's run of ``scenario``, from the cache or computed (and then cached).

    The cache key is the scenario, the mesh, the reference's default step and the Exudyn version.

    Parameters
    ----------
    scenario : Scenario
    n_elements : int
    cache_dir : pathlib.Path

    Returns
    -------
    Reference
    """
    import exudyn

    from validation._lib.reference_beam import DEFAULT_STEP, simulate_reference

    key = json.dumps({"scenario": scenario.to_dict(), "n_elements": n_elements, "step": DEFAULT_STEP["implicit"],
                      "exudyn": exudyn.__version__}, sort_keys=True, default=str)
    path = Path(cache_dir) / f"reference_{n_elements}_{hashlib.sha256(key.encode()).hexdigest()[:16]}.npz"
    if path.exists():
        with np.load(path) as data:
            if str(data["key"]) == key:
                return Reference(data["t"], data["points"], n_elements, float(data["wall_time"]))
    print(f"computing the {n_elements}-element reference (once; cached in {cache_dir}) ...", flush=True)
    ref = simulate_reference(scenario, n_elements=n_elements)
    out = Reference(ref.t, np.stack([ref.tail, ref.middle, ref.head], axis=1), n_elements, ref.wall_time)
    handle, scratch = tempfile.mkstemp(dir=path.parent, prefix=path.stem, suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as f:
            np.savez(f, t=out.t, points=out.points, wall_time=out.wall_time, key=np.array(key))
        os.replace(scratch, path)        # atomic: a reader never sees half a file
    except BaseException:
        Path(scratch).unlink(missing_ok=True)
        raise
    return out


# ------------------------------------------------------------------------------------------------ package
@dataclass
class Run:
    """One timed run: code, model label, resolution, wall time [s], error (nondimensional)."""

    code: str
    model: str
    label: str
    wall: float
    error: float
    details: dict = field(default_factory=dict)


def package_run(settings: Settings, ref: Reference, basis: str, elastic: str, n: int, rtol, atol,
                repeat: int) -> Run:
    """``fb.simulate`` of the case, warm (the first run compiles), the fastest of ``repeat`` runs.

    Parameters
    ----------
    settings : Settings
    ref : Reference
    basis, elastic : str
    n : int
    rtol, atol : float or None
        None: the package's default.
    repeat : int

    Returns
    -------
    Run
    """
    tolerances = {name: value for name, value in (("rtol", rtol), ("atol", atol)) if value is not None}
    sc = case(settings.t_end, basis=basis, elastic=elastic, n_modes=n, **tolerances)
    fb.simulate(sc.replace(t_end=1.0))          # compile or load the kernels of this variant
    walls = []
    for _ in range(repeat):
        start = time.perf_counter()
        sol = fb.simulate(sc)
        walls.append(time.perf_counter() - start)
    points = np.stack([sol.centerline(t, POINTS) for t in ref.t])
    used = f"rtol {sol.info.rtol:g}, atol {sol.info.atol:g}"       # what ran (None: the engine's default)
    label = f"default tolerances ({used})" if not tolerances else used
    details = {"coordinates": sol.body.n_coordinates, "rtol": sol.info.rtol, "atol": sol.info.atol, "n": n,
               "integration_wall": sol.wall_time, **{k: v for k, v in sol.info.details.items()
                                                     if isinstance(v, (int, float, str))}}
    return Run("exu_floatbeam", f"{basis}/{elastic} n = {n}", label, min(walls), max_error(points, ref), details)


# ------------------------------------------------------------------------------------------------ PyElastica
def _pyelastica():
    """PyElastica's modules, or a clear error naming the extra that installs it."""
    try:
        import elastica
    except ImportError as err:
        raise SystemExit('PyElastica is not installed: pip install -e ".[peer]"') from err
    return elastica


def _rod_classes():
    """The Simo-Reissner rod type and its memory block (defined on first use: PyElastica is optional)."""
    import numba
    from elastica import CosseratRod
    from elastica.memory_block.memory_block_rod import MemoryBlockCosseratRod

    @numba.njit(cache=True)
    def simo_reissner_loads(x, q, rest_lengths, rest_voronoi, shear, bend, rest_sigma, rest_kappa, inertia, omega,
                            forces, torques, stress, couple):
        """Internal nodal forces and element torques of the linear Simo-Reissner law on a discrete rod.

        Strains as PyElastica defines them: sigma_k = Q_k (x_{k+1} - x_k) / l_k - d3 (material frame),
        kappa_v = log(Q_{v+1} Q_v^T) / l_v (Voronoi points); stress n = S (sigma - sigma0), couple
        m = B (kappa - kappa0). Forces: the difference of Q^T n over the elements. Torques (material frame):
        Delta m + trapezoid (kappa x m) l_v + (Q (x_{k+1} - x_k)) x n + (J omega) x omega. No stretch or
        dilatation factors: the rod's inertia J and its stiffnesses S, B are those of the reference section.
        """
        n_elements = q.shape[2]
        n_voronoi = n_elements - 1
        chord = np.empty((3, n_elements))                 # Q_k (x_{k+1} - x_k), material frame
        for k in range(n_elements):
            for i in range(3):
                chord[i, k] = 0.0
                for j in range(3):
                    chord[i, k] += q[i, j, k] * (x[j, k + 1] - x[j, k])
            sigma = np.empty(3)
            for i in range(3):
                sigma[i] = chord[i, k] / rest_lengths[k] - rest_sigma[i, k]
            sigma[2] -= 1.0
            for i in range(3):
                stress[i, k] = 0.0
                for j in range(3):
                    stress[i, k] += shear[i, j, k] * sigma[j]
        for v in range(n_voronoi):
            m = np.empty((3, 3))                          # Q_{v+1} Q_v^T
            for a in range(3):
                for b in range(3):
                    m[a, b] = 0.0
                    for j in range(3):
                        m[a, b] += q[a, j, v + 1] * q[b, j, v]
            cosine = min(max(0.5 * (m[0, 0] + m[1, 1] + m[2, 2]) - 0.5, -1.0), 1.0)
            angle = math.acos(cosine) + 1e-14
            scale = -0.5 * angle / math.sin(angle) / rest_voronoi[v]
            kappa = np.empty(3)
            kappa[0] = scale * (m[2, 1] - m[1, 2]) - rest_kappa[0, v]
            kappa[1] = scale * (m[0, 2] - m[2, 0]) - rest_kappa[1, v]
            kappa[2] = scale * (m[1, 0] - m[0, 1]) - rest_kappa[2, v]
            for i in range(3):
                couple[i, v] = 0.0
                for j in range(3):
                    couple[i, v] += bend[i, j, v] * kappa[j]
            # keep kappa (with the rest curvature) for the transport term
            for i in range(3):
                kappa[i] += rest_kappa[i, v]
            cross = np.empty(3)
            cross[0] = kappa[1] * couple[2, v] - kappa[2] * couple[1, v]
            cross[1] = kappa[2] * couple[0, v] - kappa[0] * couple[2, v]
            cross[2] = kappa[0] * couple[1, v] - kappa[1] * couple[0, v]
            for i in range(3):                            # trapezoid share of the two neighbouring elements
                torques[i, v] += 0.5 * cross[i] * rest_voronoi[v]
                torques[i, v + 1] += 0.5 * cross[i] * rest_voronoi[v]
        for i in range(3):
            for node in range(n_elements + 1):
                forces[i, node] = 0.0
        for k in range(n_elements):
            for i in range(3):
                global_stress = 0.0                       # Q_k^T n_k
                for j in range(3):
                    global_stress += q[j, i, k] * stress[j, k]
                forces[i, k] += global_stress
                forces[i, k + 1] -= global_stress
            spin = np.empty(3)                            # J omega
            for i in range(3):
                spin[i] = 0.0
                for j in range(3):
                    spin[i] += inertia[i, j, k] * omega[j, k]
            torques[0, k] += chord[1, k] * stress[2, k] - chord[2, k] * stress[1, k] \
                + spin[1] * omega[2, k] - spin[2] * omega[1, k]
            torques[1, k] += chord[2, k] * stress[0, k] - chord[0, k] * stress[2, k] \
                + spin[2] * omega[0, k] - spin[0] * omega[2, k]
            torques[2, k] += chord[0, k] * stress[1, k] - chord[1, k] * stress[0, k] \
                + spin[0] * omega[1, k] - spin[1] * omega[0, k]
            for i in range(3):                            # Delta m (zero couple beyond the ends)
                if k < n_voronoi:
                    torques[i, k] += couple[i, k]
                if k > 0:
                    torques[i, k] -= couple[i, k - 1]

    @numba.njit(cache=True)
    def simo_reissner_accelerations(acceleration, forces, external_forces, mass, alpha, inverse_inertia, torques,
                                    external_torques):
        """``a = (F + F_ext) / m``, ``alpha = J^-1 (tau + tau_ext)`` (no stretch factor on the rotary inertia)."""
        for i in range(3):
            for node in range(mass.shape[0]):
                acceleration[i, node] = (forces[i, node] + external_forces[i, node]) / mass[node]
        for k in range(torques.shape[1]):
            for i in range(3):
                alpha[i, k] = 0.0
                for j in range(3):
                    alpha[i, k] += inverse_inertia[i, j, k] * (torques[j, k] + external_torques[j, k])

    class SimoReissnerRod(CosseratRod):
        """A Cosserat rod with the linear Simo-Reissner law (its memory block: :class:`SimoReissnerBlock`)."""

    class SimoReissnerBlock(MemoryBlockCosseratRod):
        """PyElastica's memory block of one :class:`SimoReissnerRod` with the Simo-Reissner loads."""

        def __init__(self, systems, system_idx_list):
            if len(systems) != 1:
                raise ValueError(f"SimoReissnerBlock holds one rod, got {len(systems)}")
            super().__init__(systems, system_idx_list)

        def compute_internal_forces_and_torques(self, time):
            self.internal_torques[:] = 0.0
            simo_reissner_loads(self.position_collection, self.director_collection, self.rest_lengths,
                                self.rest_voronoi_lengths, self.shear_matrix, self.bend_matrix, self.rest_sigma,
                                self.rest_kappa, self.mass_second_moment_of_inertia, self.omega_collection,
                                self.internal_forces, self.internal_torques, self.internal_stress,
                                self.internal_couple)

        def update_accelerations(self, time, dt):
            simo_reissner_accelerations(self.acceleration_collection, self.internal_forces, self.external_forces,
                                        self.mass, self.alpha_collection, self.inv_mass_second_moment_of_inertia,
                                        self.internal_torques, self.external_torques)

    return SimoReissnerRod, SimoReissnerBlock


_CLASSES = {}


def rod_classes():
    """``(SimoReissnerRod, SimoReissnerBlock)``, built once."""
    if not _CLASSES:
        _CLASSES["classes"] = _rod_classes()
    return _CLASSES["classes"]


LAWS = ("stock", "simo_reissner")
LAW_NAMES = {"stock": "Cosserat rod (stock)", "simo_reissner": "Simo-Reissner linear law"}


HEAD_SECTION = np.array([-0.5, 1.5])
"""The head section X1 = 1 from the two head elements (centres 1 - 3h/2, 1 - h/2) by linear extrapolation.

(10b) measures ``c . (phi_{N-1}, phi_N)`` and its rate, and its couple acts on the head element N: the couple
carried by the last Voronoi point is then the section's, as in the continuum. Measured at the head element
alone (h/2 from the section, where the angle differs by ``(h/2) kappa`` and ``kappa = T / EI``), the rate term
errs by ``kbt (h/2) dkappa/dt`` with ``kbt / EI ~ 1500``: the rod's error then falls only like h (5e-3, 3e-3,
1.7e-3 at 16, 32, 64 elements with the Simo-Reissner law; 1e-3, 2.8e-4, 1.9e-4 extrapolated). The couple
split as its virtual work says (``c_i T`` on the two elements) is worse: it puts 1.5 T on the last Voronoi
point.
"""
HEAD_LOAD = np.array([0.0, 1.0])
"""Shares of the (10b) couple on the two head elements: all of it on the head element."""


def _continuous(raw: float, near: float) -> float:
    return raw + 2.0 * math.pi * round((near - raw) / (2.0 * math.pi))


def element_angles(directors: np.ndarray, near: float) -> np.ndarray:
    """Angles of the two head elements' directors d3 in the plane [rad], continuous near ``near``, shape (2,)."""
    last = _continuous(math.atan2(directors[2, 1, -1], directors[2, 0, -1]), near)
    before = _continuous(math.atan2(directors[2, 1, -2], directors[2, 0, -2]), last)
    return np.array([before, last])


def _feedback_classes():
    """The controller as PyElastica forcing and damping modules."""
    from elastica import DamperBase, NoForces

    class PathFollowingLoads(NoForces):
        """(10a), (10b) without their rate terms of the head; (10c) nodal springs on all nodes."""

        def __init__(self, scenario: fb.Scenario, weights: np.ndarray):
            super().__init__()
            self.scenario, self.weights = scenario, weights
            self.gains = scenario.gains

        def target(self, time):
            return self.scenario.substrate.frame(float(self.scenario.speed * time)), self.scenario.speed

        def apply_forces(self, system, time=0.0):
            g = self.gains
            x = system.position_collection[:2].T
            _, feet = self.scenario.substrate.project(np.ascontiguousarray(x))
            load = g.shape_gain * self.weights[:, None] * (feet - x)                 # (10c), nodal
            frame, speed = self.target(time)
            load[-1] += g.position_gain * (frame.position - x[-1]) + g.velocity_gain * speed * frame.derivative
            system.external_forces[:2] += load.T                                   # (10a) but -kbd v_h

        def apply_torques(self, system, time=0.0):
            g = self.gains
            frame, speed = self.target(time)
            angle = HEAD_SECTION @ element_angles(system.director_collection, frame.angle)
            torque = g.angle_gain * (frame.angle - angle) + g.angular_velocity_gain * speed * frame.angle_rate
            q = system.director_collection
            for share, k in zip(HEAD_LOAD, (-2, -1)):                               # (10b) but -kbt phi_h_dot
                system.external_torques[:, k] += share * torque * q[:, 2, k]       # global z in the material frame

    class HeadRateDamping(DamperBase):
        """The rate terms of (10a), (10b), ``-kbd v_h`` and ``-kbt phi_h_dot``, integrated exactly over a step.

        Over one step of length dt the rest of the acceleration f is held fixed. For the head node,
        ``v' = f - a v`` with ``a = kbd / m_h``: ``v(dt) = v0 exp(-a dt) + (v1 - v0) (1 - exp(-a dt)) / (a dt)``,
        ``v1 = v0 + f dt`` the velocity after PyElastica's kick. For the two head elements' rates w (about the
        plane's normal), ``w' = f - A w`` with the rank-one ``A = kbt M b c^T`` (``c`` = :data:`HEAD_SECTION`
        measures, ``b`` = :data:`HEAD_LOAD` applies; ``M = diag(e / J)``: e = 1 for the Simo-Reissner law, the
        stretch for the stock rod, whose rotary inertia is J / e). ``A^2 = lambda A`` with
        ``lambda = kbt c^T M b``, so ``exp(-A dt) = I + (exp(-lambda dt) - 1) A / lambda``, and likewise the
        integral of the held acceleration.
        """

        def __init__(self, *, gains, time_step: float, stretch_scaled_inertia: bool, **kwargs):
            super().__init__(**kwargs)
            rod = self._system
            self.dt = float(time_step)
            self.translation = gains.velocity_gain / float(rod.mass[-1])
            self.kbt = gains.angular_velocity_gain
            self.inverse_inertia = 1.0 / rod.mass_second_moment_of_inertia[0, 0, -2:].copy()
            self.stretch_scaled = stretch_scaled_inertia
            self.velocity = rod.velocity_collection[:, -1].copy()     # the rates before the next kick
            self.omega = rod.omega_collection[0, -2:].copy()

        def dampen_rates(self, system, time):
            v = system.velocity_collection
            x = self.translation * self.dt
            if x > 0.0:
                v[:, -1] = self.velocity * math.exp(-x) + (v[:, -1] - self.velocity) * (-math.expm1(-x)) / x
            self.velocity = v[:, -1].copy()
            m = self.inverse_inertia * (system.dilatation[-2:] if self.stretch_scaled else 1.0)
            c, b = HEAD_SECTION, HEAD_LOAD
            w = system.omega_collection
            after = w[0, -2:].copy()
            kick = after - self.omega
            rate = self.kbt * float(c @ (m * b))                     # lambda
            x = rate * self.dt
            if x > 0.0:
                correction = math.expm1(-x) * float(c @ self.omega) + (-math.expm1(-x) / x - 1.0) * float(c @ kick)
                w[0, -2:] = after + self.kbt * m * b * correction / rate
            self.omega = w[0, -2:].copy()

    return PathFollowingLoads, HeadRateDamping


def rod_section(beam) -> dict:
    """PyElastica's circular section for the nondimensional beam: radius, density, moduli.

    r = 2 sqrt(alpha2) gives I/A = r^2/4 = alpha2; density 1/A gives mass per length 1 and rotary inertia per
    length alpha2; E = alpha1 / A gives EA = alpha1 and EI = alpha1 alpha2; PyElastica's shear matrix is
    (27/28) G A, so G = (28/27) / A gives GA = 1 with the shear correction included.

    Parameters
    ----------
    beam : BeamParameters

    Returns
    -------
    dict
        ``base_radius``, ``density``, ``youngs_modulus``, ``shear_modulus``.
    """
    radius = 2.0 * math.sqrt(beam.alpha2)
    area = math.pi * radius ** 2
    return {"base_radius": radius, "density": 1.0 / area, "youngs_modulus": beam.alpha1 / area,
            "shear_modulus": 28.0 / 27.0 / area}


def pyelastica_run(scenario: fb.Scenario, n_elements: int, dt: float, law: str, ref: Reference | None = None):
    """The case on a PyElastica rod at a fixed step: tail, middle and head positions at the output times.

    Parameters
    ----------
    scenario : Scenario
        Uses the beam, substrate, gains, speed, start offsets, t_end and output_step.
    n_elements : int
        Rod elements (even: X1 = 0.5 is a node).
    dt : float
        Step; must divide ``scenario.output_step``.
    law : {"stock", "simo_reissner"}
    ref : Reference, optional
        Stop early once the run is farther than ``STABLE_ERROR`` from it (unstable).

    Returns
    -------
    points : ndarray, shape (T, 3, 2) or None
        None if the run became non-finite or left the reference by more than ``STABLE_ERROR``.
    wall : float
        Seconds (set-up and integration).
    """
    if law not in LAWS:
        raise ValueError(f"law must be one of {LAWS}, got {law!r}")
    if n_elements % 2:
        raise ValueError(f"n_elements must be even (X1 = 0.5 a node), got {n_elements}")
    per_output = round(scenario.output_step / dt)
    if per_output < 1 or abs(per_output * dt - scenario.output_step) > 1e-9 * scenario.output_step:
        raise ValueError(f"dt must divide output_step={scenario.output_step}, got {dt!r}")
    elastica = _pyelastica()
    from elastica.timestepper.symplectic_steppers import PositionVerlet

    loads_class, damping_class = _feedback_classes()
    start = time.perf_counter()

    class Simulator(elastica.BaseSystemCollection, elastica.Forcing, elastica.Damping):
        pass

    sim = Simulator()
    head, angle = scenario.initial_placement()
    e1 = np.array([math.cos(angle), math.sin(angle), 0.0])
    tail = np.array([head[0], head[1], 0.0]) - e1
    rod_type = elastica.CosseratRod
    if law == "simo_reissner":
        rod_type, block_type = rod_classes()
        sim.enable_block_supports(rod_type, block_type)
    rod = rod_type.straight_rod(n_elements, tail, e1, np.array([0.0, 0.0, 1.0]), 1.0,
                                **rod_section(scenario.beam))
    sim.append(rod)
    weights = np.full(n_elements + 1, 1.0 / n_elements)
    weights[[0, -1]] *= 0.5
    sim.add_forcing_to(rod).using(loads_class, scenario, weights)
    sim.dampen(rod).using(damping_class, gains=scenario.gains, time_step=dt,
                          stretch_scaled_inertia=law == "stock")
    sim.finalize()
    stepper = PositionVerlet()
    n_out = round(scenario.t_end / scenario.output_step)
    middle = n_elements // 2
    out = np.empty((n_out + 1, 3, 2))
    t = np.float64(0.0)
    for k in range(n_out + 1):
        if k:
            for _ in range(per_output):
                t = stepper.step(sim, t, np.float64(dt))
        x = rod.position_collection
        out[k] = x[:2, [0, middle, -1]].T
        if not np.all(np.isfinite(out[k])) or (ref is not None and
                                                np.linalg.norm(out[k] - ref.points[k], axis=1).max() > STABLE_ERROR):
            return None, time.perf_counter() - start
    return out, time.perf_counter() - start


def largest_stable_step(scenario, ref, n_elements, law, first=FIRST_STEP, smallest=1e-5):
    """Halve the step from ``first`` until the run is stable: the step, the run's points, the unstable steps.

    Parameters
    ----------
    scenario : Scenario
    ref : Reference
    n_elements : int
    law : str
    first, smallest : float

    Returns
    -------
    dt : float
    points : ndarray, shape (T, 3, 2)
    tried : list of float
        The unstable steps.
    """
    dt, tried = first, []
    while dt >= smallest:
        points, _ = pyelastica_run(scenario, n_elements, dt, law, ref)
        if points is not None:
            return dt, points, tried
        tried.append(dt)
        dt /= 2.0
    raise RuntimeError(f"no stable step down to {smallest:g} for {n_elements} elements, law {law!r}")


def pyelastica_runs(settings: Settings, ref: Reference, repeat: int) -> list:
    """Every law at every resolution at its largest stable step (and half of it if ``confirm_step``).

    Parameters
    ----------
    settings : Settings
    ref : Reference
    repeat : int

    Returns
    -------
    list of Run
    """
    sc = case(settings.t_end)
    elastica = _pyelastica()
    version = getattr(elastica, "__version__", None) or _version("pyelastica")
    pyelastica_run(sc.replace(t_end=OUTPUT_STEP), 8, FIRST_STEP / 4, "stock")       # compile or load the kernels
    pyelastica_run(sc.replace(t_end=OUTPUT_STEP), 8, FIRST_STEP / 4, "simo_reissner")
    runs = []
    for law in LAWS:
        for n_elements in settings.rod_elements:
            dt, points, unstable = largest_stable_step(sc, ref, n_elements, law)
            steps = [dt, dt / 2] if settings.confirm_step else [dt]
            for step in steps:
                walls = []
                for _ in range(repeat):
                    points, wall = pyelastica_run(sc, n_elements, step, law)
                    if points is None:
                        raise RuntimeError(f"PyElastica {law}, {n_elements} elements, dt {step:g}: the run "
                                           f"became non-finite (it was stable at dt {dt:g})")
                    walls.append(wall)
                runs.append(Run(f"PyElastica {version}", LAW_NAMES[law], f"{n_elements} elements, dt {step:g}",
                                min(walls), max_error(points, ref),
                                {"law": law, "n_elements": n_elements, "dt": step, "largest_stable": step == dt,
                                 "unstable_steps": unstable, "coordinates": 6 * n_elements + 3}))
                print(f"  PyElastica {law}, {n_elements} elements, dt {step:g}: {min(walls):.2f} s, "
                      f"error {runs[-1].error:.2e}", flush=True)
    return runs


def _version(distribution: str) -> str:
    import importlib.metadata as md
    try:
        return md.version(distribution)
    except md.PackageNotFoundError:
        return "?"


# ------------------------------------------------------------------------------------------------ comparison
def pareto(runs: list) -> list:
    """The runs no other run beats in both wall time and error, sorted by error (largest first).

    Parameters
    ----------
    runs : list of Run

    Returns
    -------
    list of Run
    """
    front = []
    for r in sorted(runs, key=lambda r: (r.wall, r.error)):
        if not front or r.error < front[-1].error:
            front.append(r)
    return front


def cost_at(runs: list, level: float):
    """Wall time the Pareto front of ``runs`` needs for error ``level`` (log-log interpolated); None if unreached.

    Parameters
    ----------
    runs : list of Run
    level : float

    Returns
    -------
    float or None
    """
    front = pareto(runs)
    if not front or front[-1].error > level:
        return None
    if front[0].error <= level:
        return front[0].wall
    for coarse, fine in zip(front, front[1:]):
        if coarse.error > level >= fine.error:
            f = math.log(coarse.error / level) / math.log(coarse.error / fine.error)
            return math.exp((1 - f) * math.log(coarse.wall) + f * math.log(fine.wall))
    return None


def fastest(runs: list, level: float):
    """The fastest run with error <= ``level``, or None.

    Parameters
    ----------
    runs : list of Run
    level : float

    Returns
    -------
    Run or None
    """
    ok = [r for r in runs if r.error <= level]
    return min(ok, key=lambda r: r.wall) if ok else None


def compute(fast: bool = False, repeat: int = 2, cache_dir: Path | None = None) -> dict:
    """Run the benchmark.

    Parameters
    ----------
    fast : bool
        The smoke settings (``FAST``) instead of ``FULL``.
    repeat : int
        Timed runs per configuration (the minimum is reported).
    cache_dir : pathlib.Path, optional
        Where the reference solutions are cached (default :func:`default_cache_dir`).

    Returns
    -------
    dict
        ``settings``, ``reference`` (elements, wall, the coarser mesh's distance), ``package`` and
        ``pyelastica`` (lists of Run as dicts), ``ratio`` (the fastest runs at ``EQUAL_ACCURACY``),
        ``levels`` (Pareto-front costs and ratios), ``load`` (load averages before and after).
    """
    settings = FAST if fast else FULL
    cache_dir = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    cache_dir.mkdir(parents=True, exist_ok=True)
    load_before = os.getloadavg()
    sc = case(settings.t_end)
    ref = reference(sc, settings.reference_elements, cache_dir)
    check = reference(sc, settings.reference_check_elements, cache_dir)
    print("package runs ...", flush=True)
    package = [package_run(settings, ref, *spec, repeat=repeat) for spec in settings.package_runs]
    print("PyElastica runs ...", flush=True)
    peer = pyelastica_runs(settings, ref, repeat)
    exact = [r for r in package if "exact_strain" in r.model]
    best_package, best_peer = fastest(exact, EQUAL_ACCURACY), fastest(peer, EQUAL_ACCURACY)
    levels = []
    for level in LEVELS:
        a, b = cost_at(exact, level), cost_at(peer, level)
        levels.append({"error": level, "package": a, "pyelastica": b,
                       "ratio": b / a if a is not None and b is not None else None})
    return {"settings": settings.__dict__, "cache_dir": str(cache_dir),
            "reference": {"n_elements": ref.n_elements, "wall": ref.wall_time,
                          "check_elements": check.n_elements, "check_distance": max_error(check.points, ref)},
            "package": [r.__dict__ for r in package], "pyelastica": [r.__dict__ for r in peer],
            "ratio": {"level": EQUAL_ACCURACY,
                      "package": None if best_package is None else best_package.__dict__,
                      "pyelastica": None if best_peer is None else best_peer.__dict__,
                      "value": (best_peer.wall / best_package.wall if best_package and best_peer else None)},
            "levels": levels, "load": {"before": load_before, "after": os.getloadavg(), "cores": os.cpu_count()}}


def _fmt(value, spec=".2f", suffix=" s"):
    return "not reached" if value is None else f"{value:{spec}}{suffix}"


def markdown(result: dict) -> str:
    """The table (code, model, wall, error), the speed ratio at equal accuracy and the Pareto-front ratios.

    Parameters
    ----------
    result : dict
        From :func:`compute`.

    Returns
    -------
    str
    """
    s, ref = result["settings"], result["reference"]
    lines = [f"# exu_floatbeam against PyElastica: issue 21's case, t in [0, {s['t_end']:g}]", "",
             f"Error: max over the output times and the tail/middle/head axis points of the position difference "
             f"to the {ref['n_elements']}-element geometrically exact reference (its {ref['check_elements']}-"
             f"element mesh differs from it by {ref['check_distance']:.1e}). Wall: warm, the fastest of the "
             f"repeats, set-up included. Load average {result['load']['before'][0]:.1f} before, "
             f"{result['load']['after'][0]:.1f} after, on {result['load']['cores']} cores.", "",
             "| code | model | wall (warm) | error |", "|---|---|---|---|"]
    for r in result["package"]:
        lines.append(f"| {r['code']}, standalone, {r['label']} | {r['model']} ({r['details']['coordinates']} "
                     f"coordinates) | {r['wall']:.3f} s | {r['error']:.1e} |")
    for r in result["pyelastica"]:
        mark = "" if r["details"]["largest_stable"] else " (half the largest stable step)"
        lines.append(f"| {r['code']}, {r['label']}{mark} | {r['model']}, full order | {r['wall']:.3f} s | "
                     f"{r['error']:.1e} |")
    ratio = result["ratio"]
    lines += ["", f"## Speed at equal accuracy (error <= {ratio['level']:g})", ""]
    for side in ("package", "pyelastica"):
        r = ratio[side]
        lines.append(f"- fastest {side} run: " + ("none reaches it" if r is None else
                                                  f"{r['code']} {r['model']}, {r['label']}: {r['wall']:.3f} s, "
                                                  f"error {r['error']:.1e}"))
    lines += [f"- ratio (PyElastica wall / package wall): {_fmt(ratio['value'], '.1f', 'x')}", "",
              "Pareto fronts (cheapest wall for an error, log-log interpolated between the runs on the front; "
              "package: krylov/exact_strain):", "",
              "| error | package | PyElastica | ratio |", "|---|---|---|---|"]
    for row in result["levels"]:
        lines.append(f"| {row['error']:.0e} | {_fmt(row['package'], '.3f')} | {_fmt(row['pyelastica'], '.3f')} | "
                     f"{_fmt(row['ratio'], '.1f', 'x')} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fast", action="store_true", help="smoke run: t in [0, 5], coarse meshes, package n = 2")
    p.add_argument("--repeat", type=int, default=2, help="timed runs per configuration (minimum reported)")
    p.add_argument("--cache-dir", type=Path, default=None, help="reference cache (default: user cache folder)")
    p.add_argument("--json", type=Path, default=None, help="also write the results as JSON to this file")
    args = p.parse_args(argv)
    if args.repeat < 1:
        p.error(f"--repeat must be >= 1, got {args.repeat}")
    result = compute(fast=args.fast, repeat=args.repeat, cache_dir=args.cache_dir)
    print(markdown(result))
    if args.json is not None:
        handle, scratch = tempfile.mkstemp(dir=args.json.resolve().parent, suffix=".tmp")
        with os.fdopen(handle, "w") as f:
            json.dump(result, f, indent=1, default=float)
        os.replace(scratch, args.json)
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
