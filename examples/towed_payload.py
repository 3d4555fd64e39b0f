"""A floating Timoshenko robot towing a payload, in an ordinary Exudyn script.

The script makes its own SystemContainer, adds the robot with
``exu_floatbeam.exudyn_model.add_float_beam`` and its path-following feedback
with ``add_path_following``, then adds plain Exudyn items next to it: a point
mass (the payload, NodePoint2D + ObjectMassPoint2D) towed from the robot's tail
by an ObjectConnectorSpringDamper. Exudyn's own solver integrates it and
matplotlib draws the result.

    python examples/towed_payload.py [--t-end 60] [--out DIR]

Without ``--out`` nothing is written (the figure is only built).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import exudyn as exu  # noqa: E402
import exudyn.itemInterface as eii  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import exu_floatbeam as fb  # noqa: E402
from exu_floatbeam.exudyn_model import add_float_beam, add_path_following  # noqa: E402


def build_and_run(t_end: float = 60.0):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()

    beam = fb.paper_beam()
    basis = fb.modal_basis(beam, 2)
    path = fb.CircularArc(center=(0.0, 5.0), radius=5.0, start_angle=-np.pi / 2, sweep=np.pi)
    head, angle = path.position(0.0), float(path.angle(0.0))
    robot = add_float_beam(mbs, beam, basis, position=head, angle=angle)
    add_path_following(mbs, robot, path, fb.ControlGains(), speed=0.1)

    # the payload: a point mass 0.3 (robot mass is 1) half a length behind the tail, on a soft damped tow line
    tail = head - 1.0 * np.array([np.cos(angle), np.sin(angle)])
    start = tail - 0.5 * np.array([np.cos(angle), np.sin(angle)])
    payload = mbs.AddNode(eii.NodePoint2D(referenceCoordinates=list(start)))
    mbs.AddObject(eii.ObjectMassPoint2D(mass=0.3, nodeNumber=payload))
    payload_marker = mbs.AddMarker(eii.MarkerNodePosition(nodeNumber=payload))
    mbs.AddObject(eii.ObjectConnectorSpringDamper(markerNumbers=[robot.station_markers[0], payload_marker],
                                                  referenceLength=0.5, stiffness=2.0, damping=1.0))
    payload_sensor = mbs.AddSensor(eii.SensorNode(nodeNumber=payload,
                                                  outputVariableType=exu.OutputVariableType.Position,
                                                  storeInternal=True, writeToFile=False))
    mbs.Assemble()

    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = 0.1
    settings.timeIntegration.verboseMode = 0
    settings.timeIntegration.endTime = t_end
    settings.timeIntegration.numberOfSteps = int(round(t_end / 0.1))   # 0.1 is the largest step
    settings.timeIntegration.solverType = exu.DynamicSolverType.DOPRI5
    settings.timeIntegration.absoluteTolerance = settings.timeIntegration.relativeTolerance = 1e-8
    mbs.SolveDynamic(settings)

    head_track = mbs.GetSensorStoredData(robot.rigid_sensor)[:, [0, 1, 2]]
    payload_track = mbs.GetSensorStoredData(payload_sensor)[:, [0, 1, 2]]
    return path, head_track, payload_track


def plot(path, head_track, payload_track):
    fig, ax = plt.subplots(figsize=(6.0, 6.0))
    s = np.linspace(0.0, path.s_end, 300)
    curve = path.position(s)
    ax.plot(curve[:, 0], curve[:, 1], color="0.6", label="substrate (arc)")
    ax.plot(head_track[:, 1], head_track[:, 2], "C0-", label="robot head")
    ax.plot(payload_track[:, 1], payload_track[:, 2], "C3--", label="towed payload")
    ax.set_aspect("equal")
    ax.legend()
    ax.set_title("floating Timoshenko robot towing a payload (Exudyn)")
    return fig


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--t-end", type=float, default=60.0, metavar="T",
                        help="simulated time, nondimensional (t_bar; default 60)")
    parser.add_argument("--out", default=None, help="folder for towed_payload.png (default: write nothing)")
    args = parser.parse_args(argv)
    path, head_track, payload_track = build_and_run(args.t_end)
    fig = plot(path, head_track, payload_track)
    gap = np.linalg.norm(head_track[-1, 1:] - payload_track[-1, 1:])
    print(f"t = {head_track[-1, 0]:g}: head at {head_track[-1, 1:]}, payload at {payload_track[-1, 1:]}, "
          f"head-payload distance {gap:.3f}")
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        fig.savefig(out / "towed_payload.png", dpi=120)
        print(f"wrote {out / 'towed_payload.png'}")
    plt.close(fig)
    return head_track, payload_track


if __name__ == "__main__":
    main()
