"""Why the free-free basis converges slowly against the fine mesh, and which shapes fix it: the linearized loop.

The fine-beam comparison (``fine_beam_comparison.py``) drives the robot with
``head_feedback="section"`` (a PD force and torque on the head cross-section)
and ``shape_feedback="nodal"`` (springs at the stations). Linearized about the
straight undeformed body lying on a straight substrate, the transverse motion
(w, psi) obeys

    M x'' + C_h x' + (K + K_s + K_h) x = 0,

K, M the Timoshenko beam's stiffness and mass, K_s the springs ``kb`` per unit
length on w, K_h and C_h the head gains on w(1) (kd, kbd) and on the section
angle psi(1) (kt, kbt). Its eigenvalues are computed three ways:

* the truth: the package's FE beam (``exu_floatbeam.model.fe``, absolute
  coordinates), on NE and NE/2 elements to state its accuracy;
* the span of the reduced model linearized: the two rigid motions and the n
  free-free w and psi fields with separate amplitudes (the FFRF kinematics
  ``d + A(theta) (ubar0 + S q)`` linearized), a Ritz projection of the FE matrices;
* that span plus four attachment fields: w and psi of the free-free beam's
  inertia-relief static response to a unit head force and a unit head moment
  (polynomials of degree 5 and 4, independent of the gains).

A force and a moment at a free end are what free-free modes represent worst:
every mode has zero bending moment there. The table shows the reduced model's
errors falling slowly with n, and by orders of magnitude once the attachment
fields are in the basis.

``--nonlinear`` then simulates such a basis (:class:`HeadAttachmentBasis`, a
trial outside the package) against the fine ``ObjectBeamGeometricallyExact2D``
mesh of the fine-beam comparison, perturbed start (0.02, 0.03 rad), t in [0, 30]:
with the paper's arch and with half and a quarter of its curvature, for growing
n, for half and twice the perturbation, and with the head started 0.05 ahead of
and behind the target (an axial pre-load of either sign); each also with the
elastic forces from the exact (Reissner) strains of the fields (:class:`ExactStrains`;
about 20 minutes).

    python validation/head_load_correction.py [--nonlinear]

writes ``validation/out/head_load_correction.md`` (and ``head_load_trial.md``).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import exu_floatbeam as fb
from exu_floatbeam.model.basis import Basis, FieldLayout
from exu_floatbeam.model.elastic import ElasticForce, ElasticLaw
from exu_floatbeam.model.fe import fe_bending_matrices
from validation._common import out_dir, parser, report

N_EIGEN = 4          # lowest oscillatory closed-loop eigenvalues compared
_XQ, _WQ = np.polynomial.legendre.leggauss(200)
_XQ, _WQ = 0.5 * (_XQ + 1.0), 0.5 * _WQ   # Gauss-Legendre on [0, 1] for the trial basis' inner products
SHIFT = 5.0j         # shift-invert centre for the FE eigenvalues


class LinearLoop:
    """The linearized closed loop on an FE mesh of ``n_elements`` (dofs ``[w_0, psi_0, ..., w_N, psi_N]``)."""

    def __init__(self, beam: fb.BeamParameters, gains: fb.ControlGains, n_elements: int):
        fe = fe_bending_matrices(beam.alpha1, beam.alpha2, n_elements)
        self.beam, self.x = beam, fe.nodes
        n_dof = fe.stiffness.shape[0]
        h = 1.0 / n_elements
        springs = sp.diags(np.full(n_elements + 1, 2.0 / 3.0 * h)) + sp.diags(np.full(n_elements, h / 6.0), 1) \
            + sp.diags(np.full(n_elements, h / 6.0), -1)
        springs = springs.tolil()
        springs[0, 0] = springs[-1, -1] = h / 3.0                     # consistent int w dw of linear elements
        spread = sp.csr_matrix((np.ones(n_elements + 1), (2 * np.arange(n_elements + 1), np.arange(n_elements + 1))),
                               shape=(n_dof, n_elements + 1))         # w nodes -> dofs
        head_w, head_psi = n_dof - 2, n_dof - 1
        self.damping = sp.csr_matrix(([gains.velocity_gain, gains.angular_velocity_gain], ([head_w, head_psi],
                                                                                           [head_w, head_psi])),
                                     shape=(n_dof, n_dof))
        head = sp.csr_matrix(([gains.position_gain, gains.angle_gain], ([head_w, head_psi], [head_w, head_psi])),
                             shape=(n_dof, n_dof))
        self.mass = fe.mass.tocsc()
        self.stiffness = (fe.stiffness + gains.shape_gain * spread @ springs.tocsr() @ spread.T + head).tocsc()

    def field(self, w=None, psi=None) -> np.ndarray:
        """A dof vector with the nodal values ``w`` and ``psi`` (zero where not given)."""
        v = np.zeros(self.mass.shape[0])
        if w is not None:
            v[0::2] = w
        if psi is not None:
            v[1::2] = psi
        return v

    def eigenvalues(self) -> np.ndarray:
        """The lowest oscillatory eigenvalues (imaginary part > 0), by modulus."""
        n = self.mass.shape[0]
        eye, zero = sp.identity(n, format="csc"), sp.csc_matrix((n, n))
        a = sp.bmat([[zero, eye], [-self.stiffness, -self.damping]], format="csc")
        b = sp.bmat([[eye, zero], [zero, self.mass]], format="csc")
        lu = spla.splu((a - SHIFT * b).astype(complex).tocsc())
        operator = spla.LinearOperator(a.shape, matvec=lambda v: lu.solve(b @ v), dtype=complex)
        mu = spla.eigs(operator, k=3 * N_EIGEN, which="LM", return_eigenvectors=False)
        return _oscillatory(SHIFT + 1.0 / mu)

    def ritz_eigenvalues(self, columns) -> np.ndarray:
        """The eigenvalues of the loop projected on the span of ``columns``."""
        phi = self._orthonormal(columns)
        k, c = phi.T @ (self.stiffness @ phi), phi.T @ (self.damping @ phi)
        m = phi.shape[1]
        state = np.block([[np.zeros((m, m)), np.eye(m)], [-k, -c]])
        return _oscillatory(la.eigvals(state))


    def _orthonormal(self, columns) -> np.ndarray:
        """Mass-orthonormal columns spanning ``columns``: Gram-Schmidt, twice per column.

        The Gram matrix of the separate w and psi fields is ill-conditioned (about 1e12 at n = 12); its
        eigendecomposition would square that, Gram-Schmidt with reorthogonalization does not.
        """
        basis = []
        for v in columns:
            v = np.array(v, dtype=float)
            size = np.sqrt(v @ (self.mass @ v))
            for _ in range(2):
                for q in basis:
                    v -= (q @ (self.mass @ v)) * q
            norm = np.sqrt(v @ (self.mass @ v))
            if norm <= 1e-10 * size:
                raise ValueError("a basis column is a combination of the others")
            basis.append(v / norm)
        return np.column_stack(basis)


def _oscillatory(values) -> np.ndarray:
    values = values[values.imag > 1e-9]
    return values[np.argsort(np.abs(values))]


def attachment_fields(beam: fb.BeamParameters, force: float, moment: float):
    """w and psi (numpy Polynomials in X1) of the free-free beam under a head force and moment, inertia relieved.

    Nondimensional statics (shear stiffness 1, bending stiffness alpha1 alpha2, mass 1, rotary inertia alpha2):
    shear force ``V = w' - psi`` and moment ``M = alpha1 alpha2 psi'`` with ``V' = -q``, ``M' + V = -m``,
    free at X1 = 0, ``V(1) = force``, ``M(1) = moment``. The loads are the rigid-body inertia of the end
    loads: translation ``a = force``, rotation about the centre of mass
    ``alpha = (moment + force / 2) / (1/12 + alpha2)``, so ``q = -(a + alpha (X - 1/2))`` and
    ``m = -alpha2 alpha``. The integration constants are rigid motions (in the basis already): zero.
    """
    x = np.polynomial.Polynomial([0.0, 1.0])
    a1, a2 = beam.alpha1, beam.alpha2
    acc, alpha = force, (moment + 0.5 * force) / (1.0 / 12.0 + a2)
    shear = acc * x + alpha * (x ** 2 / 2 - x / 2)
    bending = -(acc * x ** 2 / 2 + alpha * (x ** 3 / 6 - x ** 2 / 4) - a2 * alpha * x)
    psi = (bending / (a1 * a2)).integ()
    return (shear + psi).integ(), psi


class _Field:
    """``p(X1) - G(X1) c``: a polynomial minus a combination of the modal fields G (one kind: u, w or psi)."""

    def __init__(self, poly, coefficients):
        self.poly, self.coefficients = poly, np.asarray(coefficients, dtype=float)

    def __call__(self, x, derivative, modal):
        p = self.poly.deriv(derivative) if derivative else self.poly
        return p(x) - modal(x, derivative) @ self.coefficients

    def minus(self, scale, other):
        return _Field(self.poly - scale * other.poly, self.coefficients - scale * other.coefficients)


def _orthonormal_fields(polys, modal, weight):
    """Gram-Schmidt (twice) of ``polys`` against the modal fields and each other in ``weight * int f g``."""
    sqrt_w = np.sqrt(_WQ)
    g = sqrt_w[:, None] * modal(_XQ, 0)
    out = []
    for p in polys:
        f = _Field(p, np.zeros(g.shape[1]))
        for _ in range(2):
            f = _Field(f.poly, f.coefficients + np.linalg.lstsq(g, sqrt_w * f(_XQ, 0, modal), rcond=None)[0])
            for e in out:
                f = f.minus(weight * (_WQ @ (f(_XQ, 0, modal) * e(_XQ, 0, modal))), e)
        norm = np.sqrt(weight * (_WQ @ f(_XQ, 0, modal) ** 2))
        out.append(_Field(f.poly * (1.0 / norm), f.coefficients / norm))
    return out


class HeadAttachmentBasis(Basis):
    """A trial basis, not in the package: per field the n free-free modes and two more shapes (n + 2 amplitudes).

    u: the axial mode n + 1 and the axial attachment ``(X1^2 - 1/3) / (2 alpha1)``; w and psi: the fields of the
    head-force and head-moment attachments (:func:`attachment_fields`). Each attachment pair is first made
    mass-orthogonal to the rigid translation (1, 0) and rotation (X1 - 1, 1): split into separate w and psi
    fields otherwise, the two nearly span the rigid rotation and the FFRF mass matrix becomes ill-conditioned.
    Then every field is orthonormalized against the modal fields of its kind. It implements the package's
    basis protocol (:class:`exu_floatbeam.model.basis.Basis`) with ``n_modes = n + 2`` amplitudes per field.
    """

    def __init__(self, beam: fb.BeamParameters, n: int):
        self.alpha1, self.alpha2, self.n_modes = beam.alpha1, beam.alpha2, n + 2
        self.layout = FieldLayout(n + 2, n + 2, n + 2)
        self._modes, self._axial = fb.modal_basis(beam, n), fb.modal_basis(beam, n + 1)
        x = np.polynomial.Polynomial([0.0, 1.0])
        translation = np.column_stack([np.ones_like(_XQ), np.zeros_like(_XQ)])
        rotation_ = np.column_stack([_XQ - 1.0, np.ones_like(_XQ)])
        rigid = np.stack([translation, rotation_])                  # (2 motions, points, (w, psi))
        weights = np.array([1.0, beam.alpha2])                      # mass and rotary inertia per length
        gram = np.einsum("aqk,bqk,q,k->ab", rigid, rigid, _WQ, weights)
        pairs = []
        for force, moment in ((1.0, 0.0), (0.0, 1.0)):
            w, psi = attachment_fields(beam, force, moment)
            values = np.column_stack([w(_XQ), psi(_XQ)])
            c = np.linalg.solve(gram, np.einsum("aqk,qk,q,k->a", rigid, values, _WQ, weights))
            pairs.append((w - c[0] - c[1] * (x - 1.0), psi - c[1]))
        # the axial attachment less its mean: a constant u is the rigid translation along e1
        self._u = _orthonormal_fields([(x ** 2 - 1.0 / 3.0) / (2.0 * beam.alpha1)], self._axial.u, 1.0)
        self._w = _orthonormal_fields([p[0] for p in pairs], self._modes.w, 1.0)
        self._psi = _orthonormal_fields([p[1] for p in pairs], self._modes.psi, beam.alpha2)

    def _fields(self, modal, extra, x, derivative):
        x = np.asarray(x, dtype=float)
        return np.column_stack([modal(x, derivative)] + [f(x, derivative, modal) for f in extra])

    def u(self, x, derivative: int = 0) -> np.ndarray:
        return self._fields(self._axial.u, self._u, x, derivative)

    def w(self, x, derivative: int = 0) -> np.ndarray:
        return self._fields(self._modes.w, self._w, x, derivative)

    def psi(self, x, derivative: int = 0) -> np.ndarray:
        return self._fields(self._modes.psi, self._psi, x, derivative)


def compute(fast: bool = False) -> dict:
    """Errors of the N_EIGEN lowest closed-loop eigenvalues for the bases (fast: coarser mesh, n = 2 and 4)."""
    beam, gains = fb.paper_beam(), fb.ControlGains()
    n_elements = 1000 if fast else 4000
    ns = (2, 4) if fast else (2, 4, 6, 8, 12)
    loop = LinearLoop(beam, gains, n_elements)
    truth = loop.eigenvalues()[:N_EIGEN]
    coarse = LinearLoop(beam, gains, n_elements // 2).eigenvalues()[:N_EIGEN]
    x = loop.x
    rigid = [loop.field(np.ones_like(x)), loop.field(x - 1.0, np.ones_like(x))]
    corrections = []
    for force, moment in ((1.0, 0.0), (0.0, 1.0)):
        w, psi = attachment_fields(beam, force, moment)
        corrections += [loop.field(w(x)), loop.field(psi=psi(x))]

    def errors(columns):
        values = loop.ritz_eigenvalues(columns)
        return [float(np.min(np.abs(values - t))) for t in truth]

    rows = []
    for n in ns:
        basis = fb.modal_basis(beam, n)
        modes = ([loop.field(w) for w in basis.w(x).T] + [loop.field(psi=p) for p in basis.psi(x).T])
        rows.append({"n": n, "basis": "free-free", "coordinates": 2 + 2 * n, "errors": errors(rigid + modes)})
        rows.append({"n": n, "basis": "free-free + attachment", "coordinates": 6 + 2 * n,
                     "errors": errors(rigid + modes + corrections)})
        trial = HeadAttachmentBasis(beam, n)
        rows.append({"n": n, "basis": "HeadAttachmentBasis (simulated below)", "coordinates": 6 + 2 * n,
                     "errors": errors(rigid + [loop.field(w) for w in trial.w(x).T]
                                      + [loop.field(psi=p) for p in trial.psi(x).T])})
    return {"n_elements": n_elements, "truth": truth, "mesh_accuracy": np.abs(coarse - truth), "rows": rows}


def markdown(result: dict) -> str:
    truth = result["truth"]
    lines = ["# The free-free basis against the head loads: linearized closed loop on a straight substrate", "",
             "head_feedback='section', shape_feedback='nodal', paper beam and gains; transverse motion. "
             "Errors |lambda_Ritz - lambda_FE| of the lowest oscillatory eigenvalues. free-free: the reduced "
             "model's span (two rigid motions, n w fields and n psi fields); + attachment: with the w and psi "
             "fields of the inertia-relief static response to a unit head force and a unit head moment.", "",
             f"FE truth on {result['n_elements']} elements: "
             + ", ".join(f"{t.real:.5f} {t.imag:+.5f}i" for t in truth)
             + "; its change from half the elements: " + ", ".join(f"{e:.1e}" for e in result["mesh_accuracy"]), "",
             "| basis | n | coordinates | " + " | ".join(f"error at {t.imag:.3f}i" for t in truth) + " |",
             "|---|---|---|" + "---|" * len(truth)]
    for r in result["rows"]:
        lines.append(f"| {r['basis']} | {r['n']} | {r['coordinates']} | "
                     + " | ".join(f"{e:.1e}" for e in r["errors"]) + " |")
    return "\n".join(lines) + "\n"


class ExactStrainForce(ElasticForce):
    """Elastic forces from the Reissner beam strains of the body-frame fields, in place of the linear ``-Kbar q``.

    With the axis point ``(X1 - 1 + u, w)`` and the section angle ``psi`` in the body frame (both exact in the
    FFRF kinematics), ``eps = (1 + u') cos psi + w' sin psi - 1``, ``gamma = w' cos psi - (1 + u') sin psi``,
    ``kappa = psi'`` and ``U = 1/2 int (alpha1 eps^2 + gamma^2 + alpha1 alpha2 kappa^2) dX1``. The axial force
    then stiffens or softens bending (geometric stiffening), which ``Kbar`` (the linearization of U) leaves out.
    A trial for this script (through the package's elastic-force protocol), not in the package.
    """

    def __init__(self, body, n_quadrature: int = 80):
        x, wq = np.polynomial.legendre.leggauss(n_quadrature)
        x, self.wq = 0.5 * (x + 1.0), 0.5 * wq
        b = body.basis
        self.du, self.dw, self.p, self.dp = b.u(x, 1), b.w(x, 1), b.psi(x), b.psi(x, 1)
        self.layout, self.a1, self.a2, self.stiffness = body.layout, body.beam.alpha1, body.beam.alpha2, body.stiffness

    def _strains(self, q):
        lay = self.layout
        du, dw = self.du @ q[lay.u], self.dw @ q[lay.w]
        p, dp = self.p @ q[lay.psi], self.dp @ q[lay.psi]
        c, s = np.cos(p), np.sin(p)
        return (1.0 + du) * c + dw * s - 1.0, dw * c - (1.0 + du) * s, dp, c, s

    def energy(self, q) -> float:
        eps, gamma, kappa, _, _ = self._strains(q)
        return 0.5 * float(self.wq @ (self.a1 * eps ** 2 + gamma ** 2 + self.a1 * self.a2 * kappa ** 2))

    def force(self, q) -> np.ndarray:
        """``-dU/dq``, shape (m,)."""
        eps, gamma, kappa, c, s = self._strains(q)
        a1, wq = self.a1, self.wq
        # d eps / d(u', w', psi) = (c, s, gamma), d gamma / d(u', w', psi) = (-s, c, -(1 + eps))
        return -np.concatenate([(wq * (a1 * eps * c - gamma * s)) @ self.du,
                                (wq * (a1 * eps * s + gamma * c)) @ self.dw,
                                (wq * (a1 * eps * gamma - gamma * (1.0 + eps))) @ self.p
                                + (wq * (a1 * self.a2 * kappa)) @ self.dp])


class ExactStrainTrial(ElasticLaw):
    """The elastic law of :class:`ExactStrainForce` (``Scenario(elastic=ExactStrainTrial())``)."""

    name = "exact_strain_trial"

    def bind(self, body) -> ExactStrainForce:
        return ExactStrainForce(body)


def _reduced(scenario, basis=None, exact_strains: bool = False):
    """The standalone solver on ``scenario``, optionally with another basis and with :class:`ExactStrainTrial`."""
    changes = {}
    if basis is not None:
        changes.update(basis=basis, n_modes=basis.n_modes)
    if exact_strains:
        changes["elastic"] = ExactStrainTrial()
    return fb.simulate(scenario.replace(**changes) if changes else scenario)


def nonlinear(fast: bool = False) -> list:
    """The trial basis against the fine mesh: rows (curvature, start, n, free-free error, trial error)."""
    from validation import fine_beam_comparison as fbc
    from validation._reference_beam import simulate_reference

    t_end, mesh, settled = (3.0, 16, 1.0) if fast else (30.0, 64, fbc.SETTLED)
    beam = fb.paper_beam()
    base = fbc.STARTS[0]
    # (curvature, (normal offset, angle), head offset along the path, n values)
    cases = ([(0.1, base, 0.0, (2,))] if fast else
             [(0.1, base, 0.0, (2, 4, 8)), (0.05, base, 0.0, (4,)), (0.025, base, 0.0, (2, 4, 8)),
              (0.1, tuple(0.5 * v for v in base), 0.0, (4,)), (0.1, tuple(2.0 * v for v in base), 0.0, (4,)),
              (0.025, base, 0.05, (4,)), (0.025, base, -0.05, (4,))])
    rows = []
    for curvature, start, along, ns in cases:
        sc = dataclasses.replace(fbc.scenario(*start, t_end=t_end), substrate=fb.PaperPath(coefficient=curvature),
                                 initial_head_offset=(along, start[0]))
        ref = simulate_reference(sc, n_elements=mesh)
        for n in ns:
            sc_n = dataclasses.replace(sc, n_modes=n)
            free = fbc.windows(ref.t, fbc.point_errors(_reduced(sc_n), ref), settled)
            trial_basis = HeadAttachmentBasis(beam, n)
            trial = fbc.windows(ref.t, fbc.point_errors(_reduced(sc_n, trial_basis), ref), settled)
            exact = fbc.windows(ref.t, fbc.point_errors(_reduced(sc_n, trial_basis, exact_strains=True), ref), settled)
            rows.append({"curvature": curvature, "start": start, "along": along, "n": n, "free_free": free,
                         "trial": trial, "exact": exact})
            print(f"curvature {curvature:g}, start {start}, along {along:g}, n = {n}: free-free {free['all']:.2e}, "
                  f"trial {trial['all']:.2e}, trial + exact strains {exact['all']:.2e}", flush=True)
    return rows


def nonlinear_markdown(rows: list) -> str:
    lines = ["# The head-attachment trial basis against the fine mesh", "",
             "head_feedback='section', shape_feedback='nodal', t in [0, 30], PaperPath with the given parabola "
             "coefficient (the paper's 0.1). Max over t and over the tail, middle and head of the position "
             "difference to the 64-element ObjectBeamGeometricallyExact2D mesh (its own accuracy: 2.3e-5). "
             "free-free: the package's model with n modes per field; trial: HeadAttachmentBasis, n modes + 2 "
             "shapes per field. along: the head's initial offset along the path (> 0 ahead of the target, so "
             "that the head PD first pushes the body: compression; < 0 behind it: tension).", "",
             "trial + exact strains: the same with the elastic forces from the Reissner strains (ExactStrains) "
             "instead of Kbar q.", "",
             "| curvature | start (offset, angle) | along | n | free-free | trial | trial + exact strains |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['curvature']:g} | {r['start'][0]:g}, {r['start'][1]:g} | {r['along']:g} | {r['n']} | "
                     f"{r['free_free']['all']:.2e} | {r['trial']['all']:.2e} | {r['exact']['all']:.2e} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    p = parser(__doc__)
    p.add_argument("--nonlinear", action="store_true", help="also simulate the trial basis against the mesh")
    args = p.parse_args(argv)
    folder = out_dir(args)
    tables = {"head_load_correction.md": markdown(compute())}
    if args.nonlinear:
        tables["head_load_trial.md"] = nonlinear_markdown(nonlinear())
    report(tables, folder)


if __name__ == "__main__":
    main()
