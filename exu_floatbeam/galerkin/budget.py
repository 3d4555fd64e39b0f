"""The standalone solver's evaluation budget: right-hand sides allowed per output interval, and its error."""

from __future__ import annotations

from ..discretization import contact_step_hint
from ..errors import SolverError

EXPLICIT = ("DOP853", "RK45")


class Budget:
    """Counts right-hand sides while the integrator advances by one output step; raises when they run out.

    Parameters
    ----------
    model : GalerkinModel
    """

    def __init__(self, model):
        self.model = model
        self.limit = model.options.max_evaluations_per_interval
        self.step = model.scenario.output_step
        self.start(0.0)

    def start(self, t0: float) -> None:
        """Begin counting at ``t0``.

        Parameters
        ----------
        t0 : float
        """
        self.mark, self.since, self.t_max = t0 + self.step, 0, t0

    def count(self, t: float) -> None:
        """Count one right-hand side at ``t``; raise a SolverError once the budget of the interval is spent.

        Parameters
        ----------
        t : float
        """
        self.t_max = max(self.t_max, t)
        if self.t_max >= self.mark:
            self.mark, self.since = self.t_max + self.step, 0
        self.since += 1
        if self.since > self.limit:
            raise SolverError(self._message())

    def stopped(self, t: float) -> SolverError:
        """The error of a budget spent at ``t`` (for a loop that counts by itself).

        Parameters
        ----------
        t : float

        Returns
        -------
        SolverError
        """
        self.t_max = t
        return SolverError(self._message())

    def _message(self) -> str:
        m = self.model
        hint = (f"; the system is stiff for the explicit {m.integrator}: use an implicit integrator "
                f"(Scenario(integrator='Radau') or 'BDF'), or smaller gains" if m.integrator in EXPLICIT else
                "; the step size collapsed (tolerances too tight for the motion, or the motion diverges)")
        return (f"{m.integrator} took more than {self.limit} right-hand sides to advance by one output step "
                f"({self.step:g}) and was stopped at t = {self.t_max:.6g} (of {m.scenario.t_end:.6g}){hint}"
                f"{contact_step_hint(m.scenario)}; the budget is GalerkinOptions.max_evaluations_per_interval")

