"""Every variant the Exudyn engine declares, in both engines: times, the bare FFRF body's floor, the agreement.

For each variant (a short run from the offset start, head 0.2 off the path, 0.3 rad turned) it prints one row:

* Exudyn: the engine's default run (``fb.simulate(sc, "exudyn")``: its solver, its loads' form, its step from the
  scenario's tolerance) -- wall time and what it ran;
* standalone: ``fb.simulate(sc)`` at the same scenario -- wall time; their ratio;
* the floor: the bare FFRF body (no feedback, no loads, linear elasticity) at the same fixed step with the same
  solver as the scene's fixed-step run (generalized-alpha at h = 0.01 for the implicit variants; RK67 at
  h = 0.01 for the explicit ones, whose adaptive steps have no fixed counterpart) and that scene's time: overhead =
  scene / floor. For held loads also the share of the run spent in Python (``hold_python_seconds``) and
  ``wall / (wall - Python)``: the cost of the one Python call per step apart from the Newton iterations the loads'
  dynamics need (the bare body at rest converges in one); and both runs' Newton iterations with the time per
  iteration, scene over bare body (the overhead at the same Newton work);
* for the implicit variants a second floor, the bare body along the scene's motion (:class:`AlongScene`: set to
  the scene's state at every output time, so that it does the body's own Newton work on that motion; at rest it
  needs one iteration per step), and the overhead over it;
* the agreement of the two default runs (head, theta, the modal coordinates' largest difference over their peak).

With ``--tight`` each variant also runs both engines at ``rtol=1e-10`` (Exudyn: Richardson extrapolation to the
accuracy that asks, 1e-6) and prints their agreement and Exudyn's estimated error.

With ``--dropped`` it runs only a body dropped onto the path (contact on): the fixed-step runs' errors at the
Richardson steps, and what the rtol 1e-10 run estimates and delivers.

    python bench/bench_exudyn_variants.py [--t-end 10] [--n 2] [--repeat 2] [--tight] [--only NAME] [--dropped]

The machine's load (``os.getloadavg``) is printed first and last; times are the least of ``--repeat`` runs (the
scene's and the floors' fixed-step runs interleaved).
"""

from __future__ import annotations

import argparse
import os
import time

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import warnings  # noqa: E402

import numpy as np  # noqa: E402

import exu_floatbeam as fb  # noqa: E402
from exu_floatbeam.exudyn_model import build_system  # noqa: E402
from exu_floatbeam.exudyn_model.accuracy import MAX_HALVINGS, START_STEP, fitted_step  # noqa: E402
from exu_floatbeam.exudyn_model.body import PLANE  # noqa: E402
from exu_floatbeam.exudyn_model.options import IMPLICIT_SOLVERS  # noqa: E402
from exu_floatbeam.exudyn_model.solver import _settings, integrate_trusted  # noqa: E402

OFFSET = dict(initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3)
FRICTION = fb.PlaneFrictionLaw(forward=0.1, backward=0.3, lateral=0.5)
CONFORMING = dict(orientation_target=fb.MeanAxis(acceleration_feedforward=1.0), curvature_feedforward=1.0,
                  spring_reaction=True, basis="curvature")
# name -> Scenario fields (beyond the paper scenario's, dynamic); every declared choice appears in one row
VARIANTS = {
    "paper (frame/modal, free_free, linear)": {},
    "frame/nodal": dict(shape_feedback="nodal"),
    "frame/modal, krylov exact_strain": dict(basis="krylov", elastic="exact_strain"),
    "frame/modal, attachment, gap": dict(basis="attachment", gap=(0.0, 0.02)),
    "section/nodal (physical)": dict(head_feedback="section", shape_feedback="nodal"),
    "section/modal": dict(head_feedback="section"),
    "section/nodal, krylov exact_strain (accurate)": dict(head_feedback="section", shape_feedback="nodal",
                                                          basis="krylov", elastic="exact_strain"),
    "conforming (mean_axis + feedforward, curvature ff, reaction)": CONFORMING,
    "conforming, section head": dict(CONFORMING, head_feedback="section"),
    "section/nodal, plane friction": dict(head_feedback="section", shape_feedback="nodal", plane_friction=FRICTION),
    "section/nodal, gravity + modal damping": dict(head_feedback="section", shape_feedback="nodal", gravity=0.1,
                                                   modal_damping=0.02),
    "frame/modal, plane friction": dict(plane_friction=FRICTION),
    "section/nodal, substrate contact + gravity": "contact",
}
R_CONTACT = 0.05
FLOOR_STEP = 0.01


def load_text() -> str:
    one, five, _ = os.getloadavg()
    return f"machine load {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores"


