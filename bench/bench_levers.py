"""The measurements behind the speed notes in the README (n = 1 unless stated), in one run.

  1. the moving target and the paper path's closest points: closed form against the general evaluation;
  2. an empty Python ``forceUserFunction`` on the FFRF object against none (fixed-step RK67, t in [0, 100]):
     the floor of any Python distributed feedback in ``overhead_ratio``;
  3. Exudyn DOPRI5 evaluations of the shape feedback on t in [0, 100] at tolerances 1e-6, 1e-8, 1e-10
     (stability-bound steps: the count hardly changes), and ODE23's at 1e-8;
  4. ODE23 against DOPRI5 at 1e-8 from the offset start (0.2, 0.3 rad), t in [0, 100], against a standalone
     reference at rtol 1e-10;
  5. whether recording a named Exudyn symbolic vector of 7 and of 8 entries survives, and whether a symbolic
     forceUserFunction on the FFRF object can read its coordinates (each in a subprocess);
  5b. a plain Exudyn rigid body whose x or rotZ coordinate passes -1.0 at tolerance 1e-12 (and the controls:
     1e-10, the angle carried in the reference coordinates, a crossing of -0.5), each in a subprocess;
  6. the standalone dynamic n = 4 run, t in [0, 50], rtol 1e-8: right-hand sides of DOP853, RK45, RK23, LSODA
     and their error against DOP853 at rtol 1e-12; DOP853 on modulated modal coordinates (a Lawson
     transformation that integrates the free elastic vibration exactly); the cost of one right-hand side.

    python bench/bench_levers.py
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import tempfile
import time
import timeit

import exudyn as exu
import numpy as np

import exu_floatbeam as fb
from exu_floatbeam.analysis import agreement
from exu_floatbeam.exudyn_model import build_system, integrate, simulate, simulation_settings
from exu_floatbeam.model.control import target_state
from exu_floatbeam.substrate import Curve


@dataclasses.dataclass(frozen=True)
class _GeneralPaperPath(fb.PaperPath):
    """The paper's path without its closed form: Curve.frame's general evaluation."""

    def frame_expressions(self, s, ops, branch=None):
        return None


def per_call(fn, number=2000) -> float:
    return min(timeit.repeat(fn, number=number, repeat=5)) / number * 1e6


def closed_forms() -> None:
    path, general = fb.PaperPath(), _GeneralPaperPath()
    print(f"target at t = 123.4: closed form {per_call(lambda: target_state(path, 0.03, 123.4)):.1f} us, "
          f"general {per_call(lambda: target_state(general, 0.03, 123.4)):.1f} us")
    for n in (16, 34):
        x = np.linspace(2.0, 3.0, n)
        pts = np.column_stack([x, 5.0 - 0.5 * x])
        print(f"closest points of {n} points: closed form {per_call(lambda pts=pts: path.project(pts)):.1f} us, "
              f"general search {per_call(lambda pts=pts: Curve.project(path, pts)):.1f} us")


def empty_user_function(t_end=500.0, repeat=3) -> None:
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=t_end)
    zeros = np.zeros(6 + 3 * sc.n_modes)
    times = {}
    for name, uf in (("none", None), ("empty", lambda mbs, t, i, q, q_t: zeros),
                     ("asarray", lambda mbs, t, i, q, q_t: (np.asarray(q), zeros)[1])):
        runs = []
        for _ in range(repeat):
            system = build_system(sc, path_following=False)
            mbs = system.mbs
            if uf is not None:
                mbs.SetObjectParameter(system.items.object, "forceUserFunction", uf)
                mbs.Assemble()
            start = time.perf_counter()
            mbs.SolveDynamic(simulation_settings(t_end, max_step=0.02, solver="RK67"))
            runs.append(time.perf_counter() - start)
        times[name] = min(runs)
    print(f"fixed-step RK67 h = 0.02, t in [0, {t_end:g}], best of {repeat}: no user function {times['none']:.3f} s; "
          f"an empty forceUserFunction {times['empty'] / times['none']:.2f}x; with one np.asarray of q "
          f"{times['asarray'] / times['none']:.2f}x")


def evaluations(t_end=100.0) -> None:
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=t_end)
    for solver, tol in (("DOPRI5", 1e-6), ("DOPRI5", 1e-8), ("DOPRI5", 1e-10), ("ODE23", 1e-8)):
        system = build_system(sc, closest_points="stage")   # every stage evaluates the feedback
        following = system.following
        count = [0]
        shape_loads = following.feedback.shape_loads

        def counted(zeta, count=count, shape_loads=shape_loads):
            count[0] += 1
            return shape_loads(zeta)

        following.feedback.shape_loads = counted
        integrate(system.mbs, system.items, sc.output_times(), tolerance=tol, max_step=0.5, solver=solver)
        print(f"{solver} tol {tol:g}, t in [0, {t_end:g}]: {count[0]} shape-feedback evaluations", flush=True)


def ode23_accuracy(t_end=100.0) -> None:
    kw = dict(deformation="dynamic", n_modes=1, t_end=t_end, initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3)
    reference = fb.simulate(fb.paper_scenario(rtol=1e-10, atol=1e-12, **kw), "galerkin")
    sc = fb.paper_scenario(**kw)
    for solver in ("DOPRI5", "ODE23"):
        start = time.perf_counter()
        sol = simulate(sc, tolerance=1e-8, max_step=0.5, solver=solver)
        a = agreement(reference, sol)
        print(f"offset start, {solver} tol 1e-8: {time.perf_counter() - start:.2f} s; vs reference head "
              f"{a.head:.1e}, theta {a.theta:.1e}, modal {a.modal_absolute:.1e} absolute", flush=True)


def symbolic_vector_sizes() -> None:
    code = ("import exudyn as exu; es = exu.symbolic; es.SetRecording(True); "
            "q = es.Vector('q', [0.0] * {n}); y = 2.0 * q[0] + q[{n} - 1]; es.SetRecording(False)")
    for n in (7, 8):
        r = subprocess.run([sys.executable, "-c", code.format(n=n)], capture_output=True, text=True)
        print(f"recording a named symbolic vector of {n} entries: "
              + ("fine" if r.returncode == 0 else f"the interpreter dies (exit {r.returncode}: "
                 f"{r.stderr.strip().splitlines()[-1] if r.stderr.strip() else 'no message'})"), flush=True)


SYMBOLIC_FFRF = """
import exudyn as exu, exu_floatbeam as fb
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exu_floatbeam.exudyn_model import add_float_beam
beam = fb.paper_beam(); SC = exu.SystemContainer(); mbs = SC.AddSystem()
items = add_float_beam(mbs, beam, fb.modal_basis(beam, 1))
def force(mbs, t, itemNumber, q, q_t):
    return [0.0] * 7 + [1e-3 * q[0], 0.0]
