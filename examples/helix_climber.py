"""A pipe climber: the spatial floating beam follows a helix wound around a cylinder.

A plain Exudyn script. The body is the spatial floating Timoshenko beam (``add_spatial_float_beam``: an
``ObjectFFRFreducedOrder`` on a rotation-vector node, n modes per field of the axial, torsional and both
bending-shear fields) with the spatial controller (``add_spatial_path_following``): the head PD on position
and on orientation (the rotation error through the SO(3) logarithm) toward the target that moves along the
helix at constant speed, and distributed springs toward the closest points of the helix. The helix lies on a
cylinder of radius 3 about the z axis (pitch 4, two turns); its target frame keeps ``D2`` on the principal
normal (toward the cylinder's axis), so the body's section keeps facing the pipe. Starting a little off the
curve and rotated, the head converges to the moving target within a few time units (it then trails it by a
steady 0.02, as the planar controller does on a curve); the springs bend the body in both planes and twist it
toward the helix. The figure shows the body at several times from two views (in perspective and looking down the
cylinder's axis) and the head's tracking errors.

    python examples/helix_climber.py [--t-end 200] [--n-modes 2] [--out DIR]

Without ``--out`` nothing is written (the figure is only built).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import exudyn as exu  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import exu_floatbeam as fb  # noqa: E402
from exu_floatbeam.exudyn_model import add_spatial_float_beam, add_spatial_path_following, integrate  # noqa: E402
from exu_floatbeam.model.rotations import exp_so3, log_so3  # noqa: E402
from exu_floatbeam.model.spatial_beam import paper_spatial_beam  # noqa: E402
from exu_floatbeam.model.spatial_modes import spatial_modal_basis  # noqa: E402
from exu_floatbeam.substrate.space_curves import Helix  # noqa: E402

RADIUS, PITCH, TURNS, SPEED = 3.0, 4.0, 2.0, 0.05


def pipe_helix() -> Helix:
    """Two turns of the helix of radius 3 and pitch 4 about the z axis, D2 toward the axis.

    Returns
    -------
    Helix
    """
    rise = PITCH / (2.0 * math.pi)
    return Helix(radius=RADIUS, pitch=PITCH, turns=TURNS, twist_rate=rise / (RADIUS ** 2 + rise ** 2))


def build_and_run(t_end: float = 200.0, n_modes: int = 2, n_outputs: int = 101):
    """Build the climber in a new Exudyn system and integrate it.

    Parameters
    ----------
    t_end : float
        End time (nondimensional).
    n_modes : int
        Modes per field.
    n_outputs : int

    Returns
    -------
    t : ndarray, shape (n_outputs,)
    axes : ndarray, shape (n_outputs, 41, 3)
        The deformed axis (tail to head) at every output time.
    errors : ndarray, shape (n_outputs, 2)
        The head's distance from the target point and the angle between the head frame and the target frame.
    helix : Helix
    """
    helix = pipe_helix()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    beam = paper_spatial_beam()
    start = helix.frame(0.0)
    offset = exp_so3(np.array([0.1, -0.05, 0.08]))
    robot = add_spatial_float_beam(mbs, beam, spatial_modal_basis(beam, n_modes),
                                   position=start.position + start.rotation @ np.array([0.0, 0.05, -0.05]),
                                   rotation=start.rotation @ offset)
    add_spatial_path_following(mbs, robot, helix, fb.ControlGains(), speed=SPEED)
    mbs.Assemble()
    t = np.linspace(0.0, t_end, n_outputs)
    states = integrate(mbs, robot, t, tolerance=1e-8, max_step=0.05)
    body, n = robot.body, robot.body.n_coordinates
    x1 = np.linspace(0.0, 1.0, 41)
    axes = np.empty((len(t), len(x1), 3))
    errors = np.empty((len(t), 2))
    for k, state in enumerate(states):
        position, rotation, q = state[:3], exp_so3(state[3:6]), state[6:n]
        axes[k] = body.axis_points(position, rotation, q, x1)
        target = helix.frame(SPEED * t[k])
        errors[k] = (np.linalg.norm(axes[k, -1] - target.position),
                     np.linalg.norm(log_so3(target.rotation.T @ rotation)))
    return t, axes, errors, helix


def _cylinder(ax, height: float) -> None:
    """A wireframe of the pipe (radius RADIUS about the z axis) on a 3D axes."""
    phi = np.linspace(0.0, 2.0 * np.pi, 60)
    for z in np.linspace(-0.5, height + 0.5, 6):
        ax.plot(RADIUS * np.cos(phi), RADIUS * np.sin(phi), np.full_like(phi, z), color="0.85", lw=0.6)
    for a in np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False):
        ax.plot([RADIUS * np.cos(a)] * 2, [RADIUS * np.sin(a)] * 2, [-0.5, height + 0.5], color="0.85", lw=0.6)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--t-end", type=float, default=200.0)
    p.add_argument("--n-modes", type=int, default=2)
    p.add_argument("--out", type=Path, default=None, help="folder for helix_climber.png (default: write nothing)")
    args = p.parse_args(argv)
    t, axes, errors, helix = build_and_run(args.t_end, args.n_modes)
    s = np.linspace(0.0, min(helix.s_end, SPEED * t[-1] + 2.0), 400)
    curve = helix.position(s)
    fig = plt.figure(figsize=(12, 4.6))
    perspective = fig.add_subplot(1, 3, 1, projection="3d")
    top = fig.add_subplot(1, 3, 2)
    error_ax = fig.add_subplot(1, 3, 3)
    _cylinder(perspective, float(curve[:, 2].max()))
    phi = np.linspace(0.0, 2.0 * np.pi, 200)
    top.fill(RADIUS * np.cos(phi), RADIUS * np.sin(phi), color="0.92", label="pipe")
    for view in (perspective, top):
        view.plot(*curve.T[:3 if view is perspective else 2], "k--", lw=0.8, label="helix")
    picks = np.linspace(0, len(t) - 1, 6).astype(int)
    for colour, k in zip(plt.cm.viridis(np.linspace(0.0, 1.0, len(picks))), picks):
        perspective.plot(*axes[k].T, color=colour, lw=2.0)
        top.plot(axes[k][:, 0], axes[k][:, 1], color=colour, lw=2.0, label=f"t = {t[k]:.0f}")
        top.plot(*axes[k][-1, :2], "o", color=colour, ms=3)
    perspective.set(xlabel="x", ylabel="y", zlabel="z", title="Perspective")
    perspective.set_box_aspect((1.0, 1.0, max(0.3, np.ptp(curve[:, 2]) / (2 * RADIUS))))
    top.set(xlabel="x (body lengths)", ylabel="y (body lengths)", title="Down the pipe's axis (dot: head)")
    top.set_aspect("equal")
    top.legend(fontsize=7, loc="center")
    error_ax.semilogy(t[1:], errors[1:, 0], label="head position error")
    error_ax.semilogy(t[1:], errors[1:, 1], label="head rotation error (rad)")
    error_ax.set(xlabel="time (t_bar)", title="Tracking errors")
    error_ax.legend(fontsize=8)
    fig.tight_layout()
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.out / "helix_climber.png", dpi=120)
    plt.close(fig)
    return t, axes, errors


if __name__ == "__main__":
    main()
