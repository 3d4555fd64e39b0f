"""The load catalogue: every load on the discrete body, as generalized forces on ``zeta = (d1, d2, theta, q)``.

* :mod:`~exu_floatbeam.model.loads.feedback`: the path-following feedback (10a)-(10c), :class:`FeedbackLoads`;
* :mod:`~exu_floatbeam.model.loads.body_forces`: gravity, modal damping, anisotropic friction on a plane;
* :mod:`~exu_floatbeam.model.loads.muscle`: active muscle couples (a travelling wave) and section-rotation damping;
* :mod:`~exu_floatbeam.model.loads.contact` (with :mod:`~exu_floatbeam.model.loads.facets`): unilateral contact
  with the substrate and Coulomb friction;
* :mod:`~exu_floatbeam.model.loads.base`: :class:`BodyLoad`, the base of every load beyond the feedback
  (subclass it for your own).

How loads act on the body (station kinematics, generalized forces) is :mod:`exu_floatbeam.model.stations`;
which loads a Scenario asks for, :func:`exu_floatbeam.discretization.scenario_loads`; the engines apply them
(the standalone right-hand side, :func:`exu_floatbeam.exudyn_model.add_body_load`). The loads trust their
arguments: a Scenario, :func:`~exu_floatbeam.discretization.discrete_model` and the Exudyn builders check them.
"""

from .base import BodyLoad
from .body_forces import Gravity, ModalDamping, PlaneFriction, PlaneFrictionLaw
from .contact import Contact, SubstrateContact
from .feedback import FeedbackLoads
from .muscle import MuscleCouple, MuscleTorques, RotationDamping

__all__ = ["BodyLoad", "Gravity", "ModalDamping", "PlaneFriction", "PlaneFrictionLaw", "Contact", "SubstrateContact",
           "FeedbackLoads", "MuscleCouple", "MuscleTorques", "RotationDamping"]
