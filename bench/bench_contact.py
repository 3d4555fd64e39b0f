"""Cost of contact and friction: the laws per evaluation, and whole runs with and without contact.

Per call (34 stations, n = 4): the contact law on the exact curve and on facets in numpy, the plane friction
compiled (numba) and in numpy; the standalone solver's compiled right-hand side (n = 2, in a compiled loop as the
step loops call it) with and without the contact law (exact curve and facets). Whole runs: the paper's path,
dynamic, n = 2, t in [0, 20], the head PD only, without and with gravity and contact (k = 1e3, mu = 0.2, the
exact curve; each engine at its defaults: Exudyn's held contact on generalized-alpha), in both engines; then the
standalone engine's ratio contact run / the run without contact, on the exact curve and on facets 0.05 (the
minimum of five warm runs, two on
facets, the two runs alternated in this process), with the integrator's counters and the contact run's deviation
from a tight run, and the contact run's speed-up compiled / numpy. ``--routes``: the integrators tried for the
contact run instead (right-hand sides, steps, deviation from a tight run; the times of single runs),
docs/contact.md "Cost". Last the Exudyn engine where its loads are held (the same scenarios with
``solver="GeneralizedAlpha"`` at its default step h = 0.01): the run without contact, the contact held (exact
curve, facets 0.05) and Exudyn's GeneralContact (``contact="general_contact"``), the minimum of three warm runs
each, and their ratios to the run without contact (goal of issue 23: <= 2x).

    .venv/bin/python bench/bench_contact.py [--routes]
"""

from __future__ import annotations

import dataclasses
import os
import sys
import time
import timeit

import numpy as np
from numba import njit

import exu_floatbeam as fb
from exu_floatbeam.exudyn_model.options import DEFAULT_IMPLICIT_STEP
from exu_floatbeam.galerkin import GalerkinModel
from exu_floatbeam.kernels.dispatch import rhs
from exu_floatbeam.kernels.plane_friction import compiled_load
from exu_floatbeam.model.body import make_body
from exu_floatbeam.model.loads.body_forces import PlaneFriction, PlaneFrictionLaw
from exu_floatbeam.model.loads.contact import Contact, SubstrateContact

R = 0.05


def per_call_us(function, number=500) -> float:
    function()
    return min(timeit.repeat(function, number=number, repeat=5)) / number * 1e6


def wall_s(scenario, repeat=3, engine="galerkin", **options) -> float:
    """The minimum over ``repeat`` warm runs of an engine's wall time [s] (the standalone engine's by default)."""
    fb.simulate(scenario, engine, **options)
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fb.simulate(scenario, engine, **options)
        times.append(time.perf_counter() - start)
    return min(times)


@njit(cache=True)
def _rhs_loop(packed, y, out, work, count):
    """``count`` right-hand sides in a compiled loop (as the step loops call them), the state nudged each time."""
    for _ in range(count):
        y[-1] += 1e-15
        rhs(packed, 0.3, y, out, work)
    return out[0]


def compiled_rhs_us(scenario, count=20_000) -> float:
    """The compiled right-hand side of ``scenario`` per call inside a compiled loop [us] (the minimum of five
    loops), at its start lowered into the contact layer."""
    model = GalerkinModel(scenario)
    assert model.backend == "compiled", model.backend
    y = model.initial_state()
    y[1] -= 0.5 * R                                   # the stations half a radius into the layer
    out, work = np.empty(len(y)), np.empty(model.compiled.work_size)
    packed = model.compiled.packed
    _rhs_loop(packed, y.copy(), out, work, 10)
    times = []
    for _ in range(5):
        start = time.perf_counter()
        _rhs_loop(packed, y.copy(), out, work, count)
        times.append(time.perf_counter() - start)
    return min(times) / count * 1e6


def _interleaved(scenarios: dict, repeat: int) -> dict:
    """The minimum wall time [s] of each warm standalone run, the runs alternated ``repeat`` times (a load that
    drifts meets all of them), with the last Solution of each."""
    for sc in scenarios.values():
        fb.simulate(sc)
    best, solutions = dict.fromkeys(scenarios, np.inf), {}
    for _ in range(repeat):
        for name, sc in scenarios.items():
            start = time.perf_counter()
            solutions[name] = fb.simulate(sc)
            best[name] = min(best[name], time.perf_counter() - start)
    return {name: (best[name], solutions[name]) for name in scenarios}


