"""Exudyn FFRF model vs the standalone Galerkin solver, both dynamic, tight tolerances, t in [0, 500].

Cases (issue 3, Sec. 4): the paper scenario with n = 1 and n = 3, the same with
the head started 0.2 off the path (normal) and 0.3 rad turned, each with the
modal and the nodal shape feedback; and a free-floating spin with modal
excitation and no loads. Writes ``exudyn_crosscheck.md``.

    .venv/bin/python -m validation.exudyn_crosscheck [--publish] [--jobs 2]   # about 12 min with --jobs 2
"""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import exu_floatbeam as fb
from exu_floatbeam.analysis import agreement
from validation._lib.publish import out_dir, parser, report

# DOPRI5 at 1e-10 leaves ~1e-11 absolute errors: 1e-4 of the tiny axial amplitudes (peaks ~1e-9) that only the
# inertial coupling excites. 1e-12 is too tight for full runs: Exudyn 1.13.6's step control stalls where a
# coordinate passes -1.0 (theta at t ~ 73.76), at 1e-12 and at times at 1e-11. 1e-11 is the tightest used here.
RTOL, ATOL, EXUDYN_TOL = 1e-10, 1e-12, 1e-11
FALLBACK_TOL = 1e-10     # where it stalls at EXUDYN_TOL too (the n = 3 offset-start modal run)
MAX_STEPS = 20_000       # per output interval of 0.5: ~100 times the steps of a healthy run
BOUNDS = dict(head=1e-6, theta=1e-6, modal=1e-5)


def cases(fast: bool):
    t_end = 10.0 if fast else 500.0
    ns = (1,) if fast else (1, 3)
    out = []
    for n in ns:
        for start in ("paper", "offset"):
            for shape in ("modal", "nodal"):
                offsets = dict(initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3) if start == "offset" else {}
                out.append((f"n={n}, {start} start, {shape}",
                            dict(n_modes=n, deformation="dynamic", t_end=t_end, rtol=RTOL, atol=ATOL,
                                 shape_feedback=shape, **offsets)))
    return out


def run_case(args):
    name, kwargs = args
    sc = fb.paper_scenario(**kwargs)
    t0 = time.perf_counter()
    a = fb.simulate(sc, "galerkin")
    t1 = time.perf_counter()
    from exu_floatbeam.exudyn_model import simulate as exudyn_simulate
    try:
        b = exudyn_simulate(sc, tolerance=EXUDYN_TOL, max_steps_per_interval=MAX_STEPS, closest_points="stage")
    except fb.SolverError as err:  # the step size collapsed: say so, and compare at the next looser tolerance
        print(f"{name}: {err}; rerun at Exudyn {FALLBACK_TOL:g}", flush=True)
        name = f"{name} (Exudyn {FALLBACK_TOL:g}: at {EXUDYN_TOL:g} the step size collapsed)"
        b = exudyn_simulate(sc, tolerance=FALLBACK_TOL, max_steps_per_interval=MAX_STEPS,
                            closest_points="stage")
    t2 = time.perf_counter()
    row = name, agreement(a, b), worst_coordinate(a.modal, b.modal), float(np.abs(a.modal).max()), t1 - t0, t2 - t1
    print(f"done: {name}: {row[1]}", flush=True)
    return row


def worst_coordinate(qa, qb):
    """(index, peak) of the modal coordinate with the largest difference relative to its own peak."""
    peak = np.abs(qa).max(axis=0)
    k = int(np.argmax(np.abs(qa - qb).max(axis=0) / peak))
    return k, float(peak[k])