CreateSymbolicUserFunction(mbs, force, "forceUserFunction", items.object)
"""


def symbolic_ffrf_force() -> None:
    r = subprocess.run([sys.executable, "-c", SYMBOLIC_FFRF], capture_output=True, text=True)
    last = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else "no message"
    print("a symbolic forceUserFunction on the FFRF object reading q[0]: "
          + ("records" if r.returncode == 0 else f"fails (exit {r.returncode}: {last})"), flush=True)


RIGID_BODY_CROSSING = """
import sys, tempfile, exudyn as exu, exudyn.itemInterface as eii
from exudyn.utilities import InertiaCuboid
exu.config.outputDirectory = tempfile.mkdtemp()
index, reference, initial, tol = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
coordinates, velocities, references = [0.0] * 6, [0.0] * 6, [0.0] * 6
coordinates[index], velocities[index], references[index] = initial, -1e-3, reference
SC = exu.SystemContainer(); mbs = SC.AddSystem()
inertia = InertiaCuboid(density=1.0, sideLengths=[1.0, 0.1, 0.1])
node = mbs.AddNode(eii.NodeRigidBodyRxyz(referenceCoordinates=references, initialCoordinates=coordinates,
                                         initialVelocities=velocities))
mbs.AddObject(eii.ObjectRigidBody(physicsMass=inertia.mass, physicsInertia=inertia.GetInertia6D(), nodeNumber=node))
mbs.Assemble()
s = exu.SimulationSettings(); s.solution.file.write = False; s.timeIntegration.verboseMode = 0
s.timeIntegration.endTime = 20.0; s.timeIntegration.numberOfSteps = 400
s.timeIntegration.absoluteTolerance = s.timeIntegration.relativeTolerance = tol
mbs.SolveDynamic(s, solverType=exu.DynamicSolverType.DOPRI5)
"""


def rigid_body_through_minus_one(timeout=30.0) -> None:
    """A plain Exudyn rigid body whose coordinate passes -1.0 slowly (rate 1e-3), DOPRI5, bare SolveDynamic."""
    cases = (("rotZ", 5, 0.0, -0.99, 1e-12), ("x", 0, 0.0, -0.99, 1e-12), ("rotZ", 5, 0.0, -0.99, 1e-10),
             ("rotZ, angle in the reference coordinates", 5, -0.99, 0.0, 1e-12),
             ("rotZ through -0.5", 5, 0.0, -0.49, 1e-12))
    for name, index, reference, initial, tol in cases:
        try:
            r = subprocess.run([sys.executable, "-c", RIGID_BODY_CROSSING, str(index), str(reference), str(initial),
                                str(tol)], capture_output=True, text=True, timeout=timeout)
            verdict = "passes" if r.returncode == 0 else f"fails (exit {r.returncode})"
        except subprocess.TimeoutExpired:
            verdict = f"hangs (killed after {timeout:g} s; the crossing is at t = 10, a healthy run takes < 1 s)"
        print(f"rigid body (NodeRigidBodyRxyz), {name} from {reference + initial:g}, DOPRI5 tol {tol:g}: {verdict}",
              flush=True)


def integrators(t_end=50.0) -> None:
    from scipy.integrate import solve_ivp

    from exu_floatbeam.galerkin import GalerkinModel, GalerkinOptions

    sc = fb.paper_scenario(deformation="dynamic", n_modes=4, t_end=t_end, rtol=1e-8, atol=1e-10)
    model = GalerkinModel(sc, options=GalerkinOptions(backend="numpy"))   # the levers of the numpy implementation
    y0, t_eval, nc = model.initial_state(), sc.output_times(), model.n_coordinates
    ref = solve_ivp(model.rhs, (0.0, t_end), y0, method="DOP853", t_eval=t_eval, rtol=1e-12, atol=1e-14).y.T
    for method in ("DOP853", "RK45", "RK23", "LSODA"):
        model.n_rhs = 0
        start = time.perf_counter()
        y = solve_ivp(model.rhs, (0.0, t_end), y0, method=method, t_eval=t_eval, rtol=sc.rtol, atol=sc.atol).y.T
        took = time.perf_counter() - start
        print(f"standalone n = 4, t in [0, {t_end:g}], {method} rtol {sc.rtol:g}: {model.n_rhs} right-hand sides, "
              f"{took:.2f} s ({took / model.n_rhs * 1e6:.0f} us each); head error "
              f"{np.abs(y[:, :2] - ref[:, :2]).max():.1e}, modal {np.abs(y[:, 3:nc] - ref[:, 3:nc]).max():.1e}",
              flush=True)
    dominant_error(model, y0, t_eval)
    modulated_coordinates(model, y0, t_eval, ref)
    rhs_cost(model, ref[-1])


def dominant_error(model, y0, t_eval) -> None:
    """Which state component sets DOP853's step: the largest scaled 5th-order error estimate of each attempt."""
    from scipy.integrate import DOP853, solve_ivp

    counts = np.zeros(len(y0), dtype=int)

    class Recording(DOP853):
        def _estimate_error_norm(self, K, h, scale):
            counts[np.argmax(np.abs(K.T @ self.E5 / scale))] += 1
            return super()._estimate_error_norm(K, h, scale)

    sc, n = model.scenario, model.n
    solve_ivp(model.rhs, (t_eval[0], t_eval[-1]), y0, method=Recording, rtol=sc.rtol, atol=sc.atol)
    names = ["d1", "d2", "theta"] + [f"{f}{j + 1}" for f in "abc" for j in range(n)]
    names += [name + "_dot" for name in names]
    ranked = np.argsort(-counts)[:3]
    print(f"standalone n = 4, DOP853 rtol {sc.rtol:g}: largest scaled error estimate in "
          + ", ".join(f"{names[i]} ({counts[i]} of {counts.sum()} attempts)" for i in ranked), flush=True)


