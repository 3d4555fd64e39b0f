"""The attachment basis: the static responses to point loads, made rigid-free and orthonormal, added to the modes."""
import numpy as np
import pytest
import scipy.linalg as la

import exu_floatbeam as fb
from exu_floatbeam.model.attachment import _DEFLATION, Attachment, AttachmentBasis, _quadrature, point_load_fields
from exu_floatbeam.model.body import make_body

BEAM = fb.BeamParameters.nondimensional(alpha1=3.12, alpha2=1 / 600)   # non-degenerate numbers
X, WQ = np.polynomial.legendre.leggauss(200)
X, WQ = 0.5 * (X + 1.0), 0.5 * WQ


@pytest.mark.parametrize("point", [1.0, 0.35])
def test_the_raw_fields_are_the_inertia_relieved_statics_of_a_unit_load(point):
    """V' = -q, M' + V = -m with q, m the rigid-body inertia of the load; free at both ends."""
    a1, a2 = BEAM.alpha1, BEAM.alpha2
    axial, transverse = point_load_fields(BEAM, point)
    x = np.linspace(0.0, 1.0, 1001)
    normal = a1 * (axial[0].deriv()(x) + np.where(x > point, axial[1].deriv()(x - point), 0.0))
    np.testing.assert_allclose(normal, x - (x > point), atol=1e-12)          # N' = a = 1, jump -1 at X_a
    for (wl, wj, pl, pj), (force, moment) in zip(transverse, ((1.0, 0.0), (0.0, 1.0))):
        alpha = (moment + force * (point - 0.5)) / (1.0 / 12.0 + a2)

        def field(left, jump, x, d=0):
            return (left.deriv(d) if d else left)(x) + np.where(x > point, (jump.deriv(d) if d else jump)(x - point), 0)

        x = np.linspace(0.0, 1.0, 1001)
        shear = field(wl, wj, x, 1) - field(pl, pj, x)
        bending = a1 * a2 * field(pl, pj, x, 1)
        q = -(force + alpha * (x - 0.5))
        away = np.abs(x - point) > 1e-3
        np.testing.assert_allclose(np.gradient(shear, x)[away][2:-2], -q[away][2:-2], atol=1e-4)
        np.testing.assert_allclose(np.gradient(bending, x)[away][2:-2] + shear[away][2:-2],
                                   a2 * alpha, atol=1e-4)
        assert abs(shear[0]) < 1e-12 and abs(bending[0]) < 1e-12        # free tail
        if point == 1.0:
            assert shear[-1] == pytest.approx(force, abs=1e-12) and bending[-1] == pytest.approx(moment, abs=1e-12)
        else:
            assert abs(shear[-1]) < 1e-12 and abs(bending[-1]) < 1e-12   # free head; the load jumps at X_a


def test_layout_orthonormality_and_a_well_conditioned_body():
    basis = AttachmentBasis(BEAM, 3)
    assert (basis.layout.n_u, basis.layout.n_w, basis.layout.n_psi) == (4, 5, 6)   # + the uniform psi
    for field, weight in ((basis.u, 1.0), (basis.psi, BEAM.alpha2)):
        gram = weight * (field(X) * WQ[:, None]).T @ field(X)
        extra = gram[3:, 3:]
        np.testing.assert_allclose(extra, np.eye(len(extra)), atol=1e-10)
        np.testing.assert_allclose(gram[3:, :3], 0.0, atol=1e-10)
    body = make_body(BEAM, basis)
    assert np.linalg.cond(body.mass_matrix(0.4, np.zeros(body.n_elastic))) < 1e3
    two = make_body(BEAM, AttachmentBasis(BEAM, 2, points=(1.0, 0.5)))
    assert two.layout == fb.FieldLayout(4, 6, 7)


def test_the_basis_spans_the_exact_static_response_to_a_head_force():
    basis = AttachmentBasis(BEAM, 2)
    _, transverse = point_load_fields(BEAM, 1.0)
    wl, _, pl, _ = transverse[0]
    rigid = [np.concatenate([np.ones_like(X), 0 * X]), np.concatenate([X - 1.0, np.ones_like(X)])]
    columns = np.column_stack(rigid + [np.concatenate([c, 0 * X]) for c in basis.w(X).T]
                              + [np.concatenate([0 * X, c]) for c in basis.psi(X).T])
    target = np.concatenate([wl(X), pl(X)])
    residual = target - columns @ np.linalg.lstsq(columns, target, rcond=None)[0]
    assert np.linalg.norm(residual) < 1e-10 * np.linalg.norm(target)


