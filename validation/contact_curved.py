"""A body settling into a curved valley under gravity: engines against each other and against a fine beam mesh.

The substrate is a circular valley of radius rho = 2 (centre (0, 2)); the body starts level and straight,
its ends at the contact distance, its middle 0.06 above, and falls into the valley, bends to it and
settles (contact damping ratio 0.5, friction 0.3: without it the body would slide to and fro in the valley,
undamped, pushed off the centre by the facets, which are not symmetric about it). Compared at t_end = 2
are the axis points at X1 = 0, 1/4, 1/2, 3/4, 1.

1. Engines, same facets (the standalone solver with ``geometry="facets"``): agreement to the integrators'
   tolerance.
2. Standalone on the exact curve vs Exudyn on facets of length ds: a facet lies inside the valley by up to
   its sagitta s = ds^2 / (8 rho), so each station rests between 0 and s higher: the bound is
   |difference| <= s (the contact layer is stiff against the body's bending: the load ripple k s per
   length moves the axis by at most s); in a valley the concave corners add g / (2k) (two contacts in the
   wedge above a corner halve the penetration), plus the tolerance.
3. The reduced body (Exudyn, n modes) vs a fine ``ObjectBeamGeometricallyExact2D`` mesh (64 quadratic
   elements, explicit: GeneralContact's triangles work with explicit solvers; about 2 minutes per time
   unit) with the same law in GeneralContact on the same facets: spheres on its nodes with the node's
   length share (Simpson's weights: the consistent load of the quadratic elements), gravity as those
   shares, the same explicit solver.

    .venv/bin/python -m validation.contact_curved [--fast] [--publish]
"""

from __future__ import annotations

import math
import time

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

import exu_floatbeam as fb
from exu_floatbeam.exudyn_model.environment import STRIP_HALF_WIDTH, TRIANGLE_STIFFNESS_FACTOR, strip_triangles
from exu_floatbeam.model.loads.contact import Contact
from exu_floatbeam.model.loads.facets import Facets
from validation._lib.publish import table_main
from validation._lib.reference_beam import add_mesh, nodal_weights

RHO, K, G, R, ZETA, MU = 2.0, 1e4, 1.0, 0.05, 0.5, 0.3
PROBES = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
HALF = 0.2527        # polar half-angle of the start point beyond the bottom, asin(0.5 / rho)


def valley() -> fb.CircularArc:
    """Clockwise from x = 0.5 through the bottom (the body is on its right side, toward the centre)."""
    return fb.CircularArc(center=(0.0, RHO), radius=RHO, start_angle=-math.pi / 2 + math.asin(0.5 / RHO),
                          sweep=-1.2)


def start_offsets(curve) -> tuple:
    """Head offsets (along, across) and angle offset: level, the ends at the contact distance."""
    head = np.array([0.5, RHO - math.sqrt((RHO - R) ** 2 - 0.25)])
    rel = head - curve.position(0.0)
    t = curve.tangent(0.0)
    n = np.array([-t[1], t[0]])
    return (float(rel @ t), float(rel @ n)), -float(curve.angle(0.0))


def scenario(n_modes: int, t_end: float, segment_length=None, geometry="exact") -> fb.Scenario:
    curve = valley()
    offsets, angle = start_offsets(curve)
    return fb.Scenario(deformation="dynamic", n_modes=n_modes, substrate=curve, path_following=False, gravity=G,
                       contact=Contact(stiffness=K, damping_ratio=ZETA, radius=R, side="right", friction=MU,
                                       segment_length=segment_length, geometry=geometry),
                       initial_head_offset=offsets, initial_angle_offset=angle, t_end=t_end, output_step=t_end / 10,
                       rtol=1e-9, atol=1e-11)


def probes(sol: fb.Solution) -> np.ndarray:
    return sol.centerline(sol.t[-1], PROBES)


def radial(points: np.ndarray) -> np.ndarray:
    """Distance of points from the valley's centre: the rest height is its complement, rho - R - penetration."""
    return np.linalg.norm(points - np.array([0.0, RHO]), axis=1)


def differences(a: np.ndarray, b: np.ndarray) -> dict:
    """Max position difference, and its radial part (the facets' sagitta acts along the normal)."""
    return {"all": float(np.max(np.linalg.norm(a - b, axis=1))), "radial": float(np.max(np.abs(radial(a) - radial(b))))}


