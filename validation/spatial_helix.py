"""The spatial reduced model vs a fine ObjectBeamGeometricallyExact mesh (3D) following a helix.

The reference: the body as ``ObjectBeamGeometricallyExact`` elements (Exudyn's 3D shear-deformable
Simo-Reissner beam, two ``NodeRigidBodyRotVecLG`` nodes each) with the nondimensional section of the spatial beam:
mass per length 1, section inertia ``diag(alpha2 + alpha3, alpha3, alpha2)``, stiffness
``diag(alpha1, 1, 1, alpha_t, alpha1 alpha3, alpha1 alpha2)`` (axial, both shears, torsion, bending about the
section's Y and Z axes: the package's e1-e2 plane bends about Z). It gets the loads defined by material points
alone, the reduced model's ``head_feedback="section"``, ``shape_feedback="nodal"`` with the same laws
(:mod:`exu_floatbeam.model.spatial_control`):

* the head PD force ``kd (eta(s) - x_h) + kbd (s_dot eta'(s) - v_h)`` on the head node;
* the head PD torque ``R_t G (-kt log(R_t^T R_h) + kbt R_t^T (omega_t - omega_h))`` on the head node;
* a spring ``kb l_i (eta(s_bar(x_i)) - x_i)`` at every node toward its closest point of the helix (trapezoid
  weights ``l_i``).

All loads are one ``ObjectGenericODE2`` on the mesh nodes (zero mass), whose ``forceUserFunction`` evaluates them
in one call per residual; the linear part of the head PD law (``kd``, ``kbd`` on the head position, ``kt``,
``kbt`` on its rotation coordinates) and the springs' ``kb l_i`` sit in its diagonal stiffness and damping
matrices, so that the Newton matrix holds the stiff terms (as in the planar reference,
``validation/_lib/reference_beam.py``). Generalized-alpha (Lie group) with a fixed step.

Compared: the global positions of the tail, middle and head axis points (X1 = 0, 0.5, 1) over t in [0, t_end],
the max over all t and over the points, for n = 1, 2, 3, 4 modes per field (free_free/linear and
krylov/exact_strain), next to the mesh's own accuracy (2x elements) and its free-free frequencies.

    .venv/bin/python -m validation.spatial_helix [--fast] [--n-elements 64] [--out DIR | --publish]   # ~10 min
"""

from __future__ import annotations

import tempfile
import time

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    NodeRigidBodyRotVecLG,
    ObjectBeamGeometricallyExact,
    ObjectGenericODE2,
    VObjectBeamGeometricallyExact,
    VObjectGenericODE2,
)
from scipy.sparse import csr_matrix

import exu_floatbeam as fb
from exu_floatbeam.errors import SolverError
from exu_floatbeam.model.loads.spatial_feedback import roll_inertia_ratio
from exu_floatbeam.model.rotations import exp_so3, log_so3
from exu_floatbeam.model.spatial_control import spatial_head_force, spatial_head_torque, spatial_target
from exu_floatbeam.model.spatial_modes import spatial_frequencies
from exu_floatbeam.spatial_discretization import build_spatial_body
from validation._lib.publish import out_dir, parser, report

POINTS = np.array([0.0, 0.5, 1.0])
VARIANTS = {"free_free/linear": ("free_free", "linear"), "krylov/exact_strain": ("krylov", "exact_strain")}
STEP = 2.5e-3


def scenario(n_modes: int = 1, t_end: float = 4.0) -> fb.SpatialScenario:
    """The helix case: the default helix, the physical feedback, a perturbed start (offset and rotation).

    The orientation gains act alike about all axes (``roll_gain_scale=1``): with the default roll factor (the
    section's polar-to-bending inertia ratio, 0.005 for the circle) the mesh's Newton iteration, whose matrix
    holds the head PD's linear part in the node's axes, converges too slowly at the fixed step.

    Parameters
    ----------
    n_modes : int
    t_end : float

    Returns
    -------
    SpatialScenario
    """
    return fb.spatial_scenario(n_modes=n_modes, t_end=t_end, output_step=0.5, head_feedback="section",
                               shape_feedback="nodal", initial_head_offset=(0.0, 0.02, -0.02),
                               initial_rotation_offset=(0.03, -0.02, 0.03), roll_gain_scale=1.0, rtol=1e-9,
                               atol=1e-11)