class _Modulated:
    """The dynamic right-hand side in modulated modal coordinates (a Lawson transformation), for measuring only.

    With ``M_ff phi = K_L phi / omega^2`` (``K_L`` the stiffness plus the linear part of the modal shape feedback)
    and ``q = Phi eta``, the state ``(omega eta, eta_dot) = R(omega t) z`` turns every free elastic vibration
    into a constant ``z``: ``z' = (-sin(omega t) nu, cos(omega t) nu)``, ``nu = eta_ddot + omega^2 eta``.
    """

    def __init__(self, model):
        from scipy.linalg import eigh

        b, sc, n = model.body, model.scenario, model.n
        stiffness = b.stiffness.copy()
        stiffness[n:2 * n, n:2 * n] += sc.gains.shape_gain * model.loads.w_stations.T @ model.loads.w_weighted
        self.omega2, self.phi = eigh(stiffness, b.modal_mass)
        self.omega, self.project = np.sqrt(self.omega2), self.phi.T @ b.modal_mass
        self.model, self.nc, self.m = model, model.n_coordinates, 3 * n

    def state(self, t, z):
        m, om = self.m, self.omega
        c, s = np.cos(om * t), np.sin(om * t)
        z1, z2 = z[3:3 + m], z[3 + m:3 + 2 * m]
        return np.concatenate([z[:3], self.phi @ ((c * z1 + s * z2) / om), z[3 + 2 * m:], self.phi @ (c * z2 - s * z1)])

    def modulated(self, t, y):
        nc, om = self.nc, self.omega
        a1, a2 = om * (self.project @ y[3:nc]), self.project @ y[nc + 3:]
        c, s = np.cos(om * t), np.sin(om * t)
        return np.concatenate([y[:3], c * a1 - s * a2, s * a1 + c * a2, y[nc:nc + 3]])

    def rhs(self, t, z):
        nc = self.nc
        y = self.state(t, z)
        y_dot = self.model.rhs(t, y)
        nu = self.project @ y_dot[nc + 3:] + self.omega2 * (self.project @ y[3:nc])
        c, s = np.cos(self.omega * t), np.sin(self.omega * t)
        return np.concatenate([y_dot[:3], -s * nu, c * nu, y_dot[nc:nc + 3]])


