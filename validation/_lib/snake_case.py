"""PyElastica's continuum snake (``examples/ContinuumSnakeCase`` of PyElastica 1.0.0): the case, both codes' runs
and the gait metrics they share.

The case (:class:`SnakeCase`, SI units, the example's values): a Cosserat rod (L = 0.35 m, r = 0.011 L,
rho = 1000 kg/m^3, E = 1 MPa, G = E / 1.5 as the example computes it, PyElastica's shear factor 27/28) on a plane
under gravity; a travelling wave of muscle couples b(sigma) sin(2 pi t / T - 2 pi sigma) with the example's
optimised six B-spline coefficients and a ramp-up over one period; kinetic anisotropic Coulomb friction
(forward, backward, sideways = mu, 1.5 mu, 2 mu, no static friction; mu = 0.0892, the example's Froude rule at
T = 2 s, held for every period) with PyElastica's slip tolerance 1e-8 m/s; ``AnalyticalLinearDamper`` with
the constant 2e-3 (its rotation rates decay at gamma A / I = 540 1/s); 11.01 periods at dt = 1e-4 s.

* :func:`run_pyelastica`: the example on ``Plane`` + ``RodPlaneContactWithAnisotropicFriction`` (what 1.0.0 calls
  the example's ``AnisotropicFrictionalPlane``), position Verlet, 50 elements, samples at 60 per second;
* :func:`package_scenario`, :func:`run_package`: the same rod and loads as an exu_floatbeam Scenario (planar,
  exact strains, a basis with end-moment fields at both ends, the package's MuscleTorques, PlaneFrictionLaw and
  rotation damping), on the standalone engine;
* :func:`gait_metrics`: the forward speed |COM(11 T) - COM(2 T)| / 9 T, the lateral half-width of the body
  across the direction of travel (mean over the samples) and half the COM's peak-to-peak lateral excursion.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, replace

import numpy as np

import exu_floatbeam as fb
from exu_floatbeam.model.body import rotation

GRAVITY = 9.80665                                               # m/s^2
OPTIMISED_B = (3.4e-3, 3.3e-3, 4.2e-3, 2.6e-3, 3.6e-3, 3.5e-3)  # N m, the example's spline coefficients


@dataclass(frozen=True)
class SnakeCase:
    """The continuum snake (module docstring), SI units; the defaults are the example's values."""

    period: float = 2.0                       # s, gait period T
    b_coeff: tuple = OPTIMISED_B              # N m, B-spline coefficients of the couple amplitude, head to tail
    wave_length: float = 1.0                  # body lengths; the wave number is 2 pi / wave_length
    mu: float = 0.35 / (4.0 * GRAVITY * 0.1)  # forward kinetic coefficient: the Froude rule L / (T^2 g Fr) at 2 s
    friction_ratios: tuple = (1.0, 1.5, 2.0)  # forward, backward, sideways as multiples of mu
    slip_velocity_tol: float = 1e-8           # m/s
    n_elem: int = 50
    length: float = 0.35                      # m
    radius_ratio: float = 0.011               # radius / length
    density: float = 1000.0                   # kg/m^3
    youngs_modulus: float = 1e6               # Pa
    damping_constant: float = 2e-3            # AnalyticalLinearDamper's constant gamma, 1/s
    time_step: float = 1e-4                   # s
    final_periods: float = 11.01              # final time = final_periods * T
    ramp_periods: float = 1.0                 # ramp-up time = ramp_periods * T

    @property
    def radius(self) -> float:
        """r [m]."""
        return self.length * self.radius_ratio

    @property
    def shear_modulus(self) -> float:
        """G = E / (1 + poisson) with the example's poisson = 0.5 [Pa]."""
        return self.youngs_modulus / 1.5

    @property
    def kinetic_mu(self) -> np.ndarray:
        """(forward, backward, sideways) coefficients."""
        return self.mu * np.asarray(self.friction_ratios, dtype=float)

    @property
    def final_time(self) -> float:
        """[s]."""
        return self.final_periods * self.period


def gait_metrics(times, com, nodes, period: float, start_periods: int = 2, end_periods: int = 11) -> dict:
    """Forward speed and lateral amplitudes from the sampled COM and body (module docstring).

    Parameters
    ----------
    times : ndarray, shape (T,)
        [s].
    com : ndarray, shape (T, 2)
        The COM in the plane of motion [m].
    nodes : ndarray, shape (T, K, 2)
        Body points [m].
    period : float
        [s].
    start_periods, end_periods : int
        The window [start T, end T].

    Returns
    -------
    dict
        ``speed`` [m/s], ``lateral_body``, ``lateral_com`` [m].
    """
    times, com, nodes = np.asarray(times), np.asarray(com), np.asarray(nodes)
    ta, tb = start_periods * period, min(end_periods * period, float(times[-1]))
    if tb < end_periods * period - 0.02 * period:
        raise ValueError(f"the run ends at {times[-1]:.4g} s, before {end_periods * period:.4g} s")
    ca = np.array([np.interp(ta, times, com[:, i]) for i in range(2)])
    cb = np.array([np.interp(tb, times, com[:, i]) for i in range(2)])
    displacement = cb - ca
    e = displacement / np.linalg.norm(displacement)
    n = np.array([-e[1], e[0]])
    inside = (times >= ta) & (times <= tb)
    across = (com[inside] - ca) @ n
    body_across = (nodes[inside] - com[inside, None, :]) @ n
    return {"speed": float(np.linalg.norm(displacement) / (tb - ta)),
            "lateral_com": 0.5 * float(across.max() - across.min()),
            "lateral_body": float(np.mean(0.5 * (body_across.max(axis=1) - body_across.min(axis=1))))}


