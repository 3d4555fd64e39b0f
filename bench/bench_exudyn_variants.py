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
  dynamics need (the bare body at rest converges in one);
* the agreement of the two default runs (head, theta, the modal coordinates' largest difference over their peak).

With ``--tight`` each variant also runs both engines at ``rtol=1e-10`` (Exudyn: Richardson extrapolation to the
accuracy that asks, 1e-6) and prints their agreement and Exudyn's estimated error.

    python bench/bench_exudyn_variants.py [--t-end 10] [--n 2] [--repeat 2] [--tight] [--only NAME]

The machine's load (``os.getloadavg``) is printed first and last; times are the least of ``--repeat`` runs.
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


def timed(function, repeat: int):
    best, result = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return result, best


def fixed_step_run(sc, method: str, path_following: bool = True) -> tuple[float, float]:
    """(wall, Python seconds of the held loads) of one fixed-step run; the bare body without feedback and loads."""
    if not path_following:
        sc = sc.replace(elastic="linear", gravity=0.0, plane_friction=None, contact=None, modal_damping=0.0)
    solver = "GeneralizedAlpha" if method in IMPLICIT_SOLVERS else "DOPRI5"
    system = build_system(sc, solver=solver, implicit_step=FLOOR_STEP, path_following=path_following)
    fixed = method if method in IMPLICIT_SOLVERS else "RK67"
    start = time.perf_counter()
    if fixed == "RK67":   # a fixed-step explicit run of the same items (SolveDynamic: RK67 takes no step control)
        system.mbs.SolveDynamic(_settings(sc.t_end, 0.0, FLOOR_STEP, "RK67"))
    else:
        integrate_trusted(system.mbs, system.items, sc.output_times(), 0.0, FLOOR_STEP, fixed, 10 ** 6,
                          held=system.held)
    wall = time.perf_counter() - start
    return wall, system.held.python_time if system.held is not None else 0.0


def row(name: str, fields, args) -> None:
    sc = scenario(fields, args.n, args.t_end)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")        # the per-iteration note of a user's load, accuracy not met
        exudyn, t_exudyn = timed(lambda: fb.simulate(sc, "exudyn"), args.repeat)
        standalone, t_standalone = timed(lambda: fb.simulate(sc), args.repeat)
        method = exudyn.info.method
        (scene, python), _ = timed(lambda: fixed_step_run(sc, method), 1)
        (floor, _), _ = timed(lambda: fixed_step_run(sc, method, path_following=False), args.repeat)
    d = exudyn.info.details
    agree = fb.agreement(standalone, exudyn)
    how = f"{method}, loads {d.get('loads')}"
    if "accuracy_estimate" in d and d["accuracy_estimate"] is not None:
        how += f", steps {d['implicit_runs']}, estimate {d['accuracy_estimate']:.1e}"
    elif "implicit_step" in d:
        how += f", step {d['implicit_step']:g}"
    python_part = f", Python {python / scene:.0%} of it, wall/(wall - Python) {scene / (scene - python):.2f}" \
        if python else ""
    print(f"{name}: Exudyn {t_exudyn:.2f} s ({how}); standalone {t_standalone:.2f} s ({standalone.info.method}); "
          f"ratio {t_exudyn / t_standalone:.1f}; fixed step {FLOOR_STEP:g}: scene {scene:.2f} s, bare body "
          f"{floor:.2f} s, overhead {scene / floor:.2f}{python_part}; agreement head {agree.head:.1e}, theta "
          f"{agree.theta:.1e}, modal {agree.modal:.1e} of the peaks", flush=True)
    if args.tight:
        tight = sc.replace(rtol=1e-10, atol=1e-12)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            (a, b), wall = timed(lambda: (fb.simulate(tight), fb.simulate(tight, "exudyn")), 1)
        agree, d = fb.agreement(a, b), b.info.details
        estimate = d.get("accuracy_estimate")
        print(f"    rtol 1e-10: agreement head {agree.head:.1e}, theta {agree.theta:.1e}, modal {agree.modal_absolute:.1e}"
              f" (absolute); Exudyn {b.info.method}"
              + (f", estimate {estimate:.1e}, steps {d['implicit_runs']}" if estimate is not None else "")
              + f"; both runs {wall:.1f} s", flush=True)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--t-end", type=float, default=10.0, help="the runs' end time (default 10)")
    parser.add_argument("--n", type=int, default=2, help="modes per field (default 2)")
    parser.add_argument("--repeat", type=int, default=2, help="runs per timing (the least counts)")
    parser.add_argument("--tight", action="store_true", help="also the agreement at rtol 1e-10")
    parser.add_argument("--only", default=None, help="only the variants whose name contains this")
    args = parser.parse_args(argv)
    print(load_text(), flush=True)
    for name, fields in VARIANTS.items():
        if args.only is None or args.only in name:
            row(name, fields, args)
    print(load_text(), flush=True)


if __name__ == "__main__":
    main()
