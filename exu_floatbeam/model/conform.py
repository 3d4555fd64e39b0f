"""The conforming additions to the modal shape feedback (10c): curvature feedforward and the springs' reaction.

Both act with the modal feedback's closest points, those of the undeformed
axis points ``p_i = d + (X_i - 1) e1`` (one projection serves all three terms),
and both are off by default (the paper's (10c) alone).

**Curvature feedforward** (``curvature_feedforward = k_ff >= 0``): the body is
given the preferred curvature ``kappa0(X1) = k_ff kappa_eta(s_bar(X1))``, the
substrate's signed curvature per unit arc length at the closest point. The
bending energy in the package's units (bending stiffness ``alpha1 alpha2``)
becomes ``1/2 int alpha1 alpha2 (psi' - kappa0)^2 dX1``; its part linear in
``psi`` is the generalized force on the psi-amplitudes c

    Q_c,j = k_ff alpha1 alpha2 int kappa_eta(s_bar(X1)) psibar_j'(X1) dX1
          ~ k_ff alpha1 alpha2 sum_i l_i kappa_eta(s_bar_i) psibar_j'(X_i),

a bending moment ``alpha1 alpha2 kappa0`` along the body (its quadratic part is
the elastic law's own). It depends on the frame pose only, so the quasi-static
deformation stays one constant linear system.

**Spring reaction** (``spring_reaction=True``): the distributed spring line load
``b2(X1) e2`` of (10c) also acts on the frame rows, as a force of that line load
applied at the undeformed axis points:

    Q_d = e2 sum_i l_i b2_i,    Q_theta = sum_i l_i b2_i (X_i - 1)

(d in global components; the moment about the frame origin p(1) = d).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .shape import ModalShapeLoad

if TYPE_CHECKING:
    from ..parameters import ControlGains
    from ..substrate import Curve
    from .body import FloatingBody


class ConformingModalLoad(ModalShapeLoad):
    """The modal shape feedback with curvature feedforward and/or the springs' reaction on the frame.

    Parameters
    ----------
    body : FloatingBody
    gains : ControlGains
    gap : (float, float)
        The gap vector g in body-frame components.
    substrate : Curve
        Where the feedforward's curvatures come from (the closest-point parameters index it).
    curvature_feedforward : float
        The gain k_ff >= 0 (0: no feedforward).
    spring_reaction : bool
        The spring line load acts on the frame rows too.
    """

    def __init__(self, body: FloatingBody, gains: ControlGains, gap, substrate: Curve, curvature_feedforward: float,
                 spring_reaction: bool):
        super().__init__(body, gains, gap)
        self.substrate = substrate
        self.curvature_feedforward = float(curvature_feedforward)
        self.spring_reaction = bool(spring_reaction)
        beam = body.beam
        slope = body.basis.psi(body.stations, 1)                                      # psibar'(X_i), (N, n_psi)
        # k_ff alpha1 alpha2 diag(l) psibar': Q_c = moment_weighted^T kappa(s_bar)
        self.moment_weighted = (self.curvature_feedforward * beam.alpha1 * beam.alpha2) * slope * body.weights[:, None]
        self.psi_rows = body.layout.psi

    def feedforward(self, s_bar: np.ndarray) -> np.ndarray:
        """``Q_c`` for the closest-point parameters ``s_bar`` of the undeformed axis points.

        Parameters
        ----------
        s_bar : ndarray, shape (N,) or (N, k)

        Returns
        -------
        ndarray, shape (n_psi,) or (n_psi, k)
        """
        return self.moment_weighted.T @ self.substrate.curvature(s_bar)

    def feedforward_energy(self, zeta: np.ndarray, s_bar: np.ndarray) -> float:
        """``1/2 sum_i l_i alpha1 alpha2 (psi'(X_i) - kappa0_i)^2``: the bending energy with the preferred curvature.

        Its gradient in c is ``alpha1 alpha2 psibar'^T diag(l) psibar' c - Q_c`` (the tests check it).

        Parameters
        ----------
        zeta : ndarray, shape (3+m,)
        s_bar : ndarray, shape (N,)

        Returns
        -------
        float
        """
        beam, body = self.body.beam, self.body
        slope = body.basis.psi(body.stations, 1) @ zeta[3:][self.psi_rows]
        kappa0 = self.curvature_feedforward * self.substrate.curvature(s_bar)
        return 0.5 * beam.alpha1 * beam.alpha2 * float(body.weights @ (slope - kappa0) ** 2)

    def frame_reaction(self, theta: float, b2: np.ndarray) -> np.ndarray:
        """``(Q_d1, Q_d2, Q_theta)`` of the line load ``b2`` (module docstring).

        Parameters
        ----------
        theta : float
        b2 : ndarray, shape (N,)

        Returns
        -------
        ndarray, shape (3,)
        """
        lb = self.body.weights * b2
        total = float(np.sum(lb))
        return np.array([-math.sin(theta) * total, math.cos(theta) * total, float(lb @ self.p_local)])

    def force(self, zeta, projector):
        """The modal (10c) on the w-rows, plus the feedforward on the psi-rows and the reaction on the frame rows.

        Parameters
        ----------
        zeta : ndarray, shape (3+m,)
        projector : Curve or TangentLineProjector

        Returns
        -------
        ndarray, shape (3+m,)
        """
        b2, s_bar = self.line_load(zeta, projector)
        out = np.zeros(self.body.n_coordinates)
        out[3:][self.rows] = self.w_weighted.T @ b2
        if self.curvature_feedforward > 0.0:
            out[3:][self.psi_rows] += self.feedforward(s_bar)
        if self.spring_reaction:
            out[:3] = self.frame_reaction(zeta[2], b2)
        return out
