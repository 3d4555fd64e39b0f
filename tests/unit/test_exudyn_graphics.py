"""The robot in Exudyn's own viewer: the graphics data handed to Exudyn, and a solution file that replays it.

No display here: the tests read what the plug-in gave the items (the body's triangles through its mesh nodes,
the substrate's polyline, the graphics user functions of the body's surface and of the target) and check that a
solution file written by the scene, loaded back as Exudyn's SolutionViewer does, puts the surface's corners where
the package's body has its cloud points at the stored coordinates.
"""
import numpy as np
import pytest

import exu_floatbeam as fb

exu = pytest.importorskip("exudyn")
from exu_floatbeam.exudyn_model import add_float_beam, add_path_following  # noqa: E402
from exu_floatbeam.exudyn_model.graphics import (  # noqa: E402
    BodyGraphics,
    TargetGraphics,
    body_triangles,
    substrate_points,
)

OVT = exu.OutputVariableType
VIS = exu.ConfigurationType.Visualization


def _scene(graphics=True):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    beam = fb.paper_beam()
    path = fb.PaperPath()
    robot = add_float_beam(mbs, beam, fb.modal_basis(beam, 2), position=path.position(0.0) + [0.0, 0.05],
                           angle=float(path.angle(0.0)), graphics=graphics)        # off the path: it deforms
    following = add_path_following(mbs, robot, path, fb.ControlGains(), speed=0.03)
    return SC, mbs, robot, following, path


def _grounds(mbs):
    return [mbs.GetObject(i, addGraphicsData=True) for i in range(mbs.systemData.NumberOfObjects())
            if mbs.GetObject(i)["objectType"] == "Ground"]


def _drawers(mbs, kind):
    return [g["VgraphicsDataUserFunction"]["function"] for g in _grounds(mbs)
            if isinstance(g["VgraphicsDataUserFunction"], dict)
            and isinstance(g["VgraphicsDataUserFunction"]["function"], kind)]


def test_the_body_is_drawn_as_triangles_through_its_cloud_points():
    _, mbs, robot, _, _ = _scene()
    item = mbs.GetObject(robot.object)
    assert item["Vshow"] and len(item["VtriangleMesh"]) == 0      # the FFRF object draws nothing itself
    (draw,) = _drawers(mbs, BodyGraphics)
    n = len(robot.body.stations)
    triangles = np.asarray(draw.triangles)
    assert triangles.shape == (2 * (n - 1), 3)
    np.testing.assert_array_equal(triangles, body_triangles(n))
    assert triangles.min() == 0 and triangles.max() == 2 * n - 1        # the rows X2 = -r and +r, not the axis
    # in the reference configuration every triangle is counterclockwise seen from +z, with the area of its
    # share of the strip: together the strip between the rows, length 1 and width 2 r
    local = robot.body.local_positions
    a, b, c = (local[triangles[:, k]] for k in range(3))
    areas = 0.5 * ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    assert np.all(areas > 0.0)
    assert areas.sum() == pytest.approx(2.0 * robot.body.radius, rel=1e-12)
    mbs.Assemble()
    (graphics,) = draw(mbs, 0)                    # what the viewer gets: the points at the initial coordinates
    assert graphics["type"] == "TriangleList"
    zeta0 = robot.coordinates(mbs)[0]
    shown = np.asarray(graphics["points"], dtype=float).reshape(-1, 3)
    np.testing.assert_allclose(shown[:, :2], robot.body.point_positions(zeta0), atol=1e-12)


def test_the_substrate_and_the_moving_target_are_ground_graphics():
    _, mbs, robot, following, path = _scene()
    grounds = _grounds(mbs)
    lines = [g["VgraphicsData"][0] for g in grounds if g["VgraphicsData"]]
    assert len(lines) == 1 and lines[0]["type"] == "Lines"
    segments = np.asarray(lines[0]["points"], dtype=float).reshape(-1, 2, 3)   # Exudyn keeps them in float32
    expected = substrate_points(path)
    np.testing.assert_allclose(segments[:, 0], expected[:-1], atol=1e-5)
    np.testing.assert_allclose(segments[:, 1], expected[1:], atol=1e-5)
    np.testing.assert_allclose(expected[:, :2], path.position(np.linspace(path.s_start, path.s_end, len(expected))),
                               atol=1e-12)
    users = [g["VgraphicsDataUserFunction"]["function"] for g in grounds
             if isinstance(g["VgraphicsDataUserFunction"], dict)]
    assert sorted(type(u).__name__ for u in users) == ["BodyGraphics", "TargetGraphics"]
    (target,) = _drawers(mbs, TargetGraphics)
    for t in (0.0, 100.0, 400.0):
        np.testing.assert_allclose(target.position(t)[:2], path.position(0.03 * t), atol=1e-12)
    mbs.Assemble()
    sphere = target(mbs, 0)[0]                   # at the visualization time of an assembled system: t = 0
    assert sphere["type"] == "Spheres"
    np.testing.assert_allclose(np.asarray(sphere["points"])[0, :2], path.position(0.0), atol=1e-12)


def test_graphics_switched_off_hide_the_body_and_add_no_ground_graphics():
    _, mbs, robot, _, _ = _scene(graphics=False)
    assert not mbs.GetObject(robot.object)["Vshow"]
    assert not any(g["VgraphicsData"] or isinstance(g["VgraphicsDataUserFunction"], dict) for g in _grounds(mbs))
    assert _drawers(mbs, BodyGraphics) == []


def test_a_solution_file_of_the_scene_replays_the_bodys_surface(tmp_path):
    from exudyn.utilities import LoadSolutionFile

    _, mbs, robot, following, _ = _scene()
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.solution.file.write = True
    settings.solution.file.name = str(tmp_path / "solution.txt")
    settings.solution.file.writePeriod = 0.5
    settings.timeIntegration.endTime = 2.0
    settings.timeIntegration.numberOfSteps = 200
    settings.timeIntegration.verboseMode = 0
    mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.RK44)
    final = robot.coordinates(mbs)[0]
    data = LoadSolutionFile(str(tmp_path / "solution.txt"), verbose=False)
    row = data["data"][-1]
    assert row[0] == pytest.approx(2.0)
    n_ode2 = data["columnsExported"][0]                # the ODE2 coordinates come first
    mbs.systemData.SetODE2Coordinates(list(row[1:1 + n_ode2]), configuration=VIS)
    mbs.systemData.SetTime(float(row[0]), configurationType=VIS)
    rigid = np.asarray(mbs.GetNodeOutput(robot.rigid_node, OVT.Coordinates, configuration=VIS))
    modal = np.asarray(mbs.GetNodeOutput(robot.modal_node, OVT.Coordinates, configuration=VIS))
    zeta = np.concatenate([rigid[[0, 1, 5]], modal])
    np.testing.assert_allclose(zeta, final, atol=1e-12)          # the file holds the body's coordinates
    assert np.abs(zeta[3:]).max() > 1e-6                          # and they are deformed
    body, n = robot.body, len(robot.body.stations)
    (draw,) = _drawers(mbs, BodyGraphics)
    corners = np.asarray(draw(mbs, 0)[0]["points"], dtype=float).reshape(-1, 3)[:, :2]
    assert len(corners) == 2 * n
    np.testing.assert_allclose(corners, body.point_positions(zeta), atol=1e-12)    # the triangles' corners
    (target,) = _drawers(mbs, TargetGraphics)
    shown = np.asarray(target(mbs, 0)[0]["points"])[0, :2]        # the target at the replayed time, t = 2
    np.testing.assert_allclose(shown, fb.PaperPath().position(0.03 * 2.0), atol=1e-12)
