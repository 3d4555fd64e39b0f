"""Two path-following robots on two substrates in one Exudyn system.

An ordinary Exudyn script: one SystemContainer, two floating Timoshenko robots
(``add_float_beam``), each with its own substrate and path-following feedback
(``add_path_following``): one on the paper's arch, one on a circular arc. Both
keep their shape feedback on the C++ side (the default ``closest_points="hold"``);
each robot chains its post-step refresh to the one set before, so the two run
side by side. Exudyn's DOPRI5 integrates the system, matplotlib draws it.

    python examples/two_robots.py [--t-end 100] [--out DIR]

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
from exu_floatbeam.exudyn_model import add_float_beam, add_path_following  # noqa: E402
from exu_floatbeam.model.control import tracking_errors  # noqa: E402

SUBSTRATES = {"arch": fb.PaperPath(), "arc": fb.CircularArc(center=(8.0, 7.0), radius=2.0, start_angle=np.pi,
                                                             sweep=-1.5 * np.pi)}
SPEED = 0.03     # the paper's forward speed, for both
N_MODES = 2


def build_and_run(t_end: float = 100.0):
    """Simulate both robots; returns {name: (substrate, items, head track (T, 3) with t, x, y)} and the mbs."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    beam = fb.paper_beam()
    basis = fb.modal_basis(beam, N_MODES)
    robots = {}
    for name, path in SUBSTRATES.items():
        items = add_float_beam(mbs, beam, basis, position=path.position(0.0), angle=float(path.angle(0.0)))
        following = add_path_following(mbs, items, path, fb.ControlGains(), SPEED)
        robots[name] = (path, items, following)
    mbs.Assemble()

    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = 0.5
    settings.timeIntegration.verboseMode = 0
    settings.timeIntegration.endTime = t_end
    settings.timeIntegration.numberOfSteps = int(round(t_end / 0.05))   # 0.05 is the largest step
    settings.timeIntegration.solverType = exu.DynamicSolverType.DOPRI5
    settings.timeIntegration.absoluteTolerance = settings.timeIntegration.relativeTolerance = 1e-8
    mbs.SolveDynamic(settings)
    tracks = {name: (path, items, mbs.GetSensorStoredData(items.rigid_sensor)[:, [0, 1, 2]])
              for name, (path, items, _) in robots.items()}
    return tracks, mbs


def plot(tracks, mbs):
    fig, ax = plt.subplots(figsize=(7.0, 5.0))
    for k, (name, (path, items, track)) in enumerate(tracks.items()):
        curve = path.position(np.linspace(path.s_start, path.s_end, 400))
        ax.plot(curve[:, 0], curve[:, 1], color="0.7", lw=3, zorder=1)
        ax.plot(track[:, 1], track[:, 2], f"C{k}-", lw=1, label=f"head on the {name}", zorder=2)
        zeta, _ = items.coordinates(mbs)
        body = items.body.axis_points(zeta, np.linspace(0.0, 1.0, 41))
        ax.plot(body[:, 0], body[:, 1], f"C{k}-", lw=4, zorder=3)
    ax.set_aspect("equal")
    ax.legend(loc="lower left")
    ax.set_title(f"two robots in one Exudyn system, t = {track[-1, 0]:g} (bodies drawn thick)")
    return fig


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--t-end", type=float, default=100.0, metavar="T",
                        help="simulated time, nondimensional (t_bar; default 100)")
    parser.add_argument("--out", default=None, help="folder for two_robots.png (default: write nothing)")
    args = parser.parse_args(argv)
    tracks, mbs = build_and_run(args.t_end)
    for name, (path, items, track) in tracks.items():
        theta = items.coordinates(mbs)[0][2]
        error = tracking_errors(path, np.array([SPEED * track[-1, 0]]), track[-1:, 1:], np.array([theta]))[0]
        print(f"{name}: t = {track[-1, 0]:g}, head at {track[-1, 1:].round(4)}, tracking errors {error}")
    fig = plot(tracks, mbs)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        fig.savefig(out / "two_robots.png", dpi=120)
        print(f"wrote {out / 'two_robots.png'}")
    plt.close(fig)
    return tracks, mbs


if __name__ == "__main__":
    main()
