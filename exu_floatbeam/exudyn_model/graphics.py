"""What Exudyn's own viewer shows of the plug-in: the body's surface, the substrate and the head's target.

An Exudyn user who calls ``exu.StartRenderer()`` or ``mbs.SolutionViewer()`` sees

* the body (:func:`set_body_graphics`): a ground object whose graphics user function (:class:`BodyGraphics`)
  draws the strip between the rows X2 = -r and X2 = +r (r = sqrt(alpha2), where the body's mass points sit) as
  triangles through the body's cloud points at the coordinates being shown (also when a solution file is
  replayed: they follow the stored coordinates). The ``ObjectFFRFreducedOrder`` itself draws nothing: triangles
  on its mesh would need a mesh node per cloud point besides the nodes markers use, while the user function
  keeps the mesh to those and runs only when the viewer draws (``bench/bench_exudyn_mesh.py``: the extra nodes
  would cost about 1 % of a run);
* the substrate (:func:`add_substrate_graphics`): a polyline on a ground object, drawn once;
* the head's target (:func:`add_target_graphics`): a marker at eta(speed t) on a ground object whose graphics
  user function reads the time being shown.

They are on by default: ``add_float_beam(..., graphics=False)`` switches them off for that body (no surface,
its object hidden, and path following and contact add no ground graphics for it). Nothing here runs while solving;
the viewer asks for the graphics when it draws.
"""

from __future__ import annotations

import exudyn as exu
import exudyn.graphics as gfx
import exudyn.itemInterface as eii
import numpy as np

from ..substrate import Curve

BODY_COLOR = [0.2, 0.45, 0.8, 1.0]
SUBSTRATE_COLOR = [0.35, 0.35, 0.35, 1.0]
TARGET_COLOR = [0.85, 0.15, 0.1, 1.0]
SUBSTRATE_SAMPLES = 800       # points of the substrate's polyline
TARGET_RADIUS = 0.02          # of the target's marker, body lengths
_SHOWN = exu.ConfigurationType.Visualization


def body_triangles(n_stations: int) -> list[list[int]]:
    """Cloud-point triangles of the body's strip: two per station interval, counterclockwise seen from +z.

    The cloud (:class:`~exu_floatbeam.model.body.FloatingBody`): station j at X2 = -r is point j, at X2 = +r
    point N + j (N stations, tail first).

    Parameters
    ----------
    n_stations : int
        N (>= 2).

    Returns
    -------
    list of [int, int, int]
        2 (N - 1) triangles.
    """
    n = int(n_stations)
    triangles = []
    for j in range(n - 1):
        lower, lower_next, upper, upper_next = j, j + 1, n + j, n + j + 1
        triangles += [[lower, lower_next, upper_next], [lower, upper_next, upper]]
    return triangles


class BodyGraphics:
    """The graphics user function of the body's ground object: its surface at the coordinates being shown.

    Parameters
    ----------
    body : FloatingBody
    rigid_node, modal_node : int
        The body's ``NodeRigidBodyRxyz`` and ``NodeGenericODE2``.
    """

    def __init__(self, body, rigid_node: int, modal_node: int):
        self.body, self.rigid_node, self.modal_node = body, int(rigid_node), int(modal_node)
        self.triangles = body_triangles(len(body.stations))

    def points(self, mbs) -> np.ndarray:
        """The cloud points' global positions in the visualization configuration, shape (2 N, 3), z = 0.

        Parameters
        ----------
        mbs : exudyn.MainSystem

        Returns
        -------
        ndarray, shape (2 N, 3)
        """
        rigid = mbs.GetNodeOutput(self.rigid_node, exu.OutputVariableType.Coordinates, configuration=_SHOWN)
        modal = mbs.GetNodeOutput(self.modal_node, exu.OutputVariableType.Coordinates, configuration=_SHOWN)
        zeta = np.concatenate([np.asarray(rigid)[[0, 1, 5]], np.asarray(modal, dtype=float)])
        xy = self.body.point_positions(zeta)
        return np.column_stack([xy, np.zeros(len(xy))])

    def __call__(self, mbs, item_number: int) -> list:
        return [gfx.FromPointsAndTrigs(self.points(mbs), self.triangles, color=BODY_COLOR)]


