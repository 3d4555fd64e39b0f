"""The standalone engine's own choices: default tolerances by accuracy (Scenario(rtol=None, atol=None)), the
cache of built bodies, the quadrature sizes, and the warm-up of the kernels."""
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.discretization import build_body, clear_caches, discrete_model
from exu_floatbeam.galerkin import GalerkinModel
from exu_floatbeam.galerkin.tolerances import default_tolerances, resolved_tolerances
from exu_floatbeam.model.basis import BasisFamily
from exu_floatbeam.model.elastic import strain_points
from exu_floatbeam.model.modes import modal_basis

SECTION = dict(deformation="dynamic", head_feedback="section", shape_feedback="nodal")


@pytest.mark.parametrize("kw,method,expected", [
    (dict(SECTION, n_modes=2), "Radau", (1e-3, 1e-5)),
    (dict(SECTION, n_modes=4), "Radau", (1e-3, 1e-5)),
    (dict(SECTION, n_modes=8), "Radau", (1e-3, 2.5e-6)),
    (dict(deformation="dynamic", n_modes=4), "DOP853", (1e-6, 1e-8)),
    (dict(n_modes=1), "Radau", (1e-8, 1e-10)),                   # quasi-static: the paper's figures
])
def test_the_default_tolerances_follow_the_integrator_and_n(kw, method, expected):
    sc = fb.paper_scenario(t_end=1.0, **kw)
    assert (sc.rtol, sc.atol) == (None, None)
    model = GalerkinModel(sc)
    assert model.integrator == method
    assert default_tolerances(sc, method) == pytest.approx(expected, rel=1e-12)
    sol = fb.simulate(sc)
    assert (sol.info.rtol, sol.info.atol) == pytest.approx(expected, rel=1e-12)
    assert sol.info.details["tolerances"] == "default"


def test_given_tolerances_are_honoured_exactly_and_each_alone():
    sc = fb.paper_scenario(t_end=1.0, rtol=1e-9, atol=1e-11, **SECTION)
    sol = fb.simulate(sc)
    assert (sol.info.rtol, sol.info.atol, sol.info.details["tolerances"]) == (1e-9, 1e-11, "given")
    only = fb.paper_scenario(t_end=1.0, atol=3e-7, **SECTION)
    assert resolved_tolerances(only, "Radau") == (1e-3, 3e-7, "default rtol")
    assert resolved_tolerances(fb.paper_scenario(rtol=1e-5), "Radau") == (1e-5, 1e-10, "default atol")


def test_tight_tolerances_cost_more_and_agree_with_the_default_within_its_accuracy():
    base = dict(SECTION, n_modes=2, t_end=10.0, initial_head_offset=(0.0, 0.02), initial_angle_offset=0.03)
    default = fb.simulate(fb.paper_scenario(**base))
    tight = fb.simulate(fb.paper_scenario(rtol=1e-9, atol=1e-11, **base))
    assert tight.info.details["n_rhs"] > 3 * default.info.details["n_rhs"]
    # the default's integration error is a fraction of the model's own (2.4e-4 at n = 4 against the exact beam)
    difference = max(np.abs(default.head_section - tight.head_section).max(),
                     np.abs(default.head - tight.head).max())
    assert 1e-9 < difference < 1e-4


@pytest.mark.parametrize("value", [0.0, -1e-6, float("nan"), float("inf"), "1e-6", True])
@pytest.mark.parametrize("name", ["rtol", "atol"])
def test_bad_tolerances_are_named(name, value):
    with pytest.raises(fb.ParameterError, match=rf"{name} must be None \(the engine's default\) or a finite "
                                                rf"number > 0, got {value!r}"):
        fb.paper_scenario(**{name: value})


def test_default_tolerances_survive_a_file():
    sc = fb.paper_scenario(t_end=1.0)
    assert fb.Scenario.from_dict(sc.to_dict()) == sc
    again = fb.Scenario.from_dict({**sc.to_dict(), "rtol": 1e-7})
    assert (again.rtol, again.atol) == (1e-7, None)


def test_a_built_body_is_reused_and_read_only():
    sc = fb.paper_scenario(basis="krylov", n_modes=2, elastic="exact_strain", deformation="dynamic", t_end=1.0)
    body = build_body(sc)
    assert build_body(sc.replace(t_end=5.0, speed=0.02)) is body           # the body does not depend on these
    assert build_body(sc.replace(n_modes=3)) is not body
    assert build_body(sc.replace(n_stations=30)) is not body
    with pytest.raises(ValueError, match="read-only"):
        body.modal_mass[0, 0] = 1.0
    first, second = discrete_model(sc), discrete_model(sc)
    assert first.body is second.body and first.elastic is second.elastic
    sol = fb.simulate(sc)
    assert sol.body is body                                                 # the Solution does not rebuild it
    clear_caches()
    rebuilt = build_body(sc)
    assert rebuilt is not body
    np.testing.assert_array_equal(rebuilt.modal_mass, body.modal_mass)


class _Family(BasisFamily):
    name = "family_defaults_test"
    listed = False

    def build(self, beam, n_modes):
        return modal_basis(beam, n_modes)


def test_a_users_basis_is_built_anew():
    """The package cannot know that a user's family or Basis object stays unchanged: no cache."""
    for basis in (_Family(), modal_basis(fb.paper_beam(), 1)):
        sc = fb.paper_scenario(basis=basis)
        assert build_body(sc) is not build_body(sc)


def test_the_quadrature_sizes():
    assert strain_points(4) == 32
    beam = fb.paper_beam()
    assert BasisFamily.resolve("basis", "krylov").build(beam, 4).default_station_count() == 28
    assert BasisFamily.resolve("basis", "attachment").build(beam, 4).default_station_count() == 24
    # an interior load point puts a kink into the fields: more stations (second-order sums across it)
    inner = BasisFamily.resolve("basis", {"name": "attachment", "points": (0.5, 1.0)}).build(beam, 2)
    assert inner.default_station_count() == 10 + 6 * (2 + 2)


def test_warm_up_compiles_once_and_says_so_only_when_compiling():
    from exu_floatbeam.galerkin.warm_up import kernels_cached, warm_up

    lines = []
    warm_up([fb.paper_scenario(t_end=1.0)], announce=lines.append)
    assert kernels_cached("Radau") is True                 # the disk cache holds the loop now
    warm_up([fb.paper_scenario(t_end=1.0)], announce=lines.append)
    assert all("compiling kernels (once)" in line or "compiled the kernels" in line for line in lines)
    assert len(lines) in (0, 2)                            # 2 only when this process compiled them
    with pytest.raises(TypeError, match="scenarios must hold Scenario objects"):
        warm_up(["paper"])