def scenario(fields, n: int, t_end: float, **extra):
    if fields == "contact":     # path following over the paper's path resting on it (no offset start)
        contact = fb.Contact(stiffness=1e3, radius=R_CONTACT, friction=0.2, segment_length=0.05, geometry="facets")
        return fb.paper_scenario(deformation="dynamic", n_modes=n, t_end=t_end, output_step=0.25, gravity=1.0,
                                 head_feedback="section", shape_feedback="nodal",
                                 gains=fb.ControlGains(shape_gain=0.0), gap=(0.0, -R_CONTACT), contact=contact,
                                 initial_head_offset=(0.0, R_CONTACT), **extra)
    kw = dict(deformation="dynamic", n_modes=n, t_end=t_end, output_step=0.25, **OFFSET)
    fields = dict(fields)
    basis, elastic = fields.pop("basis", "free_free"), fields.pop("elastic", "linear")
    return fb.paper_scenario(**kw, **fields, **extra).replace(basis=basis, elastic=elastic)


CPU = {}      # the least CPU seconds (time.process_time) of the last timed() call, by its label


def timed(function, repeat: int, label: str | None = None):
    best, best_cpu, result = float("inf"), float("inf"), None
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = function()
        best = min(best, time.perf_counter() - start)
        best_cpu = min(best_cpu, time.process_time() - start_cpu)
    if label is not None:
        CPU[label] = best_cpu
    return result, best


class AlongScene:
    """A watcher of the bare body's run (``integrate_trusted``'s ``watch``): after each output interval it sets the
    body's state to the scene's there, so the bare body moves as the scene does (its own Newton work along the
    scene's motion) without the scene's loads."""

    def __init__(self, mbs, items, t_eval, states):
        self.mbs, self.states = mbs, states
        self.row = {float(t): k for k, t in enumerate(t_eval)}
        ltg = np.asarray(mbs.systemData.GetObjectLTGODE2(items.object), dtype=np.int64)
        self.where = np.concatenate([ltg[list(PLANE)], ltg[6:]])
        self.n = items.body.n_coordinates

    def check(self, t: float) -> None:
        k = self.row.get(float(t))
        if k is None:
            return
        data = self.mbs.systemData
        q, v = np.array(data.GetODE2Coordinates()), np.array(data.GetODE2Coordinates_t())
        q[self.where], v[self.where] = self.states[k, :self.n], self.states[k, self.n:]
        data.SetODE2Coordinates(q)
        data.SetODE2Coordinates_t(v)


def fixed_step_run(sc, method: str, path_following: bool = True, along=None):
    """(wall, Python seconds of the held loads, Newton iterations, states at the output times) of one fixed-step
    run; the bare body without feedback and loads, at rest at the scene's start, or (``along``: the scene's states)
    set to the scene's state at every output time."""
    if not path_following:
        sc = sc.replace(elastic="linear", gravity=0.0, plane_friction=None, contact=None, modal_damping=0.0)
    solver = "GeneralizedAlpha" if method in IMPLICIT_SOLVERS else "DOPRI5"
    system = build_system(sc, solver=solver, implicit_step=FLOOR_STEP, path_following=path_following)
    fixed = method if method in IMPLICIT_SOLVERS else "RK67"
    t_eval = sc.output_times()
    watch = () if along is None else (AlongScene(system.mbs, system.items, t_eval, along),)
    start = time.perf_counter()
    if fixed == "RK67" and along is None:   # a fixed-step explicit run (SolveDynamic: RK67 takes no step control)
        system.mbs.SolveDynamic(_settings(sc.t_end, 0.0, FLOOR_STEP, "RK67"))
        states = None
    else:
        states = integrate_trusted(system.mbs, system.items, t_eval, 0.0, FLOOR_STEP, fixed, 10 ** 6,
                                   held=system.held, watch=watch)
    wall = time.perf_counter() - start
    solver = system.mbs.sys.get("dynamicSolver")
    newton = int(solver.it.newtonStepsCount) if fixed != "RK67" and solver is not None else 0
    return wall, system.held.python_time if system.held is not None else 0.0, newton, states