def _diagonal(values: np.ndarray):
    index = np.flatnonzero(values)
    container = exu.MatrixContainer()
    container.SetWithSparseMatrix(csr_matrix((values[index], (index, index)), shape=(len(values), len(values))))
    return container


def section(beam) -> exu.BeamSection:
    """The nondimensional section of ``beam`` (module docstring) for ObjectBeamGeometricallyExact."""
    a1, a2, a3, at = beam.alpha1, beam.alpha2, beam.alpha3, beam.torsional_stiffness
    s = exu.BeamSection()
    s.massPerLength = 1.0
    s.inertia = np.diag([a2 + a3, a3, a2]).tolist()
    s.stiffnessMatrix = np.diag([a1, 1.0, 1.0, at, a1 * a3, a1 * a2]).tolist()
    return s


def add_mesh(mbs, beam, n_elements: int, head, rotation):
    """A straight, stress-free mesh from the tail to ``head`` along ``rotation[:, 0]``; nodes tail to head."""
    x1 = np.linspace(0.0, 1.0, n_elements + 1)
    rotvec = log_so3(rotation)
    nodes = [mbs.AddNode(NodeRigidBodyRotVecLG(referenceCoordinates=[*map(float, head + (x - 1.0) * rotation[:, 0]),
                                                                     *map(float, rotvec)])) for x in x1]
    sec = section(beam)
    for e in range(n_elements):
        mbs.AddObject(ObjectBeamGeometricallyExact(nodeNumbers=[nodes[e], nodes[e + 1]], length=1.0 / n_elements,
                                                   sectionData=sec,
                                                   visualization=VObjectBeamGeometricallyExact(show=False)))
    return nodes, x1


def _add_feedback(mbs, sc: fb.SpatialScenario, nodes, x1, roll_scale: float):
    """The loads of the module docstring as one ObjectGenericODE2 on all nodes."""
    g, helix = sc.gains, sc.substrate
    n = len(nodes)
    weights = np.full(n, 1.0 / (n - 1))
    weights[[0, -1]] *= 0.5
    reference = np.concatenate([mbs.GetNodeParameter(k, "referenceCoordinates") for k in nodes]).reshape(n, 6)
    stiffness, damping = np.zeros((n, 6)), np.zeros((n, 6))
    stiffness[:, :3] = (g.shape_gain * weights)[:, None]
    stiffness[-1, :3] += g.position_gain
    damping[-1, :3] = g.velocity_gain
    # the head's rotation rows are body-frame moments; near the target the head frame is the target frame, whose
    # first axis carries the roll factor: kt G and kbt G, G = diag(roll_scale, 1, 1)
    scale = np.array([roll_scale, 1.0, 1.0])
    stiffness[-1, 3:] = g.angle_gain * scale
    damping[-1, 3:] = g.angular_velocity_gain * scale
    stiffness, damping = stiffness.reshape(-1), damping.reshape(-1)
    zero = _diagonal(np.zeros(6 * n))

    def force(mbs_, t, item, q, q_t):
        q, q_t = np.asarray(q), np.asarray(q_t)
        state = q.reshape(n, 6)
        points = reference[:, :3] + state[:, :3]
        load = np.zeros((n, 6))
        _, feet = helix.project(points)
        load[:, :3] = g.shape_gain * weights[:, None] * (feet - points)
        target = spatial_target(helix, sc.speed, t)
        velocity = q_t[-6:-3]
        rotation = exp_so3(reference[-1, 3:] + state[-1, 3:])       # the node's total rotation vector
        omega_local = q_t[-3:]
        load[-1, :3] += spatial_head_force(g, target, points[-1], velocity)
        torque = spatial_head_torque(g, target, rotation, rotation @ omega_local, roll_scale)
        load[-1, 3:] += rotation.T @ torque                     # the Lie-group rotation rows: body-frame moments
        return load.reshape(-1) + stiffness * q + damping * q_t

    def jacobian(mbs_, t, item, q, q_t, f_ode2, f_ode2_t):
        return zero

    mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes, massMatrix=_diagonal(np.zeros(6 * n)),
                                    stiffnessMatrix=_diagonal(stiffness), dampingMatrix=_diagonal(damping),
                                    forceUserFunction=force, jacobianUserFunction=jacobian,
                                    visualization=VObjectGenericODE2(show=False)))