def _counters(solution) -> str:
    d = solution.info.details
    return (f"{solution.info.method} rtol {solution.info.rtol:g}: {d['n_rhs']} rhs, {d['steps']} steps, "
            f"{d['rejected']} rejected, integration {solution.info.wall_time:.3f} s")


def _deviation(solution, reference) -> str:
    """The largest deviation over the output times from ``reference`` (head position, tracking errors)."""
    head = np.abs(solution.head - reference.head).max()
    tracking = np.abs(solution.tracking_error - reference.tracking_error).max()
    return f"head {head:.1e}, tracking errors {tracking:.1e}"


def standalone_ratios(base, with_contact, repeat=5) -> None:
    """Print the standalone engine's contact runs (exact curve, facets) against the run without contact, timed
    alternately in this process (the minimum of ``repeat`` warm runs; facets: of 2; the run without contact: the
    fastest in this process), their counters and their
    deviation from a tight run (DOP853, rtol 1e-11, atol 1e-13); then compiled against numpy."""
    print(f"standalone, compiled rhs without contact: {compiled_rhs_us(base):6.2f} us")
    free = np.inf                      # the fastest run without contact of this process (the ratios' base)
    for geometry in ("exact", "facets"):
        sc = with_contact.replace(contact=dataclasses.replace(with_contact.contact, geometry=geometry))
        runs = _interleaved({"free": base, "contact": sc}, repeat if geometry == "exact" else 2)
        (free_now, free_sol), (compiled, sol) = runs["free"], runs["contact"]
        free = min(free, free_now)
        reference = fb.simulate(sc.replace(integrator="DOP853", rtol=1e-11, atol=1e-13))
        print(f"standalone, without contact: {free:.3f} s ({_counters(free_sol)})")
        print(f"standalone, gravity + contact ({geometry}): compiled rhs {compiled_rhs_us(sc):6.2f} us; run "
              f"{compiled:.3f} s ({_counters(sol)}): contact run / run without contact = {compiled / free:.2f}x; "
              f"from a tight run: {_deviation(sol, reference)}")
    for geometry in ("exact", "facets"):
        sc = with_contact.replace(contact=dataclasses.replace(with_contact.contact, geometry=geometry))
        compiled, numpy = wall_s(sc), wall_s(sc, repeat=1, backend="numpy")
        print(f"standalone, gravity + contact ({geometry}): numpy {numpy:.2f} s, numpy / compiled = "
              f"{numpy / compiled:.1f}x")


ROUTES = (("DOP853", None, None), ("Radau", 1e-6, 1e-8), ("Radau", 1e-4, 1e-9), ("Radau", 1e-5, 1e-7),
          ("Radau", 1e-4, 1e-6), ("Radau", 1e-3, 1e-5))


def paper_contact_run():
    """The bench's run with gravity and contact (as in :func:`main`)."""
    return fb.paper_scenario(deformation="dynamic", n_modes=2, t_end=20.0, gains=fb.ControlGains(shape_gain=0.0),
                             gap=(0.0, -R), initial_head_offset=(0.0, R), gravity=1.0,
                             contact=Contact(stiffness=1e3, radius=R, friction=0.2, segment_length=0.05))


def standalone_routes(with_contact) -> None:
    """The integrators tried for the contact run (docs/contact.md, "Cost"): right-hand sides, steps and the
    largest deviation from a tight run (DOP853, rtol 1e-11, atol 1e-13) of the head, the modal coordinates and
    the tracking errors, on the exact curve and on facets (``--routes``)."""
    for geometry in ("exact", "facets"):
        sc = with_contact.replace(contact=dataclasses.replace(with_contact.contact, geometry=geometry))
        tight = fb.simulate(sc.replace(integrator="DOP853", rtol=1e-11, atol=1e-13))
        for integrator, rtol, atol in ROUTES:
            run = fb.simulate(sc.replace(integrator=integrator, rtol=rtol, atol=atol))
            modal = np.abs(run.modal - tight.modal).max()
            print(f"{geometry:6s} {_counters(run)}, atol {run.info.atol:g}: {_deviation(run, tight)}, modal "
                  f"{modal:.1e}")


