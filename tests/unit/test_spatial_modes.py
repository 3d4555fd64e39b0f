"""The spatial beam's free-free frequencies (four families) against a 3D finite-element model, and the basis."""
import numpy as np
import pytest

from exu_floatbeam.errors import ParameterError
from exu_floatbeam.model.spatial_beam import SpatialBeamParameters, paper_spatial_beam
from exu_floatbeam.model.spatial_body import make_spatial_body
from exu_floatbeam.model.spatial_fe import spatial_fe_frequencies
from exu_floatbeam.model.spatial_modes import spatial_frequencies, spatial_modal_basis, torsional_frequencies
from exu_floatbeam.parameters import BeamParameters

FAMILIES = ("axial", "torsion", "bending_2", "bending_3")
# a section whose two bending planes and torsion all differ (non-degenerate: swapped quantities would show)
BEAM = SpatialBeamParameters.nondimensional(alpha1=3.12, alpha2=1.0 / 1200.0, alpha3=1.0 / 450.0,
                                            torsional_stiffness=0.0021)


@pytest.mark.parametrize("beam", (BEAM, paper_spatial_beam()), ids=("rectangle-like", "circle"))
def test_analytic_frequencies_equal_the_3d_finite_elements(beam):
    analytic, fe = spatial_frequencies(beam, 5), spatial_fe_frequencies(beam, 5)
    for family in FAMILIES:
        # extrapolated FE eigenvalues are accurate to ~1e-12 relative (tests/convergence for the planar check)
        assert np.allclose(getattr(fe, family), getattr(analytic, family), rtol=1e-9), family
    assert np.allclose(analytic.torsion, np.arange(1, 6) * np.pi * np.sqrt(beam.torsional_stiffness
                                                                          / beam.polar_inertia))
    assert not np.allclose(analytic.bending_2, analytic.bending_3) or beam.alpha2 == beam.alpha3


def test_the_discrete_body_vibrates_at_the_free_free_frequencies():
    """The Galerkin system's linearization at rest (the point cloud's M, Kbar) has the analytic frequencies:
    the fields, their kinetic normalization (the twist's 1/sqrt(alpha_p)) and the four-point section are right.
    (With separate w- and psi-amplitudes each plane's span holds n more combinations than its modes, as in the
    planar model: their frequencies are extra eigenvalues.)"""
    n = 3
    body = make_spatial_body(BEAM, n)
    mass = body.mass_matrix(np.eye(3), np.zeros(body.n_elastic))
    stiffness = np.zeros_like(mass)
    stiffness[6:, 6:] = body.stiffness
    import scipy.linalg
    values = np.sort(scipy.linalg.eigh(stiffness, mass, eigvals_only=True))
    assert np.allclose(values[:6], 0.0, atol=1e-9)                     # six rigid motions
    omega = np.sqrt(values[6:])
    expected = np.concatenate([getattr(spatial_frequencies(BEAM, n), f) for f in FAMILIES])
    matched = [np.argmin(np.abs(omega - f)) for f in expected]
    assert np.allclose(omega[matched], expected, rtol=1e-10)
    assert len(set(matched)) == len(expected) == 4 * n and len(omega) == 6 * n


def test_a_section_with_equal_planes_builds_one_planar_basis_twice():
    basis = spatial_modal_basis(paper_spatial_beam(), 2)
    assert basis.plane2 is basis.plane3
    other = spatial_modal_basis(BEAM, 2)
    assert other.plane2 is not other.plane3
    assert other.layout.counts == (2, 2, 2, 2, 2, 2) and other.layout.size == 12
    x = np.linspace(0, 1, 7)
    assert np.allclose(other.field("phi", x), other.field("u", x) / np.sqrt(BEAM.polar_inertia))
    assert not np.allclose(other.field("w2", x), other.field("w3", x))


def test_spatial_beam_parameters_check_and_round_trip():
    planar = BeamParameters(length=0.5, youngs_modulus=2e9, poisson_ratio=0.3, density=1200, area=2.5e-3,
                            second_moment=5.2e-7)
    circle = SpatialBeamParameters.circular(planar)
    assert circle.alpha3 == pytest.approx(circle.alpha2) and circle.torsion_constant == pytest.approx(1.04e-6)
    assert circle.torsional_stiffness == pytest.approx(2 * circle.alpha2 / planar.shear_correction)
    assert SpatialBeamParameters.from_dict(circle.to_dict()).to_dict() == circle.to_dict()
    with pytest.raises(ParameterError, match="second_moment_3"):
        SpatialBeamParameters(planar=planar, second_moment_3=-1.0)
    with pytest.raises(ParameterError, match="slenderness"):
        SpatialBeamParameters(planar=planar, second_moment_3=1.0)          # the second plane is no beam
    with pytest.raises(ParameterError, match="index must be 2 or 3"):
        circle.plane(1)
    assert torsional_frequencies(BEAM, 1)[0] == pytest.approx(np.pi * BEAM.torsion_frequency_scale)