@pytest.mark.parametrize("points", [(0.0, 1.0), (0.3, 0.7), (0.0, 0.5, 1.0)])
def test_several_load_points_keep_each_points_jump_and_the_body_well_conditioned(points):
    """The fields of several load points are combined with each point's kink at its own cut: the Gram-Schmidt
    then removes the rigid motions, so the body stays as well conditioned as with one point (it was 1.4e5 to 9e7
    when a combination put every jump at the first field's cut) and no field combination is nearly rigid."""
    basis = AttachmentBasis(BEAM, 2, points=points)
    body = make_body(BEAM, basis)
    assert np.linalg.cond(body.mass_matrix(0.4, np.zeros(body.n_elastic))) < 1e2
    mass = body.mass_matrix(0.0, np.zeros(body.n_elastic))
    stiffness = np.zeros_like(mass)
    stiffness[3:, 3:] = body.stiffness
    omega = np.sqrt(np.abs(la.eigh(stiffness, mass, eigvals_only=True)))
    exact = fb.bending_frequencies(BEAM, 1)[0]
    # the stations' mass integrals across an interior kink are second order: within 1e-6 (3.8e-7 measured)
    assert np.all(omega[:3] < 1e-6) and omega[3] == pytest.approx(exact, rel=1e-6)
    # Kbar and the exact-strain law integrate piecewise between the kinks: converged against a 4000-point rule
    np.testing.assert_allclose(body.stiffness, basis.reduced_stiffness(4000), atol=1e-7 * np.abs(body.stiffness).max())
    assert basis.kinks() == tuple(p for p in points if 0.0 < p < 1.0)
    xs, ws = _quadrature(points)
    rigid = [np.concatenate([np.ones_like(xs), 0 * xs]), np.concatenate([xs - 1.0, np.ones_like(xs)])]
    columns = np.column_stack(rigid + [np.concatenate([c, 0 * xs]) for c in basis.w(xs).T]
                              + [np.concatenate([0 * xs, c]) for c in basis.psi(xs).T])
    for point in points:
        for wl, wj, pl, pj in point_load_fields(BEAM, point)[1]:
            step = xs > point
            target = np.concatenate([wl(xs) + np.where(step, wj(xs - point), 0.0),
                                     pl(xs) + np.where(step, pj(xs - point), 0.0)])
            residual = target - columns @ np.linalg.lstsq(columns, target, rcond=None)[0]
            assert np.linalg.norm(residual) < 1e-9 * np.linalg.norm(target), point


def test_free_body_frequencies_keep_the_modes_and_bound_the_rest_from_above():
    fe = np.sort(np.concatenate([fb.fe_bending_frequencies(BEAM.alpha1, BEAM.alpha2, 8),
                                 fb.fe_axial_frequencies(BEAM.alpha1, 3)]))
    for n in (1, 2, 3, 4):
        body = make_body(BEAM, AttachmentBasis(BEAM, n))
        mass = body.mass_matrix(0.0, np.zeros(body.n_elastic))
        stiffness = np.zeros_like(mass)
        stiffness[3:, 3:] = body.stiffness
        ritz = np.sqrt(np.abs(la.eigh(stiffness, mass, eigvals_only=True)))[3:]
        modal = np.sort(np.concatenate([fb.bending_frequencies(BEAM, n), fb.axial_frequencies(BEAM, n)]))
        for w in modal:                                      # the free-free modes stay exact ...
            assert np.min(np.abs(ritz - w)) < 1e-9 * w
        k = min(len(ritz), len(fe))
        assert np.all(ritz[:k] >= fe[:k] * (1 - 1e-9))       # ... and Ritz values bound the FE beam's from above


def test_bad_attachment_points():
    with pytest.raises(fb.ParameterError, match=r"attachment points must lie in \[0, 1\].*got \[1.5\]"):
        Attachment(points=(1.5,))
    with pytest.raises(fb.ParameterError, match="must be distinct"):
        fb.Scenario(basis={"name": "attachment", "points": [1.0, 1.0]})
    with pytest.raises(fb.ParameterError, match="points must name at least one load point"):
        Attachment(points=())
    assert fb.Scenario(basis={"name": "attachment", "points": [0.5]}).basis == Attachment(points=(0.5,))


def test_exact_strain_forces_are_the_gradient_of_their_energy_and_linearize_to_kbar():
    from exu_floatbeam.model.elastic import ExactStrain
    body = make_body(BEAM, AttachmentBasis(BEAM, 3))
    strains = ExactStrain().bind(body)
    m = body.n_elastic
    q = 0.02 * np.random.default_rng(1).normal(size=m) / np.arange(1, m + 1)
    h = 1e-6
    gradient = np.array([(strains.energy(q + h * d) - strains.energy(q - h * d)) / (2 * h) for d in np.eye(m)])
    np.testing.assert_allclose(-strains.force(q), gradient, atol=1e-6 * np.abs(gradient).max())
    # the difference to -Kbar q is of second order: a hundredth of q, a ten-thousandth of the difference
    ratio = np.abs(strains.nonlinear_part(0.01 * q)).max() / np.abs(strains.nonlinear_part(q)).max()
    assert 0.5e-4 < ratio < 2e-4
    assert strains.energy(q) == pytest.approx(0.5 * q @ body.stiffness @ q, rel=0.05)