def simulate_reference(sc: fb.SpatialScenario, n_elements: int = 64, step: float = STEP) -> dict:
    """Integrate the mesh of ``sc``; the tail, middle and head positions at the output times.

    Parameters
    ----------
    sc : SpatialScenario
    n_elements : int
        Even (X1 = 0.5 is a node).
    step : float
        Fixed generalized-alpha step (divides output_step).

    Returns
    -------
    dict
        ``t`` (T,), ``points`` (T, 3, 3) and ``wall`` (s).
    """
    roll = (roll_inertia_ratio(build_spatial_body(sc)) if sc.roll_gain_scale == "inertia"
            else float(sc.roll_gain_scale))
    container = exu.SystemContainer()
    mbs = container.AddSystem()
    head, rotation = sc.initial_placement()
    nodes, x1 = add_mesh(mbs, sc.beam, n_elements, head, rotation)
    _add_feedback(mbs, sc, nodes, x1, roll)
    mbs.Assemble()
    t = sc.output_times()
    per = max(1, round(sc.output_step / step))
    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    settings.solution.restart.write = False
    settings.show.computationTime = False
    settings.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ti = settings.timeIntegration
    ti.verboseMode = 0
    ti.verboseModeFile = 0
    ti.automaticStepSize = False
    ti.generalizedAlpha.spectralRadius = 1.0
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.generalizedAlpha.lieGroupAddTangentOperator = True
    ti.newton.useModifiedNewton = False
    ti.adaptiveStep = False
    watched = [nodes[0], nodes[n_elements // 2], nodes[-1]]
    points = np.empty((len(t), 3, 3))
    points[0] = [mbs.GetNodeOutput(k, exu.OutputVariableType.Position) for k in watched]
    saved = exu.config.outputDirectory
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="exu_floatbeam_spatial_reference_") as scratch:
        exu.config.outputDirectory = scratch
        try:
            for k in range(1, len(t)):
                ti.startTime, ti.endTime, ti.numberOfSteps = float(t[k - 1]), float(t[k]), per
                if not mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.GeneralizedAlpha):
                    raise SolverError(f"the reference mesh stopped in [{t[k - 1]:g}, {t[k]:g}]")
                mbs.systemData.SetSystemState(mbs.systemData.GetSystemState(exu.ConfigurationType.Current),
                                              exu.ConfigurationType.Initial)
                points[k] = [mbs.GetNodeOutput(j, exu.OutputVariableType.Position) for j in watched]
        finally:
            exu.config.outputDirectory = saved
    return {"t": t, "points": points, "wall": time.perf_counter() - start}


def mesh_frequencies(beam, n_elements: int, n: int = 3) -> dict:
    """The free mesh's lowest elastic frequencies, matched to the analytic families (nearest value).

    Parameters
    ----------
    beam : SpatialBeamParameters
    n_elements : int
    n : int

    Returns
    -------
    dict
        family -> (analytic (n,), nearest mesh frequency (n,)).
    """
    container = exu.SystemContainer()
    mbs = container.AddSystem()
    add_mesh(mbs, beam, n_elements, np.zeros(3), np.eye(3))
    mbs.Assemble()
    values, _ = mbs.ComputeODE2Eigenvalues()
    omega = np.sqrt(np.abs(np.sort(np.asarray(values))))[6:]
    analytic = spatial_frequencies(beam, n)
    out = {}
    for family in ("axial", "torsion", "bending_2", "bending_3"):
        a = np.asarray(getattr(analytic, family))
        out[family] = (a, np.array([omega[np.argmin(np.abs(omega - f))] for f in a]))
    return out


def _reduced(sc: fb.SpatialScenario, engine: str = "galerkin") -> tuple[np.ndarray, float]:
    sol = fb.simulate(sc, engine)
    return np.stack([sol.centerline(t, POINTS) for t in sol.t]), sol.wall_time


