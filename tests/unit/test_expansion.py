"""The local expansions of the shape feedback (exu_floatbeam.model.expansion) against finite differences of the
exact feedback, and the osculating-circle springs against the nodal springs toward the substrate."""

import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.model.body import make_body
from exu_floatbeam.model.control import spring_forces
from exu_floatbeam.model.expansion import ModalRestExpansion, OsculatingCircles, axis_velocities
from exu_floatbeam.model.loads.feedback import FeedbackLoads
from exu_floatbeam.model.shape import NodalShape

SUBSTRATES = [fb.PaperPath(), fb.CircularArc((0.0, 0.0), 2.0, -2.0, 2.5), fb.StraightLine((0.0, 1.0), (6.0, -1.0))]


def _load(n, substrate, gap=(0.0, 0.0)):
    body = make_body(fb.paper_beam(), n)
    return FeedbackLoads(body, substrate, fb.ControlGains(), 0.03, gap=gap).shape_load, body


def _pose(substrate, s=1.2):
    head = substrate.position(s)
    return np.array([head[0] + 0.01, head[1] - 0.02, float(substrate.angle(s)) + 0.05])


@pytest.mark.parametrize("substrate", SUBSTRATES, ids=["paper", "arc", "line"])
def test_rest_expansion_is_the_exact_rest_force_with_its_derivatives(substrate):
    load, _ = _load(2, substrate, gap=(0.0, 0.03))
    expansion = ModalRestExpansion(load, substrate)
    pose, rate = _pose(substrate), np.array([0.03, -0.05, 0.02])
    exp = expansion.at(pose, rate)
    # the force is ModalShapeLoad.rest of the exact gaps (what the per-stage path applies at b = 0)
    e2 = np.array([-np.sin(pose[2]), np.cos(pose[2])])
    points = load.points(pose)
    _, feet = substrate.project(points)
    np.testing.assert_allclose(exp.force, load.rest((feet - points) @ e2), rtol=0.0, atol=1e-14)
    np.testing.assert_allclose(expansion.force(pose), exp.force, rtol=0.0, atol=1e-14)
    h = 1e-4   # central differences: truncation ~h^2 = 1e-8, round-off ~1e-16 / h relative
    fd = np.column_stack([(expansion.force(pose + h * e) - expansion.force(pose - h * e)) / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(exp.gradient, fd, rtol=0.0, atol=1e-7 * np.abs(fd).max())
    h = 1e-2   # along the pose moving linearly with `rate` (h |rate| ~ 6e-4): second difference, error O(h^2)
    fd2 = (expansion.force(pose + h * rate) - 2 * expansion.force(pose) + expansion.force(pose - h * rate)) / h ** 2
    np.testing.assert_allclose(exp.second, fd2, rtol=0.0, atol=1e-5 * np.abs(fd2).max() + 1e-12)
    # the prediction of a window is third order in its length
    errors = [np.abs(exp.predict(pose, pose + tau * rate, tau) - expansion.force(pose + tau * rate)).max()
              for tau in (0.4, 0.2, 0.1)]
    order = np.polyfit(np.log([0.4, 0.2, 0.1]), np.log(errors), 1)[0]
    assert 2.7 < order < 3.3 or max(errors) < 1e-13, (errors, order)


def test_rest_expansion_needs_the_modal_feedback():
    body = make_body(fb.paper_beam(), 1)
    nodal = FeedbackLoads(body, fb.PaperPath(), fb.ControlGains(), 0.03, shape_feedback=NodalShape()).shape_load
    with pytest.raises(fb.ParameterError, match="needs the modal shape feedback, got NodalShapeLoad"):
        ModalRestExpansion(nodal, fb.PaperPath())


@pytest.mark.parametrize("substrate", SUBSTRATES, ids=["paper", "arc", "line"])
def test_circle_springs_are_the_nodal_springs_to_third_order(substrate):
    _, body = _load(1, substrate)
    zeta = np.concatenate([_pose(substrate), [1e-3, 2e-3, -1e-3]])
    points = body.axis_points(zeta)
    circles = OsculatingCircles(substrate)
    fit = circles.at(points, np.zeros_like(points))
    stiffness = 10.0 * body.weights
    exact = spring_forces(fb.ControlGains(), substrate, points, body.weights)
    # at the points themselves the circle springs are the nodal springs (the feet are on both; round-off of
    # R - |x - c| with R = 1e5 on the straight parts: 1e-11)
    np.testing.assert_allclose(OsculatingCircles.spring_forces(stiffness, fit.centers, fit.radii, points), exact,
                               rtol=0.0, atol=1e-10)
    # moved by ds, they differ by O(kappa' ds^2 (ds + |gap|)) (not at all for the circle, the line's radius aside)
    tangent = substrate.tangent(fit.s)
    errors = []
    for ds in (0.08, 0.04, 0.02):
        moved = points + ds * tangent
        errors.append(np.abs(OsculatingCircles.spring_forces(stiffness, fit.centers, fit.radii, moved)
                             - spring_forces(fb.ControlGains(), substrate, moved, body.weights)).max())
    if isinstance(substrate, fb.PaperPath):
        order = np.polyfit(np.log([0.08, 0.04, 0.02]), np.log(errors), 1)[0]
        assert 1.9 < order < 3.3 and errors[0] < 1e-6, (errors, order)      # measured 2.2 (the gaps ~0.02)
    else:
        # the circle exactly; the line through a circle of radius 1e5: ds^2 / (2 R) at most
        assert max(errors) < 10.0 * 0.08 ** 2 / 2e5, errors


def test_circle_rates_and_axis_velocities():
    substrate = fb.PaperPath()
    _, body = _load(2, substrate)
    rng = np.random.default_rng(3)
    zeta = np.concatenate([_pose(substrate), 1e-3 * rng.standard_normal(6)])
    zeta_dot = np.concatenate([[0.03, -0.06, 0.01], 1e-2 * rng.standard_normal(6)])
    h = 1e-6
    fd = (body.axis_points(zeta + h * zeta_dot) - body.axis_points(zeta - h * zeta_dot)) / (2 * h)
    velocities = axis_velocities(body, zeta, zeta_dot)
    np.testing.assert_allclose(velocities, fd, rtol=0.0, atol=1e-8)
    circles = OsculatingCircles(substrate)
    points = body.axis_points(zeta)
    s_fd = (substrate.closest(points + h * velocities) - substrate.closest(points - h * velocities)) / (2 * h)
    np.testing.assert_allclose(circles.at(points, velocities).s_rate, s_fd, rtol=0.0, atol=1e-8)
    with pytest.raises(fb.ParameterError, match="radius_max must be finite and > 0, got 0.0"):
        OsculatingCircles(substrate, radius_max=0.0)


@pytest.mark.parametrize("substrate", SUBSTRATES, ids=["paper", "arc", "line"])
def test_closest_points_from_a_guess_are_the_global_ones(substrate):
    """One Newton step from a second-order guess: the global search's closest points (the paper's parabola and
    lines exactly, arcs to the third derivative times the step squared); near a curvature jump, the search."""
    load, _ = _load(1, substrate)
    breaks = np.array([*substrate.breakpoints, substrate.s_start, substrate.s_end])
    expansion = ModalRestExpansion(load, substrate, breaks)
    pose, rate = _pose(substrate), np.array([0.03, -0.05, 0.002])
    before = expansion.at(pose, rate)
    tau = 0.5
    moved = pose + tau * rate + 0.5 * tau * tau * np.array([1e-4, -2e-4, 1e-5])
    expansion.closest.calls, searches = 1, expansion.closest.searches     # not a periodic check
    fast = expansion.at(moved, rate, before.guess(tau))
    assert expansion.closest.searches == searches                        # the Newton step was taken
    exact = ModalRestExpansion(load, substrate).at(moved, rate)
    # one Newton step from a guess e0 off leaves ~e0^2 = 3e-11 in s (the gap is stationary in s: 1e-16); on the
    # arc the curve's third derivative enters: 5e-12 in the gradient, 4e-6 (relative) in the second derivative
    for name, tol in (("force", 1e-10), ("gradient", 1e-10), ("second", 1e-5), ("s", 1e-9)):
        np.testing.assert_allclose(getattr(fast, name), getattr(exact, name), rtol=0.0,
                                   atol=tol * max(np.abs(getattr(exact, name)).max(), 1.0), err_msg=name)
    near = expansion.closest
    assert not near._clear(np.array([breaks[0] + 0.5 * near.margin]))    # a guess this close: the global search
    with pytest.raises(fb.ParameterError, match="max_step must be < margin=0.001, got 0.01"):
        type(near)(substrate, breaks, max_step=0.01)


@pytest.mark.parametrize("substrate", SUBSTRATES, ids=["paper", "arc", "line"])
def test_the_compiled_rest_expansion_is_the_numpy_one(substrate):
    """kernels.shape_expansion (the Exudyn hold's refresh) against ModalRestExpansion.at with its full search, on
    the curve, near its kink and ends, and on the extensions beyond them."""
    from exu_floatbeam.kernels.curves import curve_spec
    from exu_floatbeam.kernels.shape_expansion import modal_rest_expansion

    load, _ = _load(2, substrate, gap=(0.0, 0.03))
    reference = ModalRestExpansion(load, substrate)
    spec = curve_spec(substrate)
    weighted = np.ascontiguousarray(reference.weighted)
    n_w, n = weighted.shape[1], len(load.p_local)
    for s in (-0.4, 0.3, 1.2, 0.5 * substrate.s_end, substrate.s_end - 0.3, substrate.s_end + 0.6):
        pose = _pose(substrate, s) if 0.0 <= s <= substrate.s_end else np.array([*substrate.position(
            min(max(s, 0.0), substrate.s_end)), float(substrate.angle(min(max(s, 0.0), substrate.s_end)))])
        if not 0.0 <= s <= substrate.s_end:       # on the extension: shift along the end tangent
            pose[:2] += (s - min(max(s, 0.0), substrate.s_end)) * np.array([np.cos(pose[2]), np.sin(pose[2])])
        rate = np.array([0.03, -0.05, 0.2])
        exact = reference.at(pose, rate)
        out = (np.zeros(n_w), np.zeros((n_w, 3)), np.zeros(n_w), np.zeros(n), np.zeros(n), np.zeros(n))
        assert modal_rest_expansion(spec.kind, spec.parameters, pose, rate, load.p_local, weighted, load.gap[1], *out)
        for got, want in zip(out, (exact.force, exact.gradient, exact.second, exact.s, exact.s_rate, exact.s_accel)):
            np.testing.assert_allclose(got, want, rtol=0.0, atol=1e-12 * max(1.0, np.abs(want).max()), err_msg=str(s))
