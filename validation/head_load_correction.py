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

The package's ``basis="attachment"`` (:mod:`exu_floatbeam.model.attachment`) is this
basis; its simulations against the fine mesh are in ``fine_beam_comparison.py``.

    .venv/bin/python -m validation.head_load_correction [--publish]

writes ``head_load_correction.md``.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import exu_floatbeam as fb
from exu_floatbeam.model.attachment import AttachmentBasis, point_load_fields
from exu_floatbeam.model.fe import fe_bending_matrices
from validation._lib.publish import table_main

N_EIGEN = 4          # lowest oscillatory closed-loop eigenvalues compared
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
    for w, _, psi, _ in point_load_fields(beam, 1.0)[1]:     # the head force's and moment's static responses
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
        package = AttachmentBasis(beam, n)
        rows.append({"n": n, "basis": 'basis="attachment" (its w and psi fields)', "coordinates": 6 + 2 * n,
                     "errors": errors(rigid + [loop.field(w) for w in package.w(x).T]
                                      + [loop.field(psi=p) for p in package.psi(x).T])})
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


def main(argv=None) -> int:
    """Command line: ``--fast``, ``--out DIR`` or ``--publish``; writes ``head_load_correction.md``."""
    return table_main("head_load_correction.md", compute, markdown, __doc__, argv)


if __name__ == "__main__":
    raise SystemExit(main())