def free_spin(fast: bool):
    import exudyn as exu

    from exu_floatbeam.exudyn_model import add_float_beam, integrate
    from exu_floatbeam.galerkin import GalerkinModel

    beam, n = fb.paper_beam(), 3
    basis = fb.modal_basis(beam, n)
    rng = np.random.default_rng(11)
    q0, q0_t = 2e-3 * rng.standard_normal(3 * n), 2e-3 * rng.standard_normal(3 * n)
    t = np.linspace(0.0, 10.0 if fast else 100.0, 101)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    items = add_float_beam(mbs, beam, basis, position=(1.0, -2.0), angle=0.4, velocity=(0.05, -0.02),
                           angular_velocity=0.8, modal_coordinates=q0, modal_velocities=q0_t)
    mbs.Assemble()
    t0 = time.perf_counter()
    ex = integrate(mbs, items, t, tolerance=1e-12)
    t1 = time.perf_counter()
    no_gains = fb.ControlGains(position_gain=0.0, velocity_gain=0.0, angle_gain=0.0, angular_velocity_gain=0.0,
                               shape_gain=0.0)
    model = GalerkinModel(fb.Scenario(beam=beam, gains=no_gains, n_modes=n, deformation="dynamic",
                                      rtol=1e-12, atol=1e-13))
    y0 = np.concatenate([[1.0, -2.0, 0.4], q0, [0.05, -0.02, 0.8], q0_t])
    ref = model.integrate(y0, t)
    t2 = time.perf_counter()
    nc = 3 + 3 * n
    peak = np.abs(ref[:, 3:nc]).max(axis=0)
    agree = fb.analysis.Agreement(head=float(np.linalg.norm(ex[:, :2] - ref[:, :2], axis=1).max()),
                                  theta=float(np.abs(ex[:, 2] - ref[:, 2]).max()),
                                  modal=float((np.abs(ex[:, 3:nc] - ref[:, 3:nc]).max(axis=0) / peak).max()),
                                  modal_absolute=float(np.abs(ex[:, 3:nc] - ref[:, 3:nc]).max()))
    return (f"free spin n={n}, no loads, t in [0, {t[-1]:g}]", agree, worst_coordinate(ref[:, 3:nc], ex[:, 3:nc]),
            float(peak.max()), t2 - t1, t1 - t0)


def compute(fast: bool = False, jobs: int = 1) -> list:
    work = cases(fast)
    if jobs > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            rows = list(pool.map(run_case, work))
    else:
        rows = [run_case(c) for c in work]
    rows.append(free_spin(fast))
    return rows


def markdown(rows) -> str:
    lines = ["# Exudyn FFRF model vs standalone Galerkin solver (both dynamic)", "",
             f"Standalone: scipy DOP853 rtol {RTOL:g}, atol {ATOL:g}; Exudyn: DOPRI5 tolerance {EXUDYN_TOL:g} "
             "(free spin: 1e-12 both). Bounds: head and angle 1e-6; modal 1e-5 of the peak, read two ways: "
             "of the largest modal peak (max \\|d q\\| / max \\|q\\|, 'within') and, stricter, of each "
             "coordinate's own peak ('per coordinate').", "",
             "| case | max \\|d head\\| | max \\|d theta\\| | max \\|d q\\| | / max \\|q\\| | within | "
             "per coordinate: max_k max_t \\|d q_k\\| / peak_k (worst k, its peak) | galerkin [s] | exudyn [s] |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, agree, (k, peak), largest, tg, te in rows:
        ok = (agree.head <= BOUNDS["head"] and agree.theta <= BOUNDS["theta"]
              and agree.modal_absolute <= BOUNDS["modal"] * largest)
        strict = "yes" if agree.within(**BOUNDS) else "NO"
        lines.append(f"| {name} | {agree.head:.2e} | {agree.theta:.2e} | {agree.modal_absolute:.2e} | "
                     f"{agree.modal_absolute / largest:.1e} | {'yes' if ok else 'NO'} | "
                     f"{agree.modal:.2e} (q{k}, {peak:.1e}): {strict} | {tg:.1f} | {te:.1f} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    p = parser(__doc__)
    p.add_argument("--jobs", type=int, default=2)
    args = p.parse_args(argv)
    folder = out_dir(args)
    report({"exudyn_crosscheck.md": markdown(compute(fast=args.fast, jobs=args.jobs))}, folder)


if __name__ == "__main__":
    main()