def mesh_run(sc: fb.Scenario, n_elements: int, facets: Facets, tolerance: float = 1e-8):
    """The fine mesh on the same facets in GeneralContact; returns its axis at PROBES at t_end and the wall time."""
    mbs_container = exu.SystemContainer()
    mbs = mbs_container.AddSystem()
    head, angle = sc.initial_placement()
    nodes, _, x1 = add_mesh(mbs, sc.beam, n_elements, 3, head, angle)
    weights = nodal_weights(n_elements, 3)
    ground = mbs.AddObject(eii.ObjectGround())
    ground_marker = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ground))
    gc = mbs.AddGeneralContact()
    gc.sphereSphereContact = False
    gc.computeContactForces = True
    gc.frictionProportionalZone = 1e-3
    gc.SetFrictionPairings(np.full((1, 1), MU))
    k_nodes = K * weights
    k_triangle = TRIANGLE_STIFFNESS_FACTOR * float(k_nodes.max())
    c = 2.0 * ZETA * math.sqrt(K)
    for node, k, w in zip(nodes, k_nodes, weights):
        marker = mbs.AddMarker(eii.MarkerNodePosition(nodeNumber=node))
        gc.AddSphereWithMarker(marker, radius=R, contactStiffness=float(k * k_triangle / (k_triangle - k)),
                               contactDamping=float(c * w), frictionMaterialIndex=0)
        mbs.AddLoad(eii.LoadForceVector(markerNumber=marker, loadVector=[0.0, -G * float(w), 0.0]))
    points, triangles = strip_triangles(facets.vertices, -1.0)
    gc.AddTrianglesRigidBodyBased(rigidBodyMarkerIndex=ground_marker, contactStiffness=k_triangle, contactDamping=0.0,
                                  frictionMaterialIndex=0, pointList=points.tolist(), triangleList=triangles.tolist(),
                                  staticTriangles=True)
    lo, hi = facets.vertices.min(axis=0) - 3.0, facets.vertices.max(axis=0) + 3.0
    gc.SetSearchTreeCellSize(numberOfCells=[100, 100, 1])
    gc.SetSearchTreeBox(pMin=[lo[0], lo[1], -2 * STRIP_HALF_WIDTH], pMax=[hi[0], hi[1], 2 * STRIP_HALF_WIDTH])
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = sc.t_end
    settings.timeIntegration.verboseMode = 0
    settings.timeIntegration.endTime = sc.t_end
    settings.timeIntegration.numberOfSteps = int(sc.t_end / 1e-3)
    settings.timeIntegration.automaticStepSize = True
    settings.timeIntegration.absoluteTolerance = tolerance
    settings.timeIntegration.relativeTolerance = 0.0
    settings.timeIntegration.minimumStepSize = 1e-12
    start = time.perf_counter()
    mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.DOPRI5)
    wall = time.perf_counter() - start
    state = np.array([mbs.GetNodeOutput(n, exu.OutputVariableType.Position)[:2] for n in nodes])
    return np.column_stack([np.interp(PROBES, x1, state[:, 0]), np.interp(PROBES, x1, state[:, 1])]), wall


