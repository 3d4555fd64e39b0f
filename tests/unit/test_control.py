"""The feedback laws (10a)-(10c) as pure functions, on cases with known answers."""
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.model.control import (
    head_force,
    head_torque,
    shape_load,
    spring_forces,
    substrate_gap,
    target_state,
    tracking_errors,
)

GAINS = fb.ControlGains(position_gain=2.0, velocity_gain=3.0, angle_gain=5.0, angular_velocity_gain=7.0,
                        shape_gain=11.0)


def test_target_moves_along_the_substrate_at_the_speed():
    line = fb.StraightLine((1.0, 2.0), (4.0, 6.0))        # unit tangent (0.6, 0.8), s is arclength
    target = target_state(line, 0.25, 8.0)
    assert target.s == 2.0
    np.testing.assert_allclose(target.position, [1.0 + 1.2, 2.0 + 1.6])
    np.testing.assert_allclose(target.velocity, [0.15, 0.2])
    assert target.angle == pytest.approx(np.arctan2(0.8, 0.6)) and target.angular_velocity == 0.0
    arc = fb.CircularArc((0.0, 0.0), 2.0, 0.0, 3.0)
    assert target_state(arc, 0.5, 1.0).angular_velocity == pytest.approx(0.5 / 2.0)   # speed x curvature


def test_head_force_and_torque_are_the_pd_laws():
    target = target_state(fb.StraightLine((0.0, 0.0), (10.0, 0.0)), 0.5, 2.0)   # at (1, 0), moving (0.5, 0)
    f = head_force(GAINS, target, position=(0.9, 0.1), velocity=(0.4, -0.1), gap=(0.0, 0.02), gap_rate=(0.01, 0.0))
    np.testing.assert_allclose(f, [2.0 * 0.1 + 3.0 * (0.1 - 0.01), 2.0 * (-0.1 - 0.02) + 3.0 * 0.1])
    assert head_torque(GAINS, target, angle=0.1, angular_velocity=0.2) == pytest.approx(5.0 * -0.1 + 7.0 * -0.2)


def test_gaps_and_shape_load_on_a_line():
    line = fb.StraightLine((-5.0, 1.0), (5.0, 1.0))
    points = np.array([[0.0, 0.7], [2.0, 1.3], [3.0, 1.0]])
    gap = substrate_gap(line, points, np.array([0.0, 1.0]))
    np.testing.assert_allclose(gap, [0.3, -0.3, 0.0], atol=1e-14)
    normals = np.array([[0.0, 1.0], [0.0, -1.0], [1.0, 0.0]])
    np.testing.assert_allclose(substrate_gap(line, points, normals), [0.3, 0.3, 0.0], atol=1e-14)
    np.testing.assert_allclose(shape_load(GAINS, gap, w=[0.1, 0.0, -0.2], gap_normal=0.05),
                               11.0 * (gap - 0.05 - np.array([0.1, 0.0, -0.2])))


def test_nodal_springs_pull_each_point_to_its_closest_substrate_point():
    arc = fb.CircularArc((0.0, 0.0), 1.0, 0.0, np.pi)
    points = np.array([[1.2, 0.0], [0.0, 0.5]])
    weights = np.array([0.25, 0.5])
    forces = spring_forces(GAINS, arc, points, weights)
    np.testing.assert_allclose(forces, [[11.0 * 0.25 * -0.2, 0.0], [0.0, 11.0 * 0.5 * 0.5]], atol=1e-12)


def test_tracking_errors_are_in_the_body_frame():
    line = fb.StraightLine((0.0, 0.0), (10.0, 0.0))
    theta = np.array([0.0, np.pi / 2])
    head = np.array([[0.5, -0.2], [1.0, 0.0]])
    e = tracking_errors(line, np.array([1.0, 2.0]), head, theta)
    np.testing.assert_allclose(e, [[0.5, 0.2, 0.0], [0.0, -1.0, -np.pi / 2]], atol=1e-14)
