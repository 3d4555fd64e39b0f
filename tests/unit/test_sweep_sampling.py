"""Samples of parameter ranges (scipy.stats.qmc): strata, balance, seeds, extension, log ranges, bad input."""
import math
import warnings

import numpy as np
import pytest
from scipy.stats import qmc

import exu_floatbeam as fb
from exu_floatbeam import ParameterError
from exu_floatbeam.sweeps import halton, latin_hypercube, sobol

RANGES = {"gains.position_gain": (0.5, 4.0), "gains.velocity_gain": (0.1, 10.0, "log")}
SAMPLERS = (latin_hypercube, sobol, halton)


def unit(points):
    """The points mapped back to the unit square (linear range and log range)."""
    kp = np.array([p["gains.position_gain"] for p in points])
    kv = np.array([p["gains.velocity_gain"] for p in points])
    return np.column_stack([(kp - 0.5) / 3.5, np.log(kv / 0.1) / np.log(100.0)])


def test_the_samplers_are_exported_at_the_top():
    assert fb.latin_hypercube is latin_hypercube and fb.sobol is sobol and fb.halton is halton


@pytest.mark.parametrize("sampler", SAMPLERS)
def test_same_seed_same_points_other_seed_other_points_inside_the_ranges(sampler):
    pts = sampler(16, 3, **RANGES)
    assert len(pts) == 16 and pts == sampler(16, 3, **RANGES) and pts != sampler(16, 4, **RANGES)
    u = unit(pts)
    assert np.all((0.0 <= u) & (u <= 1.0))
    assert all(type(v) is float for p in pts for v in p.values())


def test_latin_hypercube_puts_one_point_in_each_stratum_of_each_range():
    n = 17
    u = unit(latin_hypercube(n, 3, **RANGES))
    for j in range(2):
        assert sorted(np.floor(u[:, j] * n).astype(int)) == list(range(n))


def test_sobol_points_of_a_power_of_two_fill_every_dyadic_cell_once():
    # a (0, m, 2)-net in base 2: every box of area 1/n with dyadic sides holds exactly one of n = 2^m points
    n = 32
    u = unit(sobol(n, 5, **RANGES))
    for k in range(6):
        cells = np.floor(u[:, 0] * 2 ** k).astype(int) * 2 ** (5 - k) + np.floor(u[:, 1] * 2 ** (5 - k)).astype(int)
        assert sorted(cells) == list(range(n)), k


@pytest.mark.parametrize("sampler", (sobol, halton))
def test_low_discrepancy_samples_cover_the_square_more_evenly_than_random_points(sampler):
    n = 64
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u = unit(sampler(n, 2, **RANGES))
    random = np.random.default_rng(2).random((n, 2))
    assert qmc.discrepancy(u) < 0.5 * qmc.discrepancy(random)


@pytest.mark.parametrize("sampler", (sobol, halton))
def test_a_longer_sequence_of_the_same_seed_begins_with_the_shorter_one(sampler):
    short, long = sampler(8, 7, **RANGES), sampler(16, 7, **RANGES)
    assert long[:8] == short


def test_sobol_warns_when_n_is_not_a_power_of_two():
    with pytest.warns(UserWarning, match=r"sobol: n = 12 is not a power of two.*take n = 8 or 16"):
        pts = sobol(12, 1, **RANGES)
    assert pts == sobol(16, 1, **RANGES)[:12]
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # neither ours nor scipy's warning for a power of two
        sobol(16, 1, **RANGES)
        sobol(1, 1, **RANGES)


def test_a_log_range_is_uniform_in_the_logarithm():
    pts = latin_hypercube(400, 1, **{"gains.shape_gain": (1.0, 1e4, "log")})
    logs = np.log10([p["gains.shape_gain"] for p in pts])
    assert np.histogram(logs, bins=4, range=(0.0, 4.0))[0].tolist() == [100, 100, 100, 100]
    assert math.isclose(min(logs), 0.0, abs_tol=0.01) and math.isclose(max(logs), 4.0, abs_tol=0.01)


@pytest.mark.parametrize("sampler", SAMPLERS)
@pytest.mark.parametrize("args, ranges, match", [
    ((0, 1), {"speed": (0.01, 0.02)}, "n must be an integer >= 1, got 0"),
    ((2.5, 1), {"speed": (0.01, 0.02)}, "n must be an integer >= 1, got 2.5"),
    ((4, 1.5), {"speed": (0.01, 0.02)}, "seed must be an integer >= 0 .*got 1.5"),
    ((4, None), {"speed": (0.01, 0.02)}, "seed must be an integer >= 0 .*got None"),
    ((4, -1), {"speed": (0.01, 0.02)}, "seed must be an integer >= 0 .*got -1"),
    ((4, 1), {}, "needs at least one range"),
    ((4, 1), {"speed": (0.02, 0.01)}, r"range 'speed': low must be < high, got \(0.02, 0.01\)"),
    ((4, 1), {"speed": (0.0, 0.01, "log")}, "'log' range needs low > 0, got 0.0"),
    ((4, 1), {"speed": (0.01, 0.02, "exp")}, "scale must be 'linear' or 'log', got 'exp'"),
    ((4, 1), {"speed": (0.01, float("nan"))}, "high must be a finite real number, got nan"),
    ((4, 1), {"speed": ("a", 0.02)}, "low must be a finite real number, got 'a'"),
    ((4, 1), {"speed": 0.01}, r"must be \(low, high\) or \(low, high, 'log'\), got 0.01"),
    ((4, 1), {"gains..shape_gain": (1.0, 2.0)}, "dotted field name"),
])
def test_bad_input_names_the_argument_and_the_value(sampler, args, ranges, match):
    with pytest.raises(ParameterError, match=match):
        sampler(*args, **ranges)
