"""The discrete model, shared by both engines: the readable numpy physics; no solver, no Exudyn, no matplotlib.

It never sees a Scenario (:mod:`exu_floatbeam.discretization`, above the
scenario, turns one into these objects), so its constructors trust the checked
values they are given. Modules, bottom up:

* :mod:`~exu_floatbeam.model.variants`: the base of the variant objects (a name, equal to its string);
* :mod:`~exu_floatbeam.model.quadrature`: Gauss-Legendre and Gauss-Lobatto rules on [0, 1];
* :mod:`~exu_floatbeam.model.basis`: the basis protocol (:class:`~exu_floatbeam.model.basis.Basis`,
  :class:`~exu_floatbeam.model.basis.FieldLayout`) and the basis families a Scenario names;
* :mod:`~exu_floatbeam.model.modes`: the free-free Timoshenko modes (the paper's basis);
  :mod:`~exu_floatbeam.model.attachment`, :mod:`~exu_floatbeam.model.curvature`: the richer bases;
* :mod:`~exu_floatbeam.model.fe`: an independent finite-element beam (frequencies, matrices);
* :mod:`~exu_floatbeam.model.body`: the discrete floating body (point cloud, inertia, Kbar);
  :mod:`~exu_floatbeam.model.stations`: its stations' motion and how forces on them become generalized forces;
* :mod:`~exu_floatbeam.model.elastic`: the elastic-force protocol and the laws;
* :mod:`~exu_floatbeam.model.control`: the feedback laws (10a)-(10c) as pure functions;
* :mod:`~exu_floatbeam.model.head`, :mod:`~exu_floatbeam.model.shape`, :mod:`~exu_floatbeam.model.target`,
  :mod:`~exu_floatbeam.model.conform`, :mod:`~exu_floatbeam.model.deformation`: the head-feedback,
  shape-feedback, orientation-target, conforming and deformation variants;
* :mod:`~exu_floatbeam.model.loads`: the load catalogue (feedback, gravity, damping, friction, contact, and
  :class:`~exu_floatbeam.model.loads.BodyLoad` for a user's own);
* :mod:`~exu_floatbeam.model.quasi_static`: the paper's quasi-static deformation;
* :mod:`~exu_floatbeam.model.expansion`: local expansions of the shape feedback (the Exudyn engine's hold).

This ``__init__`` imports the modules that define the variant families, so that every family is complete
(each concrete variant registers its name with its family) whichever module a user imports first.
"""

from . import attachment, basis, curvature, deformation, elastic, head, modes, shape, target  # noqa: F401 (variants)