def row(name: str, fields, args) -> None:
    sc = scenario(fields, args.n, args.t_end)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")        # the per-iteration note of a user's load, accuracy not met
        fb.simulate(sc.replace(t_end=0.5))                  # compile the standalone kernels of this variant first
        exudyn, t_exudyn = timed(lambda: fb.simulate(sc, "exudyn"), args.repeat, "exudyn")
        standalone, t_standalone = timed(lambda: fb.simulate(sc), args.repeat, "standalone")
        method = exudyn.info.method
        scene, floor, along = [], [], []
        for _ in range(args.repeat):     # interleaved: the machine's drift shared by the three
            scene.append(fixed_step_run(sc, method))
            floor.append(fixed_step_run(sc, method, path_following=False))
            if scene[-1][3] is not None:
                along.append(fixed_step_run(sc, method, path_following=False, along=scene[-1][3]))
        scene, python, newton, _ = min(scene, key=lambda r: r[0])
        floor, _, floor_newton, _ = min(floor, key=lambda r: r[0])
        along, _, along_newton, _ = min(along, key=lambda r: r[0]) if along else (None, None, 0, None)
    d = exudyn.info.details
    agree = fb.agreement(standalone, exudyn)
    how = f"{method}, loads {d.get('loads')}"
    if "accuracy_estimate" in d and d["accuracy_estimate"] is not None:
        how += f", steps {d['implicit_runs']}, estimate {d['accuracy_estimate']:.1e}"
    elif "implicit_step" in d:
        how += f", step {d['implicit_step']:g}"
    python_part = f", Python {python / scene:.0%} of it, wall/(wall - Python) {scene / (scene - python):.2f}" \
        if python else ""
    if newton and floor_newton:     # the same Newton work: the time per Newton iteration, scene over bare body
        python_part += (f", Newton iterations {newton} vs {floor_newton}, per iteration overhead "
                        f"{(scene / newton) / (floor / floor_newton):.2f}")
    if along is not None:
        python_part += (f"; bare body along the scene's motion {along:.2f} s ({along_newton} Newton iterations), "
                        f"overhead {scene / along:.2f}")
    print(f"{name}: Exudyn {t_exudyn:.2f} s (CPU {CPU['exudyn']:.2f} s; {how}); standalone {t_standalone:.2f} s "
          f"(CPU {CPU['standalone']:.2f} s; {standalone.info.method}); "
          f"ratio {t_exudyn / t_standalone:.1f}; fixed step {FLOOR_STEP:g}: scene {scene:.2f} s, bare body at rest "
          f"{floor:.2f} s, overhead {scene / floor:.2f}{python_part}; agreement head {agree.head:.1e}, theta "
          f"{agree.theta:.1e}, modal {agree.modal:.1e} of the peaks", flush=True)
    if args.tight:
        tight = sc.replace(rtol=1e-10, atol=1e-12)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            (a, b), wall = timed(lambda: (fb.simulate(tight), fb.simulate(tight, "exudyn")), 1)
        agree, d = fb.agreement(a, b), b.info.details
        estimate = d.get("accuracy_estimate")
        print(f"    rtol 1e-10: agreement head {agree.head:.1e}, theta {agree.theta:.1e}, modal "
              f"{agree.modal_absolute:.1e} (absolute); Exudyn {b.info.method}"
              + (f", estimate {estimate:.1e} ({'met' if d['accuracy_met'] else 'NOT met'}), "
                 f"{len(d['implicit_runs'])} runs down to h = {d['implicit_runs'][-1]:.2g}"
                 if estimate is not None else "")
              + f"; both runs {wall:.1f} s", flush=True)


def dropped() -> None:
    """A body dropped onto the path (contact on, the small start offset plus the radius): its fixed-step runs at the
    Richardson steps and a fine one against the standalone engine at rtol 1e-10, and the Exudyn run at that
    tolerance (its estimate, whether met, its difference)."""
    contact = fb.Contact(stiffness=1e3, radius=R_CONTACT, friction=0.2, segment_length=0.05, geometry="exact")
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=2.0, output_step=0.25, gravity=1.0,
                           head_feedback="section", shape_feedback="nodal", gains=fb.ControlGains(shape_gain=0.0),
                           gap=(0.0, -R_CONTACT), contact=contact, initial_head_offset=(0.0, 0.02 + R_CONTACT),
                           initial_angle_offset=0.03)
    tight = sc.replace(rtol=1e-10, atol=1e-12)
    reference = fb.simulate(tight)
    steps = [fitted_step(START_STEP, sc.output_step) / 2 ** k for k in range(MAX_HALVINGS + 1)] + [5e-5]
    offs = [fb.agreement(reference, fb.simulate(sc, "exudyn", implicit_step=h)).head for h in steps]
    print("dropped body, fixed steps: " + ", ".join(f"h = {h:.2g}: {off:.1e}" for h, off in zip(steps, offs)),
          flush=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        exudyn = fb.simulate(tight, "exudyn")
    d, agree = exudyn.info.details, fb.agreement(reference, exudyn)
    print(f"dropped body, rtol 1e-10: estimate {d['accuracy_estimate']:.1e} "
          f"({'met' if d['accuracy_met'] else 'NOT met'}), ratio {d['convergence_ratio']}, "
          f"off head {agree.head:.1e}, theta {agree.theta:.1e}", flush=True)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--t-end", type=float, default=10.0, help="the runs' end time (default 10)")
    parser.add_argument("--n", type=int, default=2, help="modes per field (default 2)")
    parser.add_argument("--repeat", type=int, default=2, help="runs per timing (the least counts)")
    parser.add_argument("--tight", action="store_true", help="also the agreement at rtol 1e-10")
    parser.add_argument("--only", default=None, help="only the variants whose name contains this")
    parser.add_argument("--dropped", action="store_true", help="only the body dropped onto the path, at rtol 1e-10")
    args = parser.parse_args(argv)
    print(load_text(), flush=True)
    if args.dropped:
        dropped()
        print(load_text(), flush=True)
        return
    for name, fields in VARIANTS.items():
        if args.only is None or args.only in name:
            row(name, fields, args)
    print(load_text(), flush=True)


if __name__ == "__main__":
    main()
