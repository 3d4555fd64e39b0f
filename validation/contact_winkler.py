"""The contact layer as a Winkler foundation: a point load at mid-length against Hetenyi and Timoshenko.

The free-free body rests on a flat substrate under gravity g (all stations in contact, penetration g / k),
and a point load P pushes its axis point X1 = 1/2 down. The contact law is linear while every station
touches, so the deflection under P is the response of a beam on an elastic foundation of modulus k.

* Euler-Bernoulli (Hetenyi, Beams on Elastic Foundation, 1946, finite free-free beam): EI w'''' + k w = P
  delta(x - 1/2); on each half the closed form e^{bx}(A cos bx + B sin bx) + e^{-bx}(C cos bx + D sin bx),
  b = (k / (4 EI))^(1/4), with the four constants from symmetry (w' = 0, EI w''' = P/2 just beside the load,
  w down positive) and the
  free end (w'' = w''' = 0);
* Timoshenko: M' = -V, V' = k w, w' = psi + V / kGA, psi' = M / EI (kGA = 1, EI = alpha1 alpha2 in these
  units), solved on the half by the matrix exponential with psi = 0, V = -P/2 at the load and M = V = 0 at
  the end;
* the reduced body: its static equilibrium (a root of the generalized forces: elastic, gravity, contact on
  the stations, P at X1 = 1/2) for n = 1 ... 16 free-free modes per field, and with the package's
  attachment fields for a load at the middle added (``Attachment(points=(0.5,))``); the deflection under P is
  its axis minus the gravity-only one.

Nondimensional: k = 100 (b = 9.9, a long beam: b L ~ 10), P = 0.1, g = 1.

    .venv/bin/python -m validation.contact_winkler [--fast] [--publish]
"""

from __future__ import annotations

import time

import numpy as np
from scipy.linalg import expm
from scipy.optimize import fsolve

import exu_floatbeam as fb
from exu_floatbeam.discretization import discrete_model
from exu_floatbeam.model.attachment import Attachment
from exu_floatbeam.model.body import axis_shape_rows
from exu_floatbeam.model.loads import BodyLoad
from exu_floatbeam.model.loads.contact import Contact
from validation._lib.publish import table_main

K, P, G, R = 100.0, 0.1, 1.0, 0.05
X_PROBE = np.linspace(0.0, 1.0, 41)


def hetenyi(beam: fb.BeamParameters, x: np.ndarray) -> np.ndarray:
    """Euler-Bernoulli deflection (down positive) of the free-free beam under P at 1/2 (module docstring)."""
    ei = beam.alpha1 * beam.alpha2
    b = (K / (4.0 * ei)) ** 0.25
    half = 0.5

    def basis(xi, d):   # the four homogeneous solutions and their derivatives at xi (distance from the load)
        out = []
        for sign in (1.0, -1.0):
            for trig in ("cos", "sin"):
                z = (sign + 1j) * b
                f = np.exp(z * xi) * z ** d
                out.append(f.real if trig == "cos" else f.imag)
        return np.array(out)
    rows = np.array([basis(0.0, 1), ei * basis(0.0, 3), basis(half, 2), basis(half, 3)])
    coefficients = np.linalg.solve(rows, np.array([0.0, P / 2.0, 0.0, 0.0]))
    xi = np.abs(x - 0.5)
    return np.array([basis(v, 0) @ coefficients for v in xi])


def timoshenko(beam: fb.BeamParameters, x: np.ndarray) -> np.ndarray:
    """Timoshenko deflection (down positive) of the same problem (module docstring)."""
    ei, kga = beam.alpha1 * beam.alpha2, 1.0
    a = np.array([[0.0, 1.0, 0.0, 1.0 / kga], [0.0, 0.0, 1.0 / ei, 0.0], [0.0, 0.0, 0.0, -1.0], [K, 0.0, 0.0, 0.0]])
    end = expm(0.5 * a)
    # y(1/2+) = (w0, 0, M0, -P/2); rows M, V of y(1) vanish
    lhs = end[2:, [0, 2]]
    rhs = -end[2:, 3] * (-P / 2.0)
    w0, m0 = np.linalg.solve(lhs, rhs)
    y0 = np.array([w0, 0.0, m0, -P / 2.0])
    return np.array([(expm(abs(v - 0.5) * a) @ y0)[0] for v in x])


class PointLoad(BodyLoad):
    """A constant global force on the axis point X1 = x0."""

    name = "point load"

    def __init__(self, body, x0: float, force):
        self.body, self.force = body, np.asarray(force, dtype=float)
        self.local0 = np.array([x0 - 1.0, 0.0])
        self.shape = axis_shape_rows(body.basis, np.array([x0]))[0]

    def generalized_force(self, t, zeta, zeta_dot):
        return self.force @ self.body.point_jacobian(zeta, self.local0, self.shape)