def test_krylov_family_defaults_layout_and_round_trip():
    from exu_floatbeam.model.attachment import Krylov
    family = Krylov()
    assert (family.order, family.axial_modes, family.free_end_axial, family.points) == (2, 2, True, (1.0,))
    basis = family.build(BEAM, 3)
    # u: 2n axial modes + the head's two Krylov axial fields + the tail's end slope; w, psi: n + 2 x 2 (+ psi = 1)
    assert basis.layout == fb.FieldLayout(6 + 3, 3 + 4, 3 + 4 + 1)
    assert fb.Scenario(basis="krylov").basis == family
    assert family.to_dict() == "krylov"
    changed = Krylov(order=3)
    assert changed.to_dict() == {"name": "krylov", "order": 3}
    assert fb.Scenario(basis=changed.to_dict()).basis == changed
    assert fb.Scenario(basis="krylov").to_dict()["basis"] == "krylov"


def test_krylov_spans_the_second_krylov_field_and_the_tails_axial_end_slope():
    from exu_floatbeam.model.attachment import Krylov, distributed_load_response
    from exu_floatbeam.model.modes import FreeFree
    basis = Krylov().build(BEAM, 2)
    _, transverse = point_load_fields(BEAM, 1.0)
    wl, _, pl, _ = transverse[0]
    # the second field: the static response to the inertia load of the first (q = w1, m = alpha2 psi1)
    _, w2, p2 = distributed_load_response(BEAM, wl, BEAM.alpha2 * pl, np.polynomial.Polynomial([0.0]))
    rigid = [np.concatenate([np.ones_like(X), 0 * X]), np.concatenate([X - 1.0, np.ones_like(X)])]
    columns = np.column_stack(rigid + [np.concatenate([c, 0 * X]) for c in basis.w(X).T]
                              + [np.concatenate([0 * X, c]) for c in basis.psi(X).T])
    target = np.concatenate([w2(X), p2(X)])
    residual = target - columns @ np.linalg.lstsq(columns, target, rcond=None)[0]
    assert np.linalg.norm(residual) < 1e-9 * np.linalg.norm(target)
    # every free-free axial mode has u' = 0 at both ends; the enriched basis reaches a tail strain
    assert np.abs(FreeFree().build(BEAM, 4).u(np.array([0.0]), 1)).max() < 1e-9
    tail_slope = basis.u(np.array([0.0]), 1)[0]
    assert np.abs(tail_slope).max() > 0.1
    plain = Attachment().build(BEAM, 2).u(np.array([0.0]), 1)[0]
    assert np.abs(plain).max() < 1e-9                       # the head's attachment alone has u'(0) = 0


def _cosines(fields: np.ndarray, g: np.ndarray) -> np.ndarray:
    """|int f g| / (|f| |g|) of each column f of ``fields`` (on the quadrature X, WQ) with the function ``g``."""
    return np.abs(WQ @ (fields * g[:, None])) / np.sqrt((WQ @ fields ** 2) * (WQ @ g ** 2))


@pytest.mark.parametrize("order", [1, 2, 3])
def test_deep_krylov_sequences_keep_the_mass_matrix_well_conditioned(order):
    """The extras' w are orthogonal to 1 and X1, their psi to 1 (then psi = 1 once): they cannot nearly span the
    rigid rotation (X1 - 1, 1) with separate amplitudes (condition 2.8e8 at order 3, n = 8 before)."""
    # To round-off, scaled to the construction: Gram-Schmidt (twice) leaves a field whose part outside the span so
    # far is a fraction rho of its raw size with cosines of about eps / rho to that span, and the construction keeps
    # fields down to rho = _DEFLATION (deep Krylov fields come close: rho = 1.5e-10 at order 3, n = 8). So the
    # cosines are bounded by 10 eps / _DEFLATION = 2.2e-5; measured: at most 1.7e-7 (order 3), 6e-14 (order 1). A
    # field left unorthogonalized against the rigid motions has cosines of 0.6 to 1.
    bound = 10.0 * np.finfo(float).eps / _DEFLATION
    one = np.ones_like(X)
    for n in (2, 8):
        basis = Attachment(order=order, axial_modes=2, free_end_axial=True).build(fb.paper_beam(), n)
        body = make_body(fb.paper_beam(), basis)
        assert np.linalg.cond(body.mass_matrix(0.3, np.zeros(body.n_elastic))) < 1e2
        extra_w = basis.w(X)[:, n:]
        assert _cosines(extra_w, one).max() < bound and _cosines(extra_w, X).max() < bound
        assert _cosines(basis.psi(X)[:, n:-1], one).max() < bound       # the last psi is the uniform field