def compute(fast: bool = False, n_elements: int = 64) -> dict:
    """The error table (fast: t in [0, 1], n = 1, 2, 8 elements).

    Parameters
    ----------
    fast : bool
    n_elements : int

    Returns
    -------
    dict
    """
    t_end = 1.0 if fast else 4.0
    ns = (1, 2) if fast else (1, 2, 3, 4)
    mesh = 8 if fast else n_elements
    ref = simulate_reference(scenario(t_end=t_end), n_elements=mesh)
    finer = simulate_reference(scenario(t_end=t_end), n_elements=2 * mesh)
    table = {}
    for label, (basis, elastic) in VARIANTS.items():
        for n in ns:
            sc = scenario(n, t_end).replace(basis=basis, elastic=elastic)
            points, wall = _reduced(sc)
            table[label, n] = {"error": float(np.linalg.norm(points - ref["points"], axis=2).max()),
                               "error_fine": float(np.linalg.norm(points - finer["points"], axis=2).max()),
                               "cost": wall / t_end}
    exudyn_points, exudyn_wall = _reduced(scenario(ns[-1], t_end), "exudyn")
    return {"t_end": t_end, "ns": ns, "n_elements": mesh, "table": table,
            "mesh_accuracy": float(np.linalg.norm(ref["points"] - finer["points"], axis=2).max()),
            "exudyn": float(np.linalg.norm(exudyn_points - ref["points"], axis=2).max()),
            "exudyn_cost": exudyn_wall / t_end, "mesh_cost": ref["wall"] / t_end,
            "frequencies": mesh_frequencies(scenario().beam, mesh)}


def markdown(r: dict) -> str:
    """The tables of :func:`compute`'s result ``r`` as markdown."""
    ns = r["ns"]
    lines = ["# Spatial reduced model vs ObjectBeamGeometricallyExact mesh on a helix", "",
             f"The default helix (radius 3, pitch 4), head_feedback='section', shape_feedback='nodal' on both, start "
             f"0.02/-0.02 off the curve and rotated by (0.03, -0.02, 0.03) rad; t in [0, {r['t_end']:g}]; mesh "
             f"{r['n_elements']} elements, generalized-alpha h = {STEP:g}. Error: max over t of the position "
             f"difference of the tail, middle and head axis points.", "",
             "| variant | " + " | ".join(f"n = {n}" for n in ns) + " |", "|---|" + "---|" * len(ns)]
    for label in VARIANTS:
        lines.append(f"| {label} | " + " | ".join(f"{r['table'][label, n]['error']:.2e}" for n in ns) + " |")
    lines += ["", f"Against the {2 * r['n_elements']}-element mesh:", "",
              "| variant | " + " | ".join(f"n = {n}" for n in ns) + " |", "|---|" + "---|" * len(ns)]
    for label in VARIANTS:
        lines.append(f"| {label} | " + " | ".join(f"{r['table'][label, n]['error_fine']:.2e}" for n in ns) + " |")
    lines += ["", f"The mesh's own accuracy ({r['n_elements']} vs {2 * r['n_elements']} elements): "
              f"{r['mesh_accuracy']:.2e}. The Exudyn engine (free_free/linear, n = {ns[-1]}, generalized-alpha at "
              f"its default step): {r['exudyn']:.2e}. Cost per simulated unit: mesh {r['mesh_cost']:.2f} s, "
              f"standalone n = {ns[-1]} {r['table']['free_free/linear', ns[-1]]['cost']:.3f} s, Exudyn engine "
              f"{r['exudyn_cost']:.3f} s.", "",
              f"Free-free frequencies of the {r['n_elements']}-element mesh against the analytic ones:", "",
              "| family | analytic | mesh (relative difference) |", "|---|---|---|"]
    for family, (a, m) in r["frequencies"].items():
        lines.append(f"| {family} | " + ", ".join(f"{v:.5f}" for v in a) + " | "
                     + ", ".join(f"{v:.5f} ({v / w - 1:+.1e})" for v, w in zip(m, a)) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    """Command line: ``--fast``, ``--n-elements``, ``--out DIR`` or ``--publish``."""
    p = parser(__doc__)
    p.add_argument("--n-elements", type=int, default=64)
    args = p.parse_args(argv)
    folder = out_dir(args)
    report({"spatial_helix.md": markdown(compute(fast=args.fast, n_elements=args.n_elements))}, folder)


if __name__ == "__main__":
    main()
