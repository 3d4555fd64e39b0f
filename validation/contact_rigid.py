"""Contact and friction against closed forms, in both engines: rest, incline, sliding to rest, anisotropy, drop.

Every case is a straight substrate (no facet error), the body straight and level with it; the standalone
solver on the exact curve, Exudyn on GeneralContact's triangles. Nondimensional: unit mass and length,
k = 1e4 per unit length (static penetration g / k = 1e-4 for g = 1), R = 0.05.

* flat rest: started at the static penetration; the reaction / weight - 1, the penetration / (g / k) - 1 at
  every station, the largest modal amplitude (bending) at t = 2;
* incline a, friction mu: slides iff tan a > mu, with the acceleration g (sin a - mu cos a); a sticking
  body creeps at v_reg tan a / mu (regularized Coulomb), both measured over t in [1, 2];
* sliding to rest from v0 = 1 on the flat: deceleration mu g over t in [0.2, 1], stopping distance
  against the regularized law's (v0^2 + v_reg^2) / (2 mu g) (Coulomb's v0^2 / (2 mu g) differs by
  v_reg^2 / (2 mu g), 1e-6 relative here);
* anisotropic plane friction (forward 0.1, backward 0.3, lateral 0.5): the same per direction, and the body
  neither turns nor bends;
* drop from 0.5 above contact: restitution against the damping ratio (reference: the station's 1-DOF
  spring-dashpot under gravity, integrated on its own; e = exp(-zeta pi / sqrt(1 - zeta^2)) without
  gravity), and the energy balance with friction (a drop with a horizontal velocity): loss of energy
  against the work of contact damping and friction (the integrated dissipation output).

    .venv/bin/python -m validation.contact_rigid [--fast] [--publish]
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

import exu_floatbeam as fb
from exu_floatbeam.discretization import discrete_model
from exu_floatbeam.model.loads.body_forces import Gravity, PlaneFrictionLaw
from exu_floatbeam.model.loads.contact import Contact
from validation._lib.publish import table_main

K, R, G = 1e4, 0.05, 1.0
VREG = 1e-3
ENGINES = ("galerkin", "exudyn")
EXUDYN = {"solver": "DOPRI5", "tolerance": 1e-12, "max_step": 0.01}     # GeneralContact (as validated)


def base(substrate, **fields) -> fb.Scenario:
    """A body left to gravity, contact and friction on ``substrate`` (no path following)."""
    defaults = dict(deformation="dynamic", n_modes=2, substrate=substrate, path_following=False, gravity=G,
                    rtol=1e-11, atol=1e-13, t_end=2.0, output_step=0.05)
    return fb.Scenario(**{**defaults, **fields})


def run(scenario: fb.Scenario, engine: str) -> fb.Solution:
    return fb.simulate(scenario, engine, **(EXUDYN if engine == "exudyn" else {}))


def incline(angle: float, length: float = 20.0):
    """A straight substrate going down at ``angle``."""
    return fb.StraightLine(start=(0.0, 0.0), end=(length * math.cos(angle), -length * math.sin(angle)))


def flat_rest() -> dict:
    out = {}
    for engine in ENGINES:
        sc = base(incline(0.0), contact=Contact(stiffness=K, damping_ratio=0.5, radius=R),
                  initial_head_offset=(0.0, R - G / K))
        start = time.perf_counter()
        sol = run(sc, engine)
        gap = sol.outputs["contact_gap"][-1]
        out[engine] = {"reaction": abs(sol.outputs["contact_total_force"][-1, 1] / G - 1.0),
                       "penetration": float(np.max(np.abs(-gap / (G / K) - 1.0))),
                       "modal": float(np.abs(sol.modal).max()), "wall": time.perf_counter() - start}
    return out


def along(sol: fb.Solution) -> np.ndarray:
    """Velocity along the substrate's tangent (the body's axis), shape (T,)."""
    e = np.column_stack([np.cos(sol.theta), np.sin(sol.theta)])
    return np.sum(sol.velocity[:, :2] * e, axis=1)


def incline_rows(fast: bool) -> list:
    cases = ((0.2, 0.1), (0.3, 0.5)) if fast else ((0.2, 0.1), (0.4, 0.2), (0.1, 0.3), (0.3, 0.5))
    rows = []
    for angle, mu in cases:
        slides = math.tan(angle) > mu
        row = {"angle": angle, "mu": mu, "slides": slides}
        for engine in ENGINES:
            sc = base(incline(angle), contact=Contact(stiffness=K, damping_ratio=0.5, radius=R, friction=mu,
                                                      regularization_velocity=VREG),
                      initial_head_offset=(0.0, R - G * math.cos(angle) / K))
            sol = run(sc, engine)
            v = along(sol)
            i1, i2 = np.searchsorted(sol.t, [1.0, 2.0])
            if slides:
                measured = (v[i2] - v[i1]) / (sol.t[i2] - sol.t[i1])
                expected = G * (math.sin(angle) - mu * math.cos(angle))
            else:
                measured, expected = v[i2], VREG * math.tan(angle) / mu
            row[engine] = abs(measured / expected - 1.0)
            row[f"{engine}_value"] = measured
        rows.append(row)
    return rows


def sliding_rows(fast: bool) -> list:
    rows = []
    v0 = 1.0
    for mu in ((0.5,) if fast else (0.5, 0.25)):
        t_end = v0 / (mu * G) + 0.5
        row = {"mu": mu}
        for engine in ENGINES:
            sc = base(incline(0.0), contact=Contact(stiffness=K, damping_ratio=0.5, radius=R, friction=mu,
                                                    regularization_velocity=VREG),
                      initial_head_offset=(0.0, R - G / K), initial_velocity=(v0, 0.0), t_end=t_end,
                      output_step=0.1)
            sol = run(sc, engine)
            v = along(sol)
            i1, i2 = np.searchsorted(sol.t, [0.2 - 1e-9, 1.0 - 1e-9])
            decel = -(v[i2] - v[i1]) / (sol.t[i2] - sol.t[i1])
            distance = sol.head[-1, 0] - sol.head[0, 0]
            row[engine] = {"deceleration": abs(decel / (mu * G) - 1.0),
                           "distance": abs(distance / ((v0 ** 2 + VREG ** 2) / (2 * mu * G)) - 1.0),
                           "coulomb": distance / (v0 ** 2 / (2 * mu * G)) - 1.0}
        rows.append(row)
    return rows


def anisotropic_rows() -> list:
    law = PlaneFrictionLaw(forward=0.1, backward=0.3, lateral=0.5, gravity=G, regularization_velocity=VREG)
    rows = []
    v0 = 0.5
    for name, direction, mu in (("forward", (1.0, 0.0), law.forward), ("backward", (-1.0, 0.0), law.backward),
                                ("lateral", (0.0, 1.0), law.lateral)):
        t_end = v0 / (mu * G) + 0.3
        row = {"direction": name, "mu": mu}
        for engine in ENGINES:
            sc = base(incline(0.0), gravity=0.0, plane_friction=law, initial_velocity=(v0 * direction[0],
                                                                                        v0 * direction[1]),
                      t_end=t_end, output_step=0.05)
            sol = run(sc, engine)
            speed = np.linalg.norm(sol.velocity[:, :2], axis=1)
            i1, i2 = np.searchsorted(sol.t, [0.2 - 1e-9, 0.9 * v0 / (mu * G)])
            decel = -(speed[i2] - speed[i1]) / (sol.t[i2] - sol.t[i1])
            distance = float(np.linalg.norm(sol.head[-1] - sol.head[0]))
            row[engine] = {"deceleration": abs(decel / (mu * G) - 1.0),
                           "distance": abs(distance / ((v0 ** 2 + VREG ** 2) / (2 * mu * G)) - 1.0),
                           "rotation": float(np.abs(sol.theta - sol.theta[0]).max()),
                           "modal": float(np.abs(sol.modal).max())}
        rows.append(row)
    return rows


def one_dof_restitution(zeta: float, v_in: float) -> float:
    """The station's normal motion x'' = -k x - c x' - g from contact at speed v_in until it leaves (x = 0)."""
    c = 2.0 * zeta * math.sqrt(K)

    def rhs(t, y):
        return [y[1], -K * y[0] - c * y[1] - G]

    def leave(t, y):
        return y[0]
    leave.terminal, leave.direction = True, 1.0
    sol = solve_ivp(rhs, (0.0, 10.0), [0.0, -v_in], events=leave, rtol=1e-12, atol=1e-15, first_step=1e-6,
                    max_step=1e-3)
    return float(sol.y_events[0][0][1] / v_in)


def drop(zeta: float, engine: str, *, horizontal: float = 0.0, friction: float = 0.0, output_step: float = 0.05):
    """Drop from 0.5 above contact; the restitution from the free flight at t_end, the energy history."""
    h0 = 0.5
    v_in = math.sqrt(2.0 * G * h0)
    t_end = v_in / G + 0.2
    sc = base(incline(0.0, 5.0), contact=Contact(stiffness=K, damping_ratio=zeta, radius=R, friction=friction,
                                                  regularization_velocity=VREG),
              initial_head_offset=(0.0, R + h0), initial_velocity=(horizontal, 0.0), t_end=t_end,
              output_step=output_step)
    sol = run(sc, engine)
    vy, y = sol.velocity[-1, 1], sol.head[-1, 1]
    restitution = math.sqrt(max(vy ** 2 + 2.0 * G * (y - R), 0.0)) / v_in
    return sol, restitution


def energy_balance(sol: fb.Solution) -> dict:
    """Loss of energy (kinetic + strain + gravity + contact springs) against the integrated dissipation."""
    model = discrete_model(sol.scenario)
    gravity = next(load for load in model.loads if isinstance(load, Gravity))
    zeta = np.column_stack([sol.head, sol.theta, sol.modal])
    energy = np.array([model.body.kinetic_energy(z, zd) + model.elastic.energy(z[3:]) + gravity.potential(z)
                       for z, zd in zip(zeta, sol.velocity)]) + sol.outputs["contact_energy"]
    loss = np.concatenate([[0.0], np.cumsum(0.5 * (sol.outputs["contact_dissipation"][1:]
                                                   + sol.outputs["contact_dissipation"][:-1]) * np.diff(sol.t))])
    lost = energy[0] - energy[-1]
    return {"lost": lost, "work": loss[-1], "residual": abs(lost - loss[-1]) / lost}


def integrated_balance(zeta: float, friction: float, horizontal: float) -> dict:
    """The standalone solver with the dissipated work as one more state (integrated by the same adaptive steps)."""
    from exu_floatbeam.galerkin import GalerkinModel
    sol, _ = drop(zeta, "galerkin", horizontal=horizontal, friction=friction)
    model = GalerkinModel(sol.scenario)
    contact = next(load for load in model.model.loads if hasattr(load, "check_start"))
    gravity = next(load for load in model.model.loads if isinstance(load, Gravity))
    nc = model.n_coordinates

    def rhs(t, y):
        state = contact.state(y[:nc], y[nc:2 * nc])
        return np.append(model.rhs(t, y[:-1]), state.dissipation)

    def energy(y):
        z, zd = y[:nc], y[nc:2 * nc]
        return (model.body.kinetic_energy(z, zd) + model.elastic.energy(z[3:]) + gravity.potential(z)
                + contact.state(z, zd).energy)
    y0 = np.append(model.initial_state(), 0.0)
    out = solve_ivp(rhs, (0.0, sol.scenario.t_end), y0, method="DOP853", rtol=1e-12, atol=1e-14,
                    max_step=model.max_step)
    lost = energy(y0) - energy(out.y[:, -1])
    return {"lost": lost, "work": out.y[-1, -1], "residual": abs(lost - out.y[-1, -1]) / lost}


def exudyn_integrated_balance(zeta: float, friction: float, horizontal: float) -> dict:
    """Exudyn with the dissipated work as an ODE1 coordinate (``ObjectGenericODE1``, its rate the dissipation)."""
    import exudyn as exu
    import exudyn.itemInterface as eii

    from exu_floatbeam.exudyn_model import build_system, integrate
    sol, _ = drop(zeta, "galerkin", horizontal=horizontal, friction=friction)
    system = build_system(sol.scenario, solver=EXUDYN["solver"])
    mbs, robot = system.mbs, system.items
    law = next(item.law for item in system.loads if hasattr(item, "law"))
    node = mbs.AddNode(eii.NodeGenericODE1(referenceCoordinates=[0.0], initialCoordinates=[0.0],
                                           numberOfODE1Coordinates=1))
    mbs.AddObject(eii.ObjectGenericODE1(nodeNumbers=[node], rhsUserFunction=lambda mbs_, t, i, q: [
        law.state(*robot.coordinates(mbs_)).dissipation]))
    mbs.Assemble()
    states = integrate(mbs, robot, np.array([0.0, sol.scenario.t_end]), **EXUDYN)
    model = discrete_model(sol.scenario)
    gravity = next(load for load in model.loads if isinstance(load, Gravity))
    nc = model.body.n_coordinates

    def energy(y):
        z, zd = y[:nc], y[nc:]
        return model.body.kinetic_energy(z, zd) + model.elastic.energy(z[3:]) + gravity.potential(z) + \
            law.state(z, zd).energy
    lost = energy(states[0]) - energy(states[-1])
    work = float(np.ravel(mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates))[0])
    return {"lost": lost, "work": work, "residual": abs(lost - work) / lost}


def drop_rows(fast: bool) -> dict:
    zetas = (0.0, 0.3) if fast else (0.0, 0.05, 0.1, 0.3, 0.6)
    rows = []
    for zeta in zetas:
        row = {"zeta": zeta, "closed_form": math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta ** 2)),
               "one_dof": one_dof_restitution(zeta, 1.0)}
        for engine in ENGINES:
            row[engine] = drop(zeta, engine)[1]
        rows.append(row)
    step = 2e-3 if fast else 2e-4
    balance = {(zeta, engine): energy_balance(drop(zeta, engine, horizontal=0.5, friction=0.3, output_step=step)[0])
               for zeta in ((0.3,) if fast else (0.0, 0.3)) for engine in ENGINES}
    exact = {(zeta, engine): (integrated_balance if engine == "galerkin" else exudyn_integrated_balance)(zeta, 0.3, 0.5)
             for zeta in ((0.3,) if fast else (0.0, 0.3)) for engine in ENGINES}
    return {"rows": rows, "balance": balance, "step": step, "exact": exact}


def compute(fast: bool = False) -> dict:
    """All tables (fast: fewer cases, a coarser output grid for the energy balance)."""
    start = time.perf_counter()
    out = {"rest": flat_rest(), "incline": incline_rows(fast), "sliding": sliding_rows(fast),
           "anisotropic": anisotropic_rows(), "drop": drop_rows(fast)}
    out["wall"] = time.perf_counter() - start
    return out


def markdown(r: dict) -> str:
    lines = ["# Contact and friction vs closed forms (both engines)", "",
             "Generated by `.venv/bin/python -m validation.contact_rigid --publish` "
             f"({r['wall']:.0f} s). k = {K:g}, R = {R:g}, g = {G:g}, v_reg = {VREG:g}; standalone rtol 1e-11, "
             "Exudyn DOPRI5 at absolute tolerance 1e-12.", "",
             "## Flat rest (t = 2)", "", "| engine | reaction / weight - 1 | penetration / (g/k) - 1 (max) | "
             "max modal amplitude |", "|---|---|---|---|"]
    for engine, v in r["rest"].items():
        lines.append(f"| {engine} | {v['reaction']:.1e} | {v['penetration']:.1e} | {v['modal']:.1e} |")
    lines += ["", "## Incline: acceleration g (sin a - mu cos a) when tan a > mu, else creep v_reg tan a / mu", "",
              "| a | mu | slides | galerkin (rel. error) | exudyn (rel. error) |", "|---|---|---|---|---|"]
    for row in r["incline"]:
        lines.append(f"| {row['angle']:g} | {row['mu']:g} | {'yes' if row['slides'] else 'no (creeps)'} | "
                     f"{row['galerkin']:.1e} | {row['exudyn']:.1e} |")
    lines += ["", "## Sliding to rest from v0 = 1 (relative errors)", "",
              "| mu | engine | deceleration | distance vs (v0^2 + v_reg^2)/(2 mu g) | distance vs v0^2/(2 mu g) |",
              "|---|---|---|---|---|"]
    for row in r["sliding"]:
        for engine in ENGINES:
            v = row[engine]
            lines.append(f"| {row['mu']:g} | {engine} | {v['deceleration']:.1e} | {v['distance']:.1e} | "
                         f"{v['coulomb']:.1e} |")
    lines += ["", "## Anisotropic plane friction from v0 = 0.5 (forward 0.1, backward 0.3, lateral 0.5)", "",
              "| direction | engine | deceleration | distance | max rotation | max modal |",
              "|---|---|---|---|---|---|"]
    for row in r["anisotropic"]:
        for engine in ENGINES:
            v = row[engine]
            lines.append(f"| {row['direction']} | {engine} | {v['deceleration']:.1e} | {v['distance']:.1e} | "
                         f"{v['rotation']:.1e} | {v['modal']:.1e} |")
    d = r["drop"]
    lines += ["", "## Drop from 0.5 above contact: restitution", "",
              "| zeta | exp(-zeta pi / sqrt(1 - zeta^2)) | 1-DOF with gravity | galerkin | exudyn | "
              "max difference to the 1-DOF |", "|---|---|---|---|---|---|"]
    for row in d["rows"]:
        worst = max(abs(row["galerkin"] - row["one_dof"]), abs(row["exudyn"] - row["one_dof"]))
        lines.append(f"| {row['zeta']:g} | {row['closed_form']:.8f} | {row['one_dof']:.8f} | {row['galerkin']:.8f} | "
                     f"{row['exudyn']:.8f} | {worst:.1e} |")
    lines += ["", "Gravity acts during the contact too, so the restitution is the 1-DOF's with gravity, below the "
              "closed form (which it approaches as g / (v_in sqrt(k)) -> 0); undamped it is 1."]
    lines += ["", f"Energy balance of a drop with horizontal speed 0.5 and mu = 0.3: the energy lost (kinetic, strain, "
              f"gravity, contact springs) against the work of contact damping and friction, the dissipation output "
              f"integrated with the trapezoidal rule on the output grid (step {d['step']:g}). The damping force "
              f"jumps at touch-down and lift-off (c v there), which makes that quadrature first order in the step "
              f"for zeta > 0 (about c v_in^2 step / m); friction alone is continuous.", "",
              "| zeta | engine | energy lost | work of damping and friction | relative difference |",
              "|---|---|---|---|---|"]
    for (zeta, engine), v in d["balance"].items():
        lines.append(f"| {zeta:g} | {engine} | {v['lost']:.6f} | {v['work']:.6f} | {v['residual']:.1e} |")
    lines += ["", "With the work integrated along the run (the standalone solver: one more state; Exudyn: an "
              "ObjectGenericODE1 coordinate whose rate is the dissipation), the adaptive steps resolve the jumps:", "",
              "| zeta | engine | energy lost | work of damping and friction | relative difference |",
              "|---|---|---|---|---|"]
    for (zeta, engine), v in d["exact"].items():
        lines.append(f"| {zeta:g} | {engine} | {v['lost']:.9f} | {v['work']:.9f} | {v['residual']:.1e} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    """Command line: ``--fast``, ``--out DIR`` or ``--publish``; writes ``contact_rigid.md``."""
    return table_main("contact_rigid.md", compute, markdown, __doc__, argv)


if __name__ == "__main__":
    raise SystemExit(main())