def modulated_coordinates(model, y0, t_eval, ref) -> None:
    from scipy.integrate import solve_ivp

    sc, nc, lawson = model.scenario, model.n_coordinates, _Modulated(model)
    model.n_rhs = 0
    start = time.perf_counter()
    sol = solve_ivp(lawson.rhs, (t_eval[0], t_eval[-1]), lawson.modulated(0.0, y0), method="DOP853", t_eval=t_eval,
                    rtol=sc.rtol, atol=sc.atol)
    took = time.perf_counter() - start
    y = np.array([lawson.state(t, z) for t, z in zip(sol.t, sol.y.T)])
    print(f"standalone n = 4, t in [0, {t_eval[-1]:g}], DOP853 rtol {sc.rtol:g} on modulated modal coordinates "
          f"(Lawson): {model.n_rhs} right-hand sides, {took:.2f} s; head error "
          f"{np.abs(y[:, :2] - ref[:, :2]).max():.1e}, theta {np.abs(y[:, 2] - ref[:, 2]).max():.1e}, modal "
          f"{np.abs(y[:, 3:nc] - ref[:, 3:nc]).max():.1e}, "
          f"modal rates {np.abs(y[:, nc + 3:] - ref[:, nc + 3:]).max():.1e}",
          flush=True)


def rhs_cost(model, y) -> None:
    """Cost of one standalone n = 4 right-hand side at a state on the arch, and of its closest points."""
    nc, t = model.n_coordinates, 50.0
    zeta = y[:nc]
    points = model.loads.shape_points(zeta)
    total = per_call(lambda: model.rhs(t, y))
    closest = per_call(lambda: model.scenario.substrate.project(points))
    print(f"standalone n = 4 right-hand side: {total:.0f} us, of which the closest points of the "
          f"{len(points)} stations {closest:.0f} us", flush=True)


def main(argv=None) -> None:
    exu.config.outputDirectory = tempfile.mkdtemp(prefix="bench_levers_")
    closed_forms()
    empty_user_function()
    evaluations()
    ode23_accuracy()
    symbolic_vector_sizes()
    symbolic_ffrf_force()
    rigid_body_through_minus_one()
    integrators()


if __name__ == "__main__":
    main()