def static_axis(n_modes: int, load: float, attachment: bool = False) -> np.ndarray:
    """The reduced body's static axis height at X_PROBE (head fixed at x = 0: no horizontal forces)."""
    basis = Attachment(points=(0.5,)) if attachment else "free_free"
    sc = fb.Scenario(deformation="dynamic", n_modes=n_modes, basis=basis,
                     substrate=fb.StraightLine(start=(0.0, 0.0), end=(5.0, 0.0)),
                     path_following=False, gravity=G, contact=Contact(stiffness=K, radius=R, damping_ratio=0.0),
                     initial_head_offset=(0.0, R - G / K))
    model = discrete_model(sc)
    extra = PointLoad(model.body, 0.5, (0.0, -load))
    zeta0, zeta_dot = model.initial_coordinates()

    def residual(free):
        zeta = np.concatenate([[zeta0[0]], free])
        force = model.load_forces(0.0, zeta, zeta_dot) + extra.generalized_force(0.0, zeta, zeta_dot)
        force[3:] += model.elastic.force(zeta[3:])
        return force[1:]
    free = fsolve(residual, zeta0[1:], xtol=1e-13)
    zeta = np.concatenate([[zeta0[0]], free])
    return model.body.axis_points(zeta, X_PROBE)[:, 1]


def coordinates(n_modes: int, attachment: bool) -> int:
    """The reduced body's generalized coordinates (3 rigid + the basis' amplitudes)."""
    basis = Attachment(points=(0.5,)).build(fb.paper_beam(), n_modes) if attachment else fb.modal_basis(
        fb.paper_beam(), n_modes)
    return 3 + basis.layout.size


def compute(fast: bool = False) -> dict:
    """Deflections and errors (fast: n = 1, 2, 4)."""
    start = time.perf_counter()
    beam = fb.paper_beam()
    eb, tim = hetenyi(beam, X_PROBE), timoshenko(beam, X_PROBE)
    rows = []
    for attachment in (False, True):
        for n in ((1, 2, 4) if fast else (1, 2, 3, 4, 6, 8, 12, 16)):
            deflection = static_axis(n, 0.0, attachment) - static_axis(n, P, attachment)
            rows.append({"n": n, "basis": 'Attachment(points=(0.5,))' if attachment else "free-free",
                         "coordinates": coordinates(n, attachment),
                         "centre": deflection[20], "timoshenko": float(np.max(np.abs(deflection - tim))),
                         "hetenyi": float(np.max(np.abs(deflection - eb)))})
    return {"rows": rows, "eb_centre": eb[20], "tim_centre": tim[20],
            "shear": float(np.max(np.abs(eb - tim))), "beta": (K / (4 * beam.alpha1 * beam.alpha2)) ** 0.25,
            "wall": time.perf_counter() - start}


def markdown(r: dict) -> str:
    lines = ["# Winkler foundation: the contact layer under a point load at mid-length", "",
             f"Generated by `.venv/bin/python -m validation.contact_winkler --publish` ({r['wall']:.0f} s). "
             f"k = {K:g}, P = {P:g} at X1 = 1/2, g = {G:g} (every station stays in contact), paper beam "
             f"(alpha1 = 3.12, alpha2 = 1/1200): b = (k / 4EI)^(1/4) = {r['beta']:.3g}.", "",
             f"Deflection under the load: Hetenyi (Euler-Bernoulli) {r['eb_centre']:.6e}, Timoshenko "
             f"{r['tim_centre']:.6e}; the two differ by up to {r['shear']:.3e} along the beam (shear "
             f"flexibility, b^2 EI / kGA = {r['beta'] ** 2 * 3.12 / 1200:.2f}). Errors are max over 41 points "
             "of the axis.", "",
             "| basis | n (free-free modes per field) | coordinates | deflection under the load | "
             "error vs Timoshenko BVP | error vs Hetenyi (EB) |", "|---|---|---|---|---|---|"]
    for row in r["rows"]:
        lines.append(f"| {row['basis']} | {row['n']} | {row['coordinates']} | {row['centre']:.6e} | "
                     f"{row['timoshenko']:.2e} | {row['hetenyi']:.2e} |")
    lines += ["", "The reduced body converges to the Timoshenko solution (the model is a Timoshenko beam); its "
              "distance to Hetenyi's Euler-Bernoulli solution levels off at the shear-flexibility difference. "
              "The free-free modes are smooth, so the kink of the deflection under the point load converges "
              "slowly; the attachment fields of a load at the middle (the free-free beam's inertia-relieved static "
              "responses to a unit force and moment there, `basis=Attachment(points=(0.5,))`) carry the kink. "
              "The remaining error is the station quadrature of the foundation (Gauss-Lobatto, the kink at the "
              "middle station)."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    """Command line: ``--fast``, ``--out DIR`` or ``--publish``; writes ``contact_winkler.md``."""
    return table_main("contact_winkler.md", compute, markdown, __doc__, argv)


if __name__ == "__main__":
    raise SystemExit(main())
