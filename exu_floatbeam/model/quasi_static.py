"""The quasi-static deformation (paper Sec. 5): ``q`` as the static response at the current rigid state.

With the deformation inertia dropped, the elastic rows read
``-K q + Q_shape(rigid, q) = 0``. For the linear elastic law and the modal
shape feedback (affine in q) that is the constant linear system

    (Kbar + kb W^T diag(l) W) q = W^T diag(l) kb (gap(rigid) - g2)     (on the w-rows),

factored once; the gaps are those of the undeformed axis points at the rigid
pose (:class:`~exu_floatbeam.model.shape.ModalShapeLoad`). The curvature
feedforward (:class:`~exu_floatbeam.model.conform.ConformingModalLoad`) adds
its moment, a function of the rigid pose only, on the psi-rows; the springs'
reaction on the frame rows is :meth:`QuasiStaticDeformation.frame_reaction`.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lu_factor, lu_solve

from ..errors import ParameterError
from .conform import ConformingModalLoad
from .control import substrate_gap
from .elastic import ElasticForce
from .loads.feedback import FeedbackLoads
from .shape import ModalShapeLoad


class QuasiStaticDeformation:
    """The static deformation of the body under its feedback, for any rigid pose.

    Parameters
    ----------
    feedback : FeedbackLoads
        With the modal shape feedback.
    elastic : ElasticForce
        A linear law.
    """

    def __init__(self, feedback: FeedbackLoads, elastic: ElasticForce):
        if not isinstance(feedback.shape_load, ModalShapeLoad) or not elastic.linear:
            raise ParameterError("the quasi-static deformation needs shape_feedback='modal' and a linear elastic "
                                 f"law, got {feedback.shape.name!r} and {type(elastic).__name__}")
        self.feedback, self.elastic = feedback, elastic
        load = feedback.shape_load
        matrix = elastic.stiffness.copy()
        rows = feedback.body.layout.w
        matrix[rows, rows] += load.stiffness
        self._factor = lu_factor(matrix)
        self._rows = rows
        self._size = feedback.body.n_elastic
        load = feedback.shape_load
        self._feedforward = isinstance(load, ConformingModalLoad) and load.curvature_feedforward > 0.0
        self._reaction = isinstance(load, ConformingModalLoad) and load.spring_reaction

    def _embed(self, rest: np.ndarray) -> np.ndarray:
        """The right-hand sides (size, k) of the w-row loads ``rest`` (n_w, k)."""
        rhs = np.zeros((self._size, rest.shape[1]))
        if self.feedback.gains.shape_gain != 0.0:
            rhs[self._rows] = rest
        return rhs

    def static_loads(self, rigid: np.ndarray) -> np.ndarray:
        """The right-hand sides ``f`` of ``(Kbar + K_b) q = f`` at many frame poses.

        Parameters
        ----------
        rigid : ndarray, shape (T, 3)

        Returns
        -------
        ndarray, shape (T, m)
        """
        rigid = np.asarray(rigid, dtype=float)
        load = self.feedback.shape_load
        e1 = np.column_stack([np.cos(rigid[:, 2]), np.sin(rigid[:, 2])])
        e2 = np.column_stack([-e1[:, 1], e1[:, 0]])
        points = rigid[:, None, :2] + load.p_local[None, :, None] * e1[:, None, :]          # (T, N, 2)
        normals = np.broadcast_to(e2[:, None, :], points.shape)
        if not self._feedforward:
            gap = substrate_gap(self.feedback.projector, points.reshape(-1, 2), normals.reshape(-1, 2))
            return self._embed(load.rest(gap.reshape(points.shape[:2]).T)).T
        s_bar, feet = self.feedback.projector.project(points.reshape(-1, 2))
        gap = np.sum((feet - points.reshape(-1, 2)) * normals.reshape(-1, 2), axis=-1)
        rhs = self._embed(load.rest(gap.reshape(points.shape[:2]).T))
        rhs[self.feedback.body.layout.psi] += load.feedforward(s_bar.reshape(points.shape[:2]).T)
        return rhs.T

    def frame_reaction(self, rigid: np.ndarray, q: np.ndarray) -> np.ndarray | None:
        """The springs' reaction ``(Q_d1, Q_d2, Q_theta)`` at the static deformation q, or None when it is off.

        Parameters
        ----------
        rigid : ndarray, shape (3,)
        q : ndarray, shape (m,)

        Returns
        -------
        ndarray, shape (3,) or None
        """
        if not self._reaction:
            return None
        load = self.feedback.shape_load
        b2, _ = load.line_load(np.concatenate([rigid[:3], q]), self.feedback.projector)
        return load.frame_reaction(rigid[2], b2)

    def deformation(self, rigid: np.ndarray) -> np.ndarray:
        """Static amplitudes q at the frame pose ``rigid = (d1, d2, theta)``.

        Parameters
        ----------
        rigid : ndarray, shape (3,)

        Returns
        -------
        ndarray, shape (m,)
        """
        return self.deformations(np.asarray(rigid, dtype=float)[None, :3])[0]

    def deformations(self, rigid: np.ndarray) -> np.ndarray:
        """:meth:`deformation` for many poses at once (one batched closest-point query).

        Parameters
        ----------
        rigid : ndarray, shape (T, 3)

        Returns
        -------
        ndarray, shape (T, m)
        """
        return lu_solve(self._factor, self.static_loads(rigid).T).T
