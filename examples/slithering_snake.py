"""A slithering snake: anisotropic friction on a plane and a travelling wave of curvature on the w-amplitudes.

A plain Exudyn script. The body lies on the ground (its plane of motion), pressed by gravity g into it;
``add_plane_friction`` gives each station the friction of Hu et al. (PNAS 2009): forward 0.1, backward 0.2,
lateral 0.6. The "muscles" are a travelling wave of the rest curvature,

    kappa(X1, t) = A sin(2 pi X1 / lambda + omega t)      (the wave runs from the head to the tail),

whose rest shape (psi_d' = kappa, w_d' = psi_d) is fitted on the free-free fields once (q_d = A (q_s cos
omega t + q_c sin omega t)); the load K q_d(t) on the elastic coordinates (a BodyLoad added through the load
seam, ``add_body_load``) makes that shape the unstressed one. Lateral friction above the axial one turns the
undulation into forward motion (toward the head). The figure shows the body over time, seen from above,
and the forward travel of its centre of mass.

    python examples/slithering_snake.py [--t-end 60] [--out DIR]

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
from exu_floatbeam.exudyn_model import add_body_load, add_float_beam, add_plane_friction, integrate  # noqa: E402
from exu_floatbeam.model.loads import BodyLoad  # noqa: E402

AMPLITUDE, WAVELENGTH, OMEGA, GRAVITY = 4.0, 1.0, 0.5, 0.2


class CurvatureWave(BodyLoad):
    """The rest curvature kappa(X1, t) (module docstring) as the load K q_d(t) on the elastic coordinates.

    Parameters
    ----------
    body : FloatingBody
    amplitude, wavelength, omega : float
    """

    name = "curvature wave"

    def __init__(self, body, amplitude: float, wavelength: float, omega: float):
        self.body, self.omega = body, omega
        x = np.linspace(0.0, 1.0, 401)
        lay, basis = body.layout, body.basis
        shapes = []
        for phase in (np.sin, np.cos):                       # kappa = sin(k x) cos(wt) + cos(k x) sin(wt)
            kappa = amplitude * phase(2.0 * np.pi * x / wavelength)
            psi = np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * np.diff(x))])
            w = np.concatenate([[0.0], np.cumsum(0.5 * (psi[1:] + psi[:-1]) * np.diff(x))])
            q = np.zeros(lay.size)
            # least squares on the fields plus the rigid motions (whose parts are dropped)
            fw = np.column_stack([np.ones_like(x), x - 1.0, basis.w(x)])
            q[lay.w] = np.linalg.lstsq(fw, w, rcond=None)[0][2:]
            fp = np.column_stack([np.ones_like(x), basis.psi(x)])
            q[lay.psi] = np.linalg.lstsq(fp, psi, rcond=None)[0][1:]
            shapes.append(body.stiffness @ q)
        self.force_sin, self.force_cos = shapes

    def generalized_force(self, t, zeta, zeta_dot):
        out = np.zeros(self.body.n_coordinates)
        out[3:] = self.force_sin * np.cos(self.omega * t) + self.force_cos * np.sin(self.omega * t)
        return out


def build_and_run(t_end: float = 60.0, n_outputs: int = 121):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    beam = fb.paper_beam()
    robot = add_float_beam(mbs, beam, fb.modal_basis(beam, 4), position=(0.0, 0.0), angle=0.0, modal_damping=0.1)
    friction = add_plane_friction(mbs, robot, forward=0.1, backward=0.2, lateral=0.6, gravity=GRAVITY,
                                  regularization_velocity=1e-4)
    add_body_load(mbs, robot, CurvatureWave(robot.body, AMPLITUDE, WAVELENGTH, OMEGA))
    mbs.Assemble()
    t = np.linspace(0.0, t_end, n_outputs)
    states = integrate(mbs, robot, t, tolerance=1e-8, max_step=0.05)
    nc = robot.body.n_coordinates
    body = robot.body
    axes = [body.axis_points(s[:nc], np.linspace(0.0, 1.0, 41)) for s in states]
    centre = np.array([body.weights @ body.axis_points(s[:nc]) for s in states])
    return t, axes, centre, friction


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--t-end", type=float, default=60.0, metavar="T",
                   help="simulated time, nondimensional (t_bar; default 60: about 5 periods of the curvature wave)")
    p.add_argument("--out", type=Path, default=None, help="folder for slithering_snake.png (default: write nothing)")
    args = p.parse_args(argv)
    t, axes, centre, _ = build_and_run(args.t_end)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6.5))
    picks = np.linspace(0, len(t) - 1, 7).astype(int)
    colours = plt.cm.viridis(np.linspace(0.0, 1.0, len(picks)))
    for colour, k in zip(colours, picks):
        top.plot(axes[k][:, 0], axes[k][:, 1], color=colour, lw=1.5, label=f"t = {t[k]:.0f}")
        top.plot(*axes[k][-1], "o", color=colour, ms=3)
    top.set(xlabel="x (body lengths)", ylabel="y (body lengths)", title="Snake seen from above (dot: head)")
    top.set_aspect("equal")
    top.legend(fontsize=7, ncol=4)
    bottom.plot(t, centre[:, 0] - centre[0, 0], label="x")
    bottom.plot(t, centre[:, 1] - centre[0, 1], label="y")
    bottom.set(xlabel="time (t_bar)", ylabel="centre of mass travel (body lengths)",
               title="Forward motion (the head points to +x)")
    bottom.legend()
    fig.tight_layout()
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.out / "slithering_snake.png", dpi=120)
    plt.close(fig)
    return t, centre


if __name__ == "__main__":
    main()
