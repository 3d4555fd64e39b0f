"""The standalone solver's default tolerances, chosen by the accuracy each kind of run needs.

``Scenario(rtol=None, atol=None)`` (the default) asks the engine for its own choice; a number given is
honoured exactly. The standalone solver chooses by the integrator that runs and by the model's resolution
(docs/performance.md, "Tolerances chosen by accuracy", has the table and the command behind each figure):

* an **implicit** method on the dynamic deformation (the stiff section head, Radau IIA): ``rtol = 1e-3`` and
  ``atol = 1e-5 min(1, (4 / n)^2)``. Its steps are set by the accuracy of the elastic vibrations, not by the
  controller's pole, and the absolute tolerance on the modal velocities binds. On the peer benchmark's case the
  integration error is then about a tenth of the reduced model's own error against a converged
  geometrically exact beam (n = 2, 4: 2.6e-5, 2.7e-5 against 5.1e-4, 2.4e-4; the model error falls about like
  ``n^-2`` up to n = 8, hence the scaling; n = 8: 1e-5 against 6.0e-5);
* an **explicit** method on the dynamic deformation (DOP853 on the frame head, stability-bound at about ten
  steps per time unit for the paper's gains): ``rtol = 1e-6``, ``atol = 1e-8``: the paper's tracking errors
  (about 1e-4) stay within 1e-7 of a rtol 1e-12 run (n = 4: 5.2e-9);
* the **quasi-static** deformation (the paper's figures): ``rtol = 1e-8``, ``atol = 1e-10``, within 1.4e-10 of
  the tight run: its runs are cheap (the paper's, 4.6k right-hand sides) and the published summary's six
  significant digits stay those of a converged run (rtol 1e-6 would move its smallest peaks in the fourth).

:func:`resolved_tolerances` returns the pair a run uses and whether it is the default; the engine records the
pair in ``Solution.info.rtol`` / ``atol`` and the choice in ``info.details["tolerances"]``.
"""

from __future__ import annotations

IMPLICIT_DYNAMIC = (1e-3, 1e-5)     # rtol, atol at n <= 4
EXPLICIT_DYNAMIC = (1e-6, 1e-8)
QUASI_STATIC = (1e-8, 1e-10)
IMPLICIT_METHODS = ("Radau", "BDF", "LSODA")


def default_tolerances(scenario, integrator: str) -> tuple[float, float]:
    """The standalone solver's default ``(rtol, atol)`` for ``scenario`` run by ``integrator``.

    Parameters
    ----------
    scenario : Scenario
    integrator : str
        The method that runs (``"auto"`` resolved: :func:`~exu_floatbeam.galerkin.resolve_integrator`).

    Returns
    -------
    rtol, atol : float
    """
    if not scenario.deformation.inertia:
        return QUASI_STATIC
    if integrator in IMPLICIT_METHODS:
        rtol, atol = IMPLICIT_DYNAMIC
        return rtol, atol * min(1.0, (4.0 / scenario.n_modes) ** 2)
    return EXPLICIT_DYNAMIC


def resolved_tolerances(scenario, integrator: str) -> tuple[float, float, str]:
    """The ``(rtol, atol)`` a run uses: the scenario's where given, else :func:`default_tolerances`.

    Parameters
    ----------
    scenario : Scenario
    integrator : str

    Returns
    -------
    rtol, atol : float
    choice : {"given", "default", "default rtol", "default atol"}
        Which of the two came from the engine's default.
    """
    rtol, atol = default_tolerances(scenario, integrator)
    given_r, given_a = scenario.rtol is not None, scenario.atol is not None
    choice = {(True, True): "given", (False, False): "default", (False, True): "default rtol",
              (True, False): "default atol"}[(given_r, given_a)]
    return (scenario.rtol if given_r else rtol), (scenario.atol if given_a else atol), choice