def compute(fast: bool = False) -> dict:
    """The three comparisons (fast: t_end = 0.3, n = 1, 16 elements)."""
    start = time.perf_counter()
    t_end = 0.3 if fast else 2.0
    ds = 0.05
    exudyn = {"solver": "DOPRI5", "tolerance": 1e-11, "max_step": 0.01}     # GeneralContact on its facets
    out = {"t_end": t_end}
    n_cross = 1 if fast else 4
    same = fb.simulate(scenario(n_cross, t_end, ds, "facets"))
    exu_facets = fb.simulate(scenario(n_cross, t_end, ds), "exudyn", **exudyn)
    exact = fb.simulate(scenario(n_cross, t_end, ds))
    out["same_facets"] = differences(probes(same), probes(exu_facets))
    out["exact_vs_facets"] = differences(probes(exact), probes(exu_facets))
    out["bound"] = ds ** 2 / (8.0 * RHO) + G / (2.0 * K)
    out["sagitta"] = ds ** 2 / (8.0 * RHO)
    out["n_cross"], out["ds"] = n_cross, ds
    out["settled"] = float(np.abs(exu_facets.velocity[-1]).max())
    n_elements = 16 if fast else 64
    facets = Facets.from_curve(valley(), ds)
    mesh, mesh_wall = mesh_run(scenario(1, t_end, ds), n_elements, facets)
    coarse, _ = mesh_run(scenario(1, t_end, ds), n_elements // 2, facets) if not fast else (mesh, 0.0)
    out["mesh_accuracy"] = differences(mesh, coarse)
    out["n_elements"], out["mesh_wall"] = n_elements, mesh_wall
    rows = []
    for n in ((1,) if fast else (1, 2, 3, 4, 6, 8)):
        sol = fb.simulate(scenario(n, t_end, ds), "exudyn", **exudyn)
        rows.append({"n": n, "error": differences(probes(sol), mesh), "wall": sol.wall_time,
                     "sag": float(probes(sol)[0, 1] - probes(sol)[2, 1])})
    out["rows"] = rows
    out["mesh_sag"] = float(mesh[0, 1] - mesh[2, 1])
    out["wall"] = time.perf_counter() - start
    return out


def markdown(r: dict) -> str:
    lines = ["# A body settling into a curved valley (rho = 2) under gravity, with contact", "",
             f"Generated by `.venv/bin/python -m validation.contact_curved --publish` ({r['wall']:.0f} s). "
             f"k = {K:g}, zeta = {ZETA:g}, mu = {MU:g}, R = {R:g}, g = {G:g}; compared at t = {r['t_end']:g} "
             f"(largest velocity then {r['settled']:.1e}): the axis points X1 = 0, 1/4, 1/2, 3/4, 1.", "",
             "| comparison | max position difference | its radial part | bound |", "|---|---|---|---|",
             f"| standalone vs Exudyn, both on facets ds = {r['ds']:g}, n = {r['n_cross']} | "
             f"{r['same_facets']['all']:.2e} | {r['same_facets']['radial']:.2e} | integrator tolerance (standalone "
             "rtol 1e-9, atol 1e-11; Exudyn 1e-11) |",
             f"| standalone on the exact curve vs Exudyn on facets ds = {r['ds']:g} | "
             f"{r['exact_vs_facets']['all']:.2e} | {r['exact_vs_facets']['radial']:.2e} | radial: sagitta "
             f"ds^2 / (8 rho) + g / (2k) = {r['bound']:.2e} |", "",
             "The bound on the rest height (the radial part): in a valley a facet lies above the curve by up to its "
             f"sagitta ds^2 / (8 rho) = {r['sagitta']:.2e}, and above a concave corner, in the wedge where the "
             "feet on both facets lie inside them, GeneralContact counts both (docs/contact.md), which halves the "
             "penetration g / k there: a station rests up to g / (2k) higher. On a convex part the sagitta alone "
             "bounds it. Along the valley the facets act otherwise: "
             f"their normals tilt from the curve's by up to ds / (2 rho) = {r['ds'] / (2 * RHO):.3g}, so while the "
             "body slides during its fall the tangential loads differ by that fraction of the normal ones, and "
             "with friction it sticks a little elsewhere.", "",
             f"Reduced FFRF body (Exudyn) vs {r['n_elements']} quadratic ObjectBeamGeometricallyExact2D elements "
             f"with the same contact law on the same facets (DOPRI5 at absolute tolerance 1e-8, "
             f"{r['mesh_wall']:.0f} s); {r['n_elements'] // 2} elements differ from it by "
             f"{r['mesh_accuracy']['all']:.1e} ({r['mesh_accuracy']['radial']:.1e} radially). Sag = height of "
             f"the ends above the middle (mesh: {r['mesh_sag']:.6f}; the valley's own over x = +-0.5: "
             f"{RHO - math.sqrt(RHO ** 2 - 0.25):.6f}).", "",
             "| n | max position difference vs the mesh | its radial part | sag | run time (s) |",
             "|---|---|---|---|---|"]
    for row in r["rows"]:
        lines.append(f"| {row['n']} | {row['error']['all']:.2e} | {row['error']['radial']:.2e} | {row['sag']:.6f} | "
                     f"{row['wall']:.1f} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    """Command line: ``--fast``, ``--out DIR`` or ``--publish``; writes ``contact_curved.md``."""
    return table_main("contact_curved.md", compute, markdown, __doc__, argv)


if __name__ == "__main__":
    raise SystemExit(main())
