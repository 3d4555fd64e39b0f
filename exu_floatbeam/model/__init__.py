"""The discrete model, shared by both engines; it imports no solver, no Exudyn and no matplotlib.

Modules, bottom up:

* :mod:`~exu_floatbeam.model.variants`: the base of the variant objects (a name, equal to its string);
* :mod:`~exu_floatbeam.model.basis`: the basis protocol (:class:`~exu_floatbeam.model.basis.Basis`,
  :class:`~exu_floatbeam.model.basis.FieldLayout`) and the basis families a Scenario names;
* :mod:`~exu_floatbeam.model.modes`: the free-free Timoshenko modes (the paper's basis);
* :mod:`~exu_floatbeam.model.fe`: an independent finite-element beam (frequencies, matrices);
* :mod:`~exu_floatbeam.model.body`: the discrete floating body (point cloud, inertia, Kbar);
* :mod:`~exu_floatbeam.model.elastic`: the elastic-force protocol and the linear law;
* :mod:`~exu_floatbeam.model.control`: the feedback laws (10a)-(10c) as pure functions;
* :mod:`~exu_floatbeam.model.head`, :mod:`~exu_floatbeam.model.shape`,
  :mod:`~exu_floatbeam.model.deformation`: the head-feedback, shape-feedback and deformation variants;
* :mod:`~exu_floatbeam.model.feedback`: the feedback loads on the body;
* :mod:`~exu_floatbeam.model.quasi_static`: the paper's quasi-static deformation;
* :mod:`~exu_floatbeam.model.system`: :func:`~exu_floatbeam.model.system.discrete_model`, a Scenario's objects.

This ``__init__`` imports none of them (the parameters import the variant modules, and the
other modules import the parameters).
"""
