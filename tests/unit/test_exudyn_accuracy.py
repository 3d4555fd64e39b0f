"""Richardson extrapolation of the implicit solver's fixed-step runs (``exudyn_model.accuracy.richardson``) on runs
whose error is known: y(h) = 1 + C h^p (+ D h^4), the second order of generalized-alpha, the order 1.5 that the
plane friction's kinks leave, and an order too low to reach the accuracy within the halvings."""
import warnings

import numpy as np
import pytest

from exu_floatbeam.exudyn_model.accuracy import MAX_HALVINGS, START_STEP, fitted_step, richardson

OUTPUT_STEP = 0.25


def _runs(order: float, c: float, d: float = 0.0):
    """run(step) -> states (3 outputs, one coordinate and its rate) with the error c h^order + d h^4; the steps."""
    steps = []

    def run(step):
        steps.append(step)
        error = c * step ** order + d * step ** 4
        return np.array([[1.0 + k * error, -error] for k in (0.0, 0.5, 1.0)])
    return run, steps


def _true_error(result) -> float:
    return float(np.abs(result.states[:, 0] - 1.0).max())


@pytest.mark.parametrize("order, c, halvings", [(2.0, 1.0, 3), (1.5, 0.5, MAX_HALVINGS)])
def test_the_estimate_bounds_the_error_and_meets_the_accuracy_where_the_order_allows(order, c, halvings):
    run, steps = _runs(order, c, d=50.0)
    result = richardson(run, 1e-6, OUTPUT_STEP)
    assert result.met and result.estimate <= 1e-6
    assert _true_error(result) <= result.estimate
    assert len(steps) == halvings + 1 == len(result.steps)
    assert steps[0] == fitted_step(START_STEP, OUTPUT_STEP)
    assert all(abs(OUTPUT_STEP / h - round(OUTPUT_STEP / h)) < 1e-9 for h in steps)     # the outputs on every grid
    if order == 2.0:      # the h^2 term cancelled: the extrapolations converge at fourth order, seen in the ratio
        assert result.ratio is None or 8.0 <= result.ratio <= 32.0


def test_an_order_too_low_is_reported_not_hidden():
    run, steps = _runs(0.5, 0.1)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = richardson(run, 1e-6, OUTPUT_STEP)
    assert not result.met and result.estimate > 1e-6
    assert len(steps) == MAX_HALVINGS + 1
    assert any("above the accuracy asked" in str(w.message) for w in caught)
    assert result.details()["accuracy_met"] is False


def test_extrapolations_agreeing_by_chance_are_not_taken_for_convergence():
    """Errors that depend on the step grid's phase (an impact) -- non-asymptotic, with the last two extrapolations
    close by chance: the estimate stays one level behind, and says the accuracy was not met."""
    errors = {}

    def run(step):
        k = len(errors)
        errors[step] = [9.8e-4, -3.9e-4, 1.5e-4, 1.3e-5, 3.3e-5, -7.9e-6, 6.2e-7, 2.3e-6][k]
        return np.array([[1.0 + errors[step], 0.0], [1.0, 0.0]])
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        result = richardson(run, 1e-6, OUTPUT_STEP)
    assert not result.met
    assert result.estimate >= _true_error(result)