def _in_start_frame(com, nodes):
    """COM and nodes relative to the initial COM, rotated so that the initial body points along +x."""
    axis = nodes[0, -1] - nodes[0, 0]
    angle = math.atan2(axis[1], axis[0])
    back = rotation(-angle)
    return (com - com[0]) @ back.T, (nodes - com[0]) @ back.T


def _snapshots(t, nodes, case: SnakeCase, count: int) -> dict:
    times = case.final_time - case.period * (1.0 - np.arange(count) / count)
    picks = np.clip(np.searchsorted(t, times), 0, len(t) - 1)
    return {"time": t[picks].tolist(), "nodes": nodes[picks].tolist()}


def run_pyelastica(case: SnakeCase, snapshots: int = 8) -> dict:
    """The case on PyElastica (module docstring; the optional extra ``[peer]``).

    Parameters
    ----------
    case : SnakeCase
    snapshots : int
        Body shapes kept over the last period.

    Returns
    -------
    dict
        ``wall_s`` (the ``integrate`` call), ``metrics``, ``track`` (t, COM), ``snapshots``.
    """
    import elastica as ea

    class Simulator(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping, ea.Contact, ea.CallBacks):
        pass

    sim = Simulator()
    normal, direction = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
    rod = ea.CosseratRod.straight_rod(case.n_elem, np.zeros(3), direction, normal, case.length, case.radius,
                                      case.density, youngs_modulus=case.youngs_modulus,
                                      shear_modulus=case.shear_modulus)
    sim.append(rod)
    sim.add_forcing_to(rod).using(ea.GravityForces, acc_gravity=np.array([0.0, -GRAVITY, 0.0]))
    sim.add_forcing_to(rod).using(
        ea.MuscleTorques, base_length=case.length, b_coeff=np.asarray(case.b_coeff, dtype=float),
        period=case.period, wave_number=2.0 * np.pi / case.wave_length, phase_shift=0.0,
        rest_lengths=rod.rest_lengths, ramp_up_time=case.ramp_periods * case.period, direction=normal,
        with_spline=True)
    plane = ea.Plane(plane_origin=np.array([0.0, -case.radius, 0.0]), plane_normal=normal)
    sim.append(plane)
    sim.detect_contact_between(rod, plane).using(
        ea.RodPlaneContactWithAnisotropicFriction, k=1.0, nu=1e-6, slip_velocity_tol=case.slip_velocity_tol,
        static_mu_array=np.zeros(3), kinetic_mu_array=case.kinetic_mu)
    sim.dampen(rod).using(ea.AnalyticalLinearDamper, damping_constant=case.damping_constant,
                          time_step=case.time_step)
    record: dict = {"time": [], "position": []}
    every = int(1.0 / (60.0 * case.time_step))

    class Recorder(ea.CallBackBaseClass):
        def make_callback(self, system, time, current_step):
            if current_step % every == 0:
                record["time"].append(float(time))
                record["position"].append(system.position_collection.copy())

    sim.collect_diagnostics(rod).using(Recorder)
    sim.finalize()
    n_steps = int(case.final_time / case.time_step)
    start = time.perf_counter()
    ea.integrate(ea.PositionVerlet(), sim, case.final_time, n_steps, progress_bar=False)
    wall = time.perf_counter() - start
    if record["time"][-1] < case.final_time - 0.5 * case.time_step:          # the final state as the last sample
        record["time"].append(case.final_time)
        record["position"].append(rod.position_collection.copy())
    t, pos = np.array(record["time"]), np.array(record["position"])         # (T,), (T, 3, n + 1)
    nodes = np.stack([pos[:, 2, :], pos[:, 0, :]], axis=2)                   # the plane (forward z, lateral x)
    masses = np.asarray(rod.mass)
    com = np.einsum("tnk,n->tk", nodes, masses) / masses.sum()
    metrics = gait_metrics(t, com, nodes, case.period)
    com, nodes = _in_start_frame(com, nodes)
    picks = np.linspace(0, len(t) - 1, 400).astype(int)
    return {"wall_s": wall, "metrics": metrics, "track": {"time": t[picks].tolist(), "com": com[picks].tolist()},
            "snapshots": _snapshots(t, nodes, case, snapshots)}