def set_body_graphics(mbs, object_number: int, body, rigid_node: int, modal_node: int, show: bool = True) -> int | None:
    """Give the body its surface in the viewer (a ground object with :class:`BodyGraphics`), or hide it.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    object_number : int
        The body's ``ObjectFFRFreducedOrder`` (drawing nothing itself; its ``Vshow`` records ``show``).
    body : FloatingBody
    rigid_node, modal_node : int
    show : bool
        False: the body is not drawn (and :func:`shows_body` is False for it).

    Returns
    -------
    int or None
        The ground object drawing the surface, or None.
    """
    mbs.SetObjectParameter(object_number, "VtriangleMesh", [])
    mbs.SetObjectParameter(object_number, "VshowNodes", False)
    mbs.SetObjectParameter(object_number, "Vshow", bool(show))
    if not show:
        return None
    draw = BodyGraphics(body, rigid_node, modal_node)
    return mbs.AddObject(eii.ObjectGround(visualization=eii.VObjectGround(graphicsDataUserFunction=draw)))


def shows_body(mbs, object_number: int) -> bool:
    """True when the body's object is drawn (its graphics were not switched off).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    object_number : int

    Returns
    -------
    bool
    """
    return bool(mbs.GetObjectParameter(object_number, "Vshow"))


def substrate_points(substrate: Curve, samples: int = SUBSTRATE_SAMPLES) -> np.ndarray:
    """Points of the substrate's polyline for the viewer, z = 0.

    Parameters
    ----------
    substrate : Curve
    samples : int

    Returns
    -------
    ndarray, shape (samples, 3)
    """
    s = np.linspace(substrate.s_start, substrate.s_end, samples)
    return np.column_stack([substrate.position(s), np.zeros(samples)])


def add_substrate_graphics(mbs, substrate: Curve) -> int:
    """A ground object that draws ``substrate`` as a polyline.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    substrate : Curve

    Returns
    -------
    int
        The ``ObjectGround``.
    """
    lines = gfx.Lines(substrate_points(substrate).tolist(), color=SUBSTRATE_COLOR)
    return mbs.AddObject(eii.ObjectGround(visualization=eii.VObjectGround(graphicsData=[lines])))


class TargetGraphics:
    """The graphics user function of the head target's ground object: a marker at eta(speed t) at the time shown.

    It reads the curve only (never the feedback's state, which the solver may be updating meanwhile).

    Parameters
    ----------
    substrate : Curve
    speed : float
        ``s = speed * t``.
    """

    def __init__(self, substrate: Curve, speed: float):
        self.substrate, self.speed = substrate, float(speed)

    def position(self, t: float) -> np.ndarray:
        """The target point eta(speed t), shape (3,) with z = 0.

        Parameters
        ----------
        t : float

        Returns
        -------
        ndarray, shape (3,)
        """
        p = np.asarray(self.substrate.position(self.speed * t), dtype=float)
        return np.array([p[0], p[1], 0.0])

    def __call__(self, mbs, item_number: int) -> list:
        t = mbs.systemData.GetTime(exu.ConfigurationType.Visualization)
        return [gfx.Sphere(point=self.position(t).tolist(), radius=TARGET_RADIUS, color=TARGET_COLOR, nTiles=12)]


def add_target_graphics(mbs, substrate: Curve, speed: float) -> int:
    """A ground object that draws the head's moving target point eta(speed t).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    substrate : Curve
    speed : float

    Returns
    -------
    int
        The ``ObjectGround``.
    """
    draw = TargetGraphics(substrate, speed)
    return mbs.AddObject(eii.ObjectGround(visualization=eii.VObjectGround(graphicsDataUserFunction=draw)))


def add_path_graphics(mbs, object_number: int, substrate: Curve, speed: float) -> tuple[int, int] | None:
    """The substrate and the target of a body's path following, unless the body's graphics are off.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    object_number : int
        The body's ``ObjectFFRFreducedOrder``.
    substrate : Curve
    speed : float

    Returns
    -------
    (int, int) or None
        The two ground objects (substrate, target), or None.
    """
    if not shows_body(mbs, object_number):
        return None
    return add_substrate_graphics(mbs, substrate), add_target_graphics(mbs, substrate, speed)
