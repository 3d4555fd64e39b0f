"""The k-segment FFRF chain of validation/segments_trial.py: a segment's units, the joints, the k = 1 case."""
import exudyn as exu
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.exudyn_model import add_floating_body
from exu_floatbeam.model.body import make_body
from exu_floatbeam.model.elastic import LinearElasticity
from validation import segments_trial as st
from validation.fine_beam_comparison import POINTS, scenario


def _omega(mbs) -> np.ndarray:
    values, _ = mbs.ComputeODE2Eigenvalues()
    return np.sqrt(np.abs(np.asarray(values)))


def _closest(omega, targets) -> np.ndarray:
    return np.array([np.min(np.abs(omega / t - 1.0)) for t in targets])


@pytest.mark.parametrize("k", [2, 3])
def test_a_scaled_segment_has_the_short_beams_frequencies(k):
    """A free segment of length 1/k in the whole beam's units: axial k j pi sqrt(alpha1), bending k omega_s."""
    beam = fb.paper_beam()
    short = st.segment_beam(beam, k)
    assert short.alpha1 == pytest.approx(beam.alpha1, rel=1e-15)
    assert short.alpha2 == pytest.approx(k ** 2 * beam.alpha2, rel=1e-12)
    basis = fb.modal_basis(short, 3)
    own = make_body(short, basis)
    body = st.scaled_body(own, k)
    # the scaled invariants are the point cloud's: kinetic energy from M(theta, q) and from the points
    rng = np.random.default_rng(1)
    zeta, zeta_dot = rng.normal(size=(2, body.n_coordinates)) * 0.1
    points = 0.5 * body.point_mass @ np.sum(body.point_velocities(zeta, zeta_dot) ** 2, axis=1)
    assert body.kinetic_energy(zeta, zeta_dot) == pytest.approx(points, rel=1e-12)
    assert body.mass == pytest.approx(1.0 / k, rel=1e-14)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    add_floating_body(mbs, body, st.ScaledElasticForce(LinearElasticity().bind(own), 1.0 / k))
    mbs.Assemble()
    axial = k * np.pi * np.sqrt(beam.alpha1) * np.arange(1, 4)      # c j pi / L with L = 1/k
    assert _closest(_omega(mbs), axial).max() < 1e-9
    assert _closest(_omega(mbs), k * np.asarray(basis.bending_frequencies)).max() < 1e-9


def test_two_segment_chain_converges_to_the_whole_beams_frequencies():
    """The joints make two free segments one free beam: its three lowest bending frequencies."""
    beam = fb.paper_beam()
    whole = fb.bending_frequencies(beam, 3)
    errors = {}
    for basis, n in (("free_free", 1), ("free_free", 2), ("free_free", 4), (st.JOINTS, 1)):
        sc = exu.SystemContainer()
        mbs = sc.AddSystem()
        st.add_chain(mbs, beam, 2, basis, n)
        mbs.Assemble()
        errors[basis, n] = _closest(_omega(mbs), whole)
    # free-free segments: zero bending moment at the joint in every mode, so the lowest frequency (the largest
    # moment at mid-length) converges slowly (measured 0.40, 0.21, 0.10)
    first = [errors["free_free", n][0] for n in (1, 2, 4)]
    assert first[0] > first[1] > first[2] and first[2] < 0.12
    # with the joints' attachment fields (measured 4.6e-7, 8.7e-6, 3.7e-4)
    assert errors[st.JOINTS, 1][:2].max() < 1e-4 and errors[st.JOINTS, 1][2] < 1e-3


@pytest.mark.parametrize("basis, elastic", [("free_free", "linear"), ("krylov", "exact_strain")])
def test_one_segment_is_the_package_body(basis, elastic):
    sc = scenario(0.02, 0.03, n_modes=1, t_end=1.0)
    single = st.simulate_chain(sc, 1, basis, 1, elastic)
    sol = fb.simulate(sc.replace(basis=basis, elastic=elastic), "exudyn", implicit_step=st.IMPLICIT_STEP)
    package = np.array([sol.centerline(t, POINTS) for t in sol.t])
    np.testing.assert_allclose(single["points"], package, rtol=0.0, atol=1e-12)


def test_joints_stay_closed_and_the_chain_follows_the_single_body():
    sc = scenario(0.02, 0.03, n_modes=2, t_end=1.0)
    single = st.simulate_chain(sc, 1, "free_free", 2, "linear")
    chain = st.simulate_chain(sc, 3, "free_free", 2, "linear")
    assert chain["coordinates"] == 27 and chain["dof"] == 21
    position_gap, angle_gap = chain["joint_gap"]
    assert position_gap < 1e-10 and angle_gap < 1e-10
    # the same start and loads: the chain's points stay near the single body's (within the deformation)
    assert np.abs(chain["points"] - single["points"]).max() < 5e-3
