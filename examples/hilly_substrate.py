"""A robot driven by its head over a hilly substrate under gravity, resting on it through contact.

A plain Exudyn script: the robot (``add_float_beam``) with the paper's head PD only (no shape feedback:
contact makes the body conform), gravity (``add_gravity``) and unilateral contact with friction
(``add_substrate_contact``: GeneralContact spheres on the stations, the substrate's facets as triangles).
The head's target runs along the hills at the contact distance R above them (the gap g = (0, -R)).
The figure shows the body at several times over the hills and the normal force per unit length along it.

    python examples/hilly_substrate.py [--t-end 30] [--out DIR]   # about 2 minutes

Without ``--out`` nothing is written (the figure is only built).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import exudyn as exu  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import exu_floatbeam as fb  # noqa: E402
from exu_floatbeam.exudyn_model import (  # noqa: E402
    add_float_beam,
    add_gravity,
    add_path_following,
    add_substrate_contact,
    integrate,
)

R = 0.05           # contact radius: the half-thickness of the paper's beam
SPEED = 0.1


def hills() -> fb.SplineCurve:
    x = np.linspace(0.0, 6.0, 25)
    return fb.SplineCurve(points=np.column_stack([x, 0.15 * np.sin(0.9 * x) ** 2]))


def build_and_run(t_end: float = 30.0, n_outputs: int = 7):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    beam = fb.paper_beam()
    basis = fb.modal_basis(beam, 4)
    path = hills()
    tangent = path.tangent(0.0)
    head = path.position(0.0) + R * np.array([-tangent[1], tangent[0]])
    robot = add_float_beam(mbs, beam, basis, position=head, angle=float(path.angle(0.0)), modal_damping=0.05)
    gains = fb.ControlGains(position_gain=2.0, velocity_gain=3.0, angle_gain=1.0, angular_velocity_gain=1.0,
                            shape_gain=0.0)
    add_path_following(mbs, robot, path, gains, speed=SPEED, gap=(0.0, -R))
    add_gravity(mbs, robot, 1.0)
    contact = add_substrate_contact(mbs, robot, path, stiffness=1e3, damping_ratio=0.5, friction=0.2,
                                    regularization_velocity=1e-2, radius=R, segment_length=0.02)
    mbs.Assemble()
    t = np.linspace(0.0, t_end, n_outputs)
    states = integrate(mbs, robot, t, tolerance=1e-8, max_step=0.01)
    nc = robot.body.n_coordinates
    axes = [robot.body.axis_points(s[:nc], np.linspace(0.0, 1.0, 41)) for s in states]
    forces = np.array([contact.law.state(s[:nc], s[nc:]).normal_force / robot.body.weights for s in states])
    return t, axes, forces, robot.body.stations, path


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--t-end", type=float, default=30.0, metavar="T",
                   help="simulated time, nondimensional (t_bar; default 30: the head runs 3 body lengths "
                        "over the hills)")
    p.add_argument("--out", type=Path, default=None, help="folder for hilly_substrate.png (default: write nothing)")
    args = p.parse_args(argv)
    t, axes, forces, stations, path = build_and_run(args.t_end)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 6.5))
    s = np.linspace(path.s_start, path.s_end, 400)
    curve = path.position(s)
    top.plot(curve[:, 0], curve[:, 1], color="0.4", lw=2, label="substrate")
    tangent = path.tangent(s)
    rest = curve + R * np.column_stack([-tangent[:, 1], tangent[:, 0]])
    top.plot(rest[:, 0], rest[:, 1], color="0.6", lw=1, ls="--", label="contact distance R (axis at rest)")
    colours = plt.cm.viridis(np.linspace(0.0, 1.0, len(t)))
    for k in range(len(t)):
        label = f"t = {t[k]:g}" if k % 2 == 0 else None
        top.plot(axes[k][:, 0], axes[k][:, 1], color=colours[k], lw=1.5, label=label)
        bottom.plot(stations, forces[k], color=colours[k], marker=".")
    top.set(xlabel="x (body lengths)", ylabel="y (body lengths)",
            title="Robot body over time on the hills (y exaggerated)")
    top.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))     # beside the panel, off the body
    bottom.set(xlabel="material coordinate X1 (tail 0, head 1)", ylabel="normal force per length (weight = 1)",
               title="Contact normal force along the body")
    fig.tight_layout()
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.out / "hilly_substrate.png", dpi=120)
    plt.close(fig)
    return t, axes, forces


if __name__ == "__main__":
    main()
