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
  the stations, P at X1 = 1/2) for n = 1 ... 16 free-free modes per field, and with the centre-load
  attachment pair added (:class:`CentreAttachmentBasis`); the deflection under P is its axis minus the
  gravity-only one.

Nondimensional: k = 100 (b = 9.9, a long beam: b L ~ 10), P = 0.1, g = 1.

    .venv/bin/python -m validation.contact_winkler [--fast] [--publish]
"""

from __future__ import annotations

import time

import numpy as np
from scipy.linalg import expm
from scipy.optimize import fsolve

import exu_floatbeam as fb
from exu_floatbeam.model.basis import Basis, FieldLayout
from exu_floatbeam.model.contact import Contact
from exu_floatbeam.model.kinematics import axis_shape_rows
from exu_floatbeam.model.loads import BodyLoad
from exu_floatbeam.model.system import discrete_model
from validation._common import out_dir, parser, report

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


class _Piecewise:
    """A field made of two numpy Polynomials, on [0, 1/2) and [1/2, 1], minus modal fields: ``p(x) - G(x) c``."""

    def __init__(self, left, right, modal=None, coefficients=None):
        self.left, self.right, self.modal = left, right, modal
        self.coefficients = None if coefficients is None else np.asarray(coefficients, dtype=float)

    def __call__(self, x, derivative=0):
        x = np.asarray(x, dtype=float)
        left = self.left.deriv(derivative) if derivative else self.left
        right = self.right.deriv(derivative) if derivative else self.right
        out = np.where(x < 0.5, left(x), right(x))
        if self.coefficients is not None:
            out = out - self.modal(x, derivative) @ self.coefficients
        return out

    def shifted(self, constant, slope):
        """Minus the rigid field ``constant + slope (x - 1)``."""
        rigid = np.polynomial.Polynomial([constant - slope, slope])
        return _Piecewise(self.left - rigid, self.right - rigid)


def centre_attachment(beam: fb.BeamParameters):
    """w and psi of the free-free beam under a unit point force at X1 = 1/2, inertia relieved (q = -1).

    V = w' - psi, M = alpha1 alpha2 psi': V' = 1 (the relief), V jumps by -1 at 1/2, M' = -V, free ends.
    """
    x = np.polynomial.Polynomial([0.0, 1.0])
    ei = beam.alpha1 * beam.alpha2
    shear_l, shear_r = x, x - 1.0
    moment_l, moment_r = -x ** 2 / 2, -x ** 2 / 2 + (x - 0.5)
    psi_l = (moment_l / ei).integ()
    psi_r = (moment_r / ei).integ(lbnd=0.5, k=psi_l(0.5))
    w_l = (shear_l + psi_l).integ()
    w_r = (shear_r + psi_r).integ(lbnd=0.5, k=w_l(0.5))
    return _Piecewise(w_l, w_r), _Piecewise(psi_l, psi_r)


_XH, _WH = np.polynomial.legendre.leggauss(200)
_XQ = np.concatenate([0.25 * (_XH + 1.0), 0.5 + 0.25 * (_XH + 1.0)])   # Gauss-Legendre on each half
_WQ = np.concatenate([0.25 * _WH, 0.25 * _WH])


class CentreAttachmentBasis(Basis):
    """Free-free modes (n per field) plus the centre-load attachment pair (separate w and psi amplitudes).

    The pair is made mass-orthogonal to the rigid translation and rotation, then each field orthonormal to
    the modal fields of its kind (as the head attachments of ``validation/head_load_correction.py``); u gets
    the axial mode n + 1. ``n_modes = n + 1``. The stiffness is integrated on each half (the shear force
    jumps at the load).
    """

    def __init__(self, beam: fb.BeamParameters, n: int):
        self.alpha1, self.alpha2, self.n_modes = beam.alpha1, beam.alpha2, n + 1
        self.layout = FieldLayout(n + 1, n + 1, n + 1)
        self._modes, self._axial = fb.modal_basis(beam, n), fb.modal_basis(beam, n + 1)
        w, psi = centre_attachment(beam)
        rigid = np.stack([np.column_stack([np.ones_like(_XQ), 0 * _XQ]), np.column_stack([_XQ - 1.0, 1 + 0 * _XQ])])
        weights = np.array([1.0, beam.alpha2])
        gram = np.einsum("aqk,bqk,q,k->ab", rigid, rigid, _WQ, weights)
        c = np.linalg.solve(gram, np.einsum("aqk,qk,q,k->a", rigid, np.column_stack([w(_XQ), psi(_XQ)]), _WQ,
                                            weights))
        w, psi = w.shifted(c[0], c[1]), psi.shifted(c[1], 0.0)
        self._w = self._orthonormal(w, self._modes.w, 1.0)
        self._psi = self._orthonormal(psi, self._modes.psi, beam.alpha2)

    @staticmethod
    def _orthonormal(field, modal, weight):
        g = modal(_XQ, 0)
        coefficients = np.linalg.solve((g * _WQ[:, None]).T @ g, (g * _WQ[:, None]).T @ field(_XQ))
        out = _Piecewise(field.left, field.right, modal, coefficients)
        norm = np.sqrt(weight * (_WQ @ out(_XQ) ** 2))
        return _Piecewise(field.left * (1 / norm), field.right * (1 / norm), modal, coefficients / norm)

    def u(self, x, derivative: int = 0) -> np.ndarray:
        return self._axial.u(x, derivative)

    def w(self, x, derivative: int = 0) -> np.ndarray:
        return np.column_stack([self._modes.w(x, derivative), self._w(x, derivative)])

    def psi(self, x, derivative: int = 0) -> np.ndarray:
        return np.column_stack([self._modes.psi(x, derivative), self._psi(x, derivative)])

    def reduced_stiffness(self, n_quadrature: int | None = None) -> np.ndarray:
        a1, a2, lay, wq = self.alpha1, self.alpha2, self.layout, _WQ
        du, dw, p, dp = self.u(_XQ, 1), self.w(_XQ, 1), self.psi(_XQ), self.psi(_XQ, 1)

        def inner(f, g):
            return (f * wq[:, None]).T @ g
        k = np.zeros((lay.size, lay.size))
        k[lay.u, lay.u] = a1 * inner(du, du)
        k[lay.w, lay.w] = inner(dw, dw)
        k[lay.w, lay.psi] = -inner(dw, p)
        k[lay.psi, lay.w] = -inner(p, dw)
        k[lay.psi, lay.psi] = a1 * a2 * inner(dp, dp) + inner(p, p)
        return 0.5 * (k + k.T)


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
    basis = CentreAttachmentBasis(fb.paper_beam(), n_modes) if attachment else "free_free"
    sc = fb.Scenario(deformation="dynamic", n_modes=n_modes + attachment, basis=basis,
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


def compute(fast: bool = False) -> dict:
    """Deflections and errors (fast: n = 1, 2, 4)."""
    start = time.perf_counter()
    beam = fb.paper_beam()
    eb, tim = hetenyi(beam, X_PROBE), timoshenko(beam, X_PROBE)
    rows = []
    for attachment in (False, True):
        for n in ((1, 2, 4) if fast else (1, 2, 3, 4, 6, 8, 12, 16)):
            deflection = static_axis(n, 0.0, attachment) - static_axis(n, P, attachment)
            rows.append({"n": n, "basis": "free-free + centre attachment" if attachment else "free-free",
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
             "| basis | n (free-free modes per field) | deflection under the load | error vs Timoshenko BVP | "
             "error vs Hetenyi (EB) |", "|---|---|---|---|---|"]
    for row in r["rows"]:
        lines.append(f"| {row['basis']} | {row['n']} | {row['centre']:.6e} | {row['timoshenko']:.2e} | "
                     f"{row['hetenyi']:.2e} |")
    lines += ["", "The reduced body converges to the Timoshenko solution (the model is a Timoshenko beam); its "
              "distance to Hetenyi's Euler-Bernoulli solution levels off at the shear-flexibility difference. "
              "The free-free modes are smooth, so the kink of the deflection under the point load converges "
              "slowly; the centre-load attachment pair (the free-free beam's inertia-relieved static response to "
              "the load, a trial basis of this script, not in the package) carries the kink. The remaining error "
              "is the station quadrature of the foundation (Gauss-Lobatto, the kink at the middle station)."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = parser(__doc__)
    p.add_argument("--fast", action="store_true")
    args = p.parse_args(argv)
    report({"contact_winkler.md": markdown(compute(fast=args.fast))}, out_dir(args))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