@dataclass(frozen=True)
class ModelChoice:
    """The reduced model's discretization: basis, n, tolerances, the friction's regularization."""

    basis: str = "krylov_ends"            # "krylov_ends": Krylov(points=(0, 1)); "attachment_ends": Attachment
    n_modes: int = 6
    rtol: float = 1e-3
    atol: float = 1e-6
    regularization_velocity: float = 1e-3      # m/s (PyElastica's dead zone stalls an adaptive integrator)
    samples_per_period: int = 60


def _basis(choice: ModelChoice):
    if choice.basis == "krylov_ends":
        return fb.Krylov(points=(0.0, 1.0))
    if choice.basis == "attachment_ends":
        return fb.Attachment(points=(0.0, 1.0), axial_modes=2)
    raise ValueError(f"basis must be 'krylov_ends' or 'attachment_ends', got {choice.basis!r}")


def package_scenario(case: SnakeCase, choice: ModelChoice = ModelChoice()) -> fb.Scenario:
    """The case as a planar exu_floatbeam Scenario (module docstring), nondimensional.

    Parameters
    ----------
    case : SnakeCase
    choice : ModelChoice

    Returns
    -------
    Scenario
    """
    r = case.radius
    beam = fb.BeamParameters(length=case.length, youngs_modulus=case.youngs_modulus,
                             shear_modulus=case.shear_modulus, shear_correction=27.0 / 28.0, density=case.density,
                             area=math.pi * r * r, second_moment=math.pi * r ** 4 / 4.0)
    t_s, l_s, moment = beam.time_scale, beam.length_scale, beam.force_scale * beam.length_scale
    period = case.period / t_s
    muscle = fb.MuscleTorques(coefficients=tuple(np.asarray(case.b_coeff) / moment), period=period,
                              wave_number=2.0 * math.pi / case.wave_length, ramp_time=case.ramp_periods * period)
    mu_f, mu_b, mu_s = case.kinetic_mu
    friction = fb.PlaneFrictionLaw(forward=mu_f, backward=mu_b, lateral=mu_s, gravity=GRAVITY * t_s ** 2 / l_s,
                                   regularization_velocity=choice.regularization_velocity / (l_s / t_s))
    rotation_rate = case.damping_constant * 4.0 / r ** 2 * t_s               # gamma A / I, in 1/t_bar
    return fb.Scenario(beam=beam, n_modes=choice.n_modes, basis=_basis(choice), deformation="dynamic",
                       elastic="exact_strain", path_following=False, integrator="Radau", rtol=choice.rtol,
                       atol=choice.atol, t_end=case.final_time / t_s,
                       output_step=period / choice.samples_per_period, plane_friction=friction,
                       muscle_torques=muscle, rotation_damping=rotation_rate)


def run_package(case: SnakeCase, choice: ModelChoice = ModelChoice(), snapshots: int = 8, repeats: int = 3) -> dict:
    """The case on the package's standalone engine (warmed up first: the kernels' compilation is not timed).

    Parameters
    ----------
    case : SnakeCase
    choice : ModelChoice
    snapshots : int
    repeats : int
        Runs timed; the wall time is their minimum (the machine is shared; each run costs about 1-2 s).

    Returns
    -------
    dict
        As :func:`run_pyelastica`, and ``n_coordinates``, ``details`` (the loop's counts).
    """
    scenario = package_scenario(case, choice)
    fb.simulate(replace(scenario, t_end=5.0 * scenario.output_step))        # compile / load the kernels
    walls = []
    for _ in range(repeats):
        start = time.perf_counter()
        solution = fb.simulate(scenario)
        walls.append(time.perf_counter() - start)
    wall = min(walls)
    beam, body = scenario.beam, solution.body
    t = solution.t * beam.time_scale
    x1 = np.linspace(0.0, 1.0, 51)
    zeta = np.array([solution.state_at(s) for s in solution.t])
    com = np.array([z[:2] + rotation(z[2]) @ (body.first_moment + body.shape_sum @ z[3:]) for z in zeta])
    com *= beam.length_scale / body.mass
    nodes = np.array([solution.centerline(s, x1) for s in solution.t]) * beam.length_scale
    metrics = gait_metrics(t, com, nodes, case.period)
    com, nodes = _in_start_frame(com, nodes)
    picks = np.linspace(0, len(t) - 1, 400).astype(int)
    return {"wall_s": wall, "metrics": metrics, "track": {"time": t[picks].tolist(), "com": com[picks].tolist()},
            "snapshots": _snapshots(t, nodes, case, snapshots), "n_coordinates": body.n_coordinates,
            "choice": asdict(choice), "details": dict(solution.info.details)}
