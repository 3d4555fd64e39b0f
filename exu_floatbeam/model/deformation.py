"""How the deformation evolves: the deformation variants (``Scenario(deformation=...)``).

* :class:`Dynamic` (``"dynamic"``): the full projected eq. (9), the modal
  amplitudes with their inertia;
* :class:`QuasiStatic` (``"quasi_static"``, the paper's Sec. 5): the deformation
  rows lose every inertia term, the coupling to the rigid accelerations
  included, so ``q`` solves the static problem at the current rigid state
  (:class:`~exu_floatbeam.model.quasi_static.QuasiStaticDeformation`); the rigid
  rows keep ``M_rr(theta, q)`` and the centrifugal term at that deformation
  and drop every ``q_dot``, ``q_ddot`` term. This needs a head feedback that
  reads and loads only the frame, a shape feedback affine in q and a linear
  elastic law.
"""

from __future__ import annotations

from typing import ClassVar

from ..errors import ParameterError
from .variants import Variant


class Deformation(Variant):
    """A deformation variant.

    Attributes
    ----------
    inertia : bool
        The modal amplitudes carry inertia and are states of their own.
    """

    _registry: ClassVar[dict] = {}
    inertia: ClassVar[bool] = True

    def check(self, head, shape, elastic) -> None:
        """Raise a ParameterError if the variant cannot be combined with the others.

        Parameters
        ----------
        head : HeadFeedback
        shape : ShapeFeedback
        elastic : ElasticLaw
        """


class QuasiStatic(Deformation):
    """The paper's Sec. 5: the deformation is the static response at every instant."""

    name = "quasi_static"
    inertia = False

    def check(self, head, shape, elastic) -> None:
        """Refuse what the quasi-static rows cannot carry (see the module docstring).

        Parameters
        ----------
        head : HeadFeedback
        shape : ShapeFeedback
        elastic : ElasticLaw
        """
        problems = []
        if not head.quasi_static:
            problems.append(f"head_feedback={head.name!r} (the head must be measured and loaded at the frame)")
        if not shape.linear:
            problems.append(f"shape_feedback={shape.name!r} (the shape feedback must be affine in q and load "
                            f"the elastic rows only)")
        if not getattr(elastic, "linear", False):
            problems.append(f"elastic={elastic.name!r} (the static problem must be linear)")
        if problems:
            raise ParameterError(
                "deformation='quasi_static' is the paper's Sec. 5 model and supports only head_feedback='frame', "
                "shape_feedback='modal' and elastic='linear', got " + "; ".join(problems)
                + "; use deformation='dynamic' for the other variants")


class Dynamic(Deformation):
    """The full dynamics, eq. (9)."""

    name = "dynamic"
