"""PyElastica's continuum snake in exu_floatbeam: muscle couples, kinetic anisotropic friction, rotation damping.

The case of PyElastica's ``examples/ContinuumSnakeCase`` (Gazzola et al., R. Soc. open sci. 2018) in SI units:
a rod of length 0.35 m, radius 3.85 mm, density 1000 kg/m^3, E = 1 MPa, G = E / 1.5 lying on the ground; a
travelling wave of active couples b(s) sin(2 pi t / T - 2 pi s) with the example's optimised B-spline amplitude,
ramped up over the first period; friction forward / backward / sideways = mu, 1.5 mu, 2 mu (mu = 0.0892, no
static friction); PyElastica's damper as a rotation damping at gamma A / I. On the standalone engine (exact
strains, the Krylov basis with end-moment fields at both ends, n = 6) eleven periods take one to two seconds;
the snake moves at about 0.028 m/s, within 1 % of PyElastica's rod (docs/validation.md). The figure shows the body
over the last period and the track of its centre of mass.

    python examples/continuum_snake.py [--periods 11] [--out DIR]

Without ``--out`` nothing is written (the figure is only built).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import exu_floatbeam as fb  # noqa: E402
from exu_floatbeam.model.body import rotation  # noqa: E402

LENGTH, RADIUS, DENSITY, YOUNG = 0.35, 0.011 * 0.35, 1000.0, 1e6          # m, m, kg/m^3, Pa
PERIOD, GRAVITY, MU, GAMMA = 2.0, 9.80665, 0.0892, 2e-3                     # s, m/s^2, -, 1/s
SPLINE = (3.4e-3, 3.3e-3, 4.2e-3, 2.6e-3, 3.6e-3, 3.5e-3)                  # N m, head to tail


def snake_scenario(periods: float = 11.0) -> fb.Scenario:
    """The continuum snake (module docstring) as a Scenario: SI values turned into the package's units."""
    beam = fb.BeamParameters(length=LENGTH, youngs_modulus=YOUNG, shear_modulus=YOUNG / 1.5,
                             shear_correction=27.0 / 28.0, density=DENSITY, area=math.pi * RADIUS ** 2,
                             second_moment=math.pi * RADIUS ** 4 / 4.0)
    t_s, l_s = beam.time_scale, beam.length_scale                           # s, m
    moment = beam.force_scale * l_s                                         # N m
    period = PERIOD / t_s
    return fb.Scenario(
        beam=beam, n_modes=6, basis=fb.Krylov(points=(0.0, 1.0)), elastic="exact_strain", deformation="dynamic",
        path_following=False, integrator="Radau", rtol=1e-3, atol=1e-6, t_end=periods * period,
        output_step=period / 30,
        muscle_torques=fb.MuscleTorques(coefficients=tuple(c / moment for c in SPLINE), period=period,
                                        wave_number=2.0 * math.pi),
        plane_friction=fb.PlaneFrictionLaw(forward=MU, backward=1.5 * MU, lateral=2.0 * MU,
                                           gravity=GRAVITY * t_s ** 2 / l_s,
                                           regularization_velocity=1e-3 / (l_s / t_s)),
        rotation_damping=GAMMA * 4.0 / RADIUS ** 2 * t_s)


def run(periods: float = 11.0):
    """Simulate; returns the times [s], body points and centre of mass [m] and the solution."""
    scenario = snake_scenario(periods)
    solution = fb.simulate(scenario)
    body, beam = solution.body, scenario.beam
    zeta = np.array([solution.state_at(s) for s in solution.t])
    centre = np.array([z[:2] + rotation(z[2]) @ (body.first_moment + body.shape_sum @ z[3:]) for z in zeta])
    centre *= beam.length_scale / body.mass
    bodies = np.array([solution.centerline(s, np.linspace(0.0, 1.0, 41)) for s in solution.t]) * beam.length_scale
    return solution.t * beam.time_scale, bodies, centre, solution


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--periods", type=float, default=11.0, help="gait periods to simulate (default 11)")
    p.add_argument("--out", type=Path, default=None, help="folder for continuum_snake.png (default: write nothing)")
    args = p.parse_args(argv)
    t, bodies, centre, solution = run(args.periods)
    window = t >= t[-1] - min(PERIOD, t[-1])
    print(f"{args.periods:g} periods in {solution.info.wall_time:.2f} s; mean speed over the last period "
          f"{np.linalg.norm(centre[-1] - centre[window][0]) / (t[-1] - t[window][0]):.4f} m/s")
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6.5))
    picks = np.flatnonzero(window)[::max(1, window.sum() // 6)]
    colours = plt.cm.viridis(np.linspace(0.0, 1.0, len(picks)))
    for colour, k in zip(colours, picks):
        top.plot(bodies[k][:, 0], bodies[k][:, 1], color=colour, lw=1.5, label=f"t = {t[k]:.2f} s")
        top.plot(*bodies[k][-1], "o", color=colour, ms=3)
    top.set(xlabel="x (m)", ylabel="y (m)", title="The last period seen from above (dot: head)")
    top.set_aspect("equal")
    top.legend(fontsize=7, ncol=4)
    bottom.plot(centre[:, 0], centre[:, 1])
    bottom.set(xlabel="x (m)", ylabel="y (m)", title="Track of the centre of mass")
    bottom.set_aspect("equal", adjustable="datalim")
    fig.tight_layout()
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.out / "continuum_snake.png", dpi=120)
    plt.close(fig)
    return t, centre


if __name__ == "__main__":
    main()