def exudyn_ratios(base, with_contact, repeat=3) -> None:
    """Print the Exudyn engine's held runs (implicit solver, h = 0.01): contact held on the exact curve and on
    facets, and GeneralContact, against the run without contact."""
    implicit = dict(solver="GeneralizedAlpha", implicit_step=DEFAULT_IMPLICIT_STEP)
    free = wall_s(base, repeat, engine="exudyn", **implicit)
    print(f"exudyn (GeneralizedAlpha, h = {DEFAULT_IMPLICIT_STEP:g}, held loads) without contact: {free:.3f} s")
    runs = {f"held, {g}": (dataclasses.replace(with_contact.contact, geometry=g), "held") for g in ("exact", "facets")}
    runs["GeneralContact (facets)"] = (with_contact.contact, "general_contact")
    for name, (contact, form) in runs.items():
        wall = wall_s(with_contact.replace(contact=contact), repeat, engine="exudyn", contact=form, **implicit)
        print(f"exudyn, gravity + contact {name:24s}: {wall:.3f} s: contact run / run without contact = "
              f"{wall / free:.2f}x")


def main() -> None:
    print(f"machine load (1 min): {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    beam = fb.paper_beam()
    body = make_body(beam, fb.modal_basis(beam, 4))
    zeta = np.zeros(body.n_coordinates)
    zeta[:3] = 5.0, 0.2, 0.0
    zeta_dot = np.random.default_rng(1).normal(size=body.n_coordinates)
    for geometry in ("exact", "facets"):
        load = SubstrateContact(body, fb.PaperPath(), Contact(stiffness=1e3, radius=R, friction=0.2, geometry=geometry,
                                                              segment_length=0.05))
        cost = per_call_us(lambda load=load: load.generalized_force(0.0, zeta, zeta_dot))
        print(f"contact law, {geometry:6s}: {cost:7.1f} us")
    friction = PlaneFriction(body, PlaneFrictionLaw(forward=0.1, backward=0.2, lateral=0.6))
    compiled = compiled_load(friction)
    print(f"plane friction, numba : {per_call_us(lambda: compiled.generalized_force(0.0, zeta, zeta_dot)):7.1f} us")
    print(f"plane friction, numpy : {per_call_us(lambda: friction.generalized_force(0.0, zeta, zeta_dot)):7.1f} us")
    base = fb.paper_scenario(deformation="dynamic", n_modes=2, t_end=20.0, gains=fb.ControlGains(shape_gain=0.0),
                             gap=(0.0, -R), initial_head_offset=(0.0, R))
    runs = {"no contact": base,
            "gravity + contact": base.replace(gravity=1.0, contact=Contact(stiffness=1e3, radius=R, friction=0.2,
                                                                          segment_length=0.05))}
    for name, sc in runs.items():
        for engine in ("galerkin", "exudyn"):
            start = time.perf_counter()
            fb.simulate(sc, engine)
            print(f"{name:18s} {engine:8s}: {time.perf_counter() - start:6.2f} s for t in [0, 20]")
    standalone_ratios(runs["no contact"], runs["gravity + contact"])
    exudyn_ratios(runs["no contact"], runs["gravity + contact"])
    exudyn_solvers(runs["gravity + contact"])
    print(f"machine load (1 min): {os.getloadavg()[0]:.2f}")


def exudyn_solvers(with_contact) -> None:
    """Print the Exudyn engine's contact run at its defaults (generalized-alpha, the contact held) and on DOPRI5
    (GeneralContact), each with its wall time and its difference (head, angle) to the standalone engine's rtol
    1e-10 run on the same geometry: why a scenario with contact takes the implicit solver by default."""
    for geometry in ("exact", "facets"):
        sc = with_contact.replace(contact=dataclasses.replace(with_contact.contact, geometry=geometry))
        ref = fb.simulate(sc.replace(rtol=1e-10, atol=1e-12))
        for label, options in (("default (generalized-alpha, held)", {}), ("DOPRI5 (GeneralContact)",
                                                                          {"solver": "DOPRI5"})):
            if options and geometry == "exact":
                continue                      # GeneralContact sees facets only
            start = time.perf_counter()
            run = fb.simulate(sc, "exudyn", **options)
            wall = time.perf_counter() - start
            diff = max(np.abs(run.head - ref.head).max(), np.abs(run.theta - ref.theta).max())
            print(f"exudyn contact ({geometry}), {label}: {wall:.2f} s, {diff:.1e} from the standalone rtol 1e-10 "
                  f"run", flush=True)


if __name__ == "__main__":
    if "--routes" in sys.argv[1:]:
        standalone_routes(paper_contact_run())
    else:
        main()
