"""The head PD's lag behind the mean-axis pose (issue 15): the routes measured against it.

``.venv/bin/python -m validation.pd_lag`` runs, quasi-static on the paper's
substrate (n = 2+1, curvature feedforward 1, the constant-curvature field and
the springs' reaction on, t in [0, 330]), the conforming controller with each
way of commanding or driving the head that was tried against the PD's
along-track lag e1, and tabulates the PD's peak errors against its commanded
pose over t in [50, 330], [51, 330] and [100, 330], the RMS gap and curvature
ratio at t = 310 and the material head point's errors there, beside the
paper's controller (n = 1):

* the PD alone on the chord pose (``orientation_target="mean_axis"``);
* the acceleration feedforward, ``MeanAxis(acceleration_feedforward=k)``, k = 0.5 and 1
  (``fb.conforming_scenario()`` uses 1);
* its centrifugal part only (the commanded accelerations set to zero, gain 1);
* other chord points d*: the foot of the target point eta(s) on the chord line,
  and ``Pbar + a e1*`` for a = 0.45 and 0.55 instead of 1/2 (the PD alone).

It writes ``pd_lag.md`` to ``results/validation`` (``--out DIR``) or with
``--publish`` to ``validation/out``. ``--fast``: t in [0, 60], window [40, 60].
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

import exu_floatbeam as fb
from exu_floatbeam.analysis import commanded_errors, conformity
from exu_floatbeam.model.control import Target
from exu_floatbeam.model.target import MeanAxisTarget, OrientationTarget

try:
    from . import _common
except ImportError:                       # run as a file
    import _common

CONFORMING = dict(curvature_feedforward=1.0, basis="curvature", spring_reaction=True, n_modes=2)
WINDOWS = ((50.0, 330.0), (51.0, 330.0), (100.0, 330.0))
FAST_WINDOWS = ((40.0, 60.0),)


@dataclass(frozen=True, eq=False)
class ChordPoint(OrientationTarget):
    """The chord's angle with another commanded point on it (a rejected route; not registered as a name).

    Parameters
    ----------
    offset : float or None
        ``d* = Pbar + offset e1*`` (the mean-axis target has 1/2); None: the foot of ``eta(s)`` on the chord line,
        ``offset = (eta(s) - Pbar) . e1*``.
    """

    name = "chord_point"
    listed = False
    offset: float | None = None

    def bind(self, substrate, speed, body):
        """The commanded pose as a function of time.

        Parameters
        ----------
        substrate : Curve
        speed : float
        body : FloatingBody

        Returns
        -------
        callable
            ``target(t) -> Target``, the rates exact.
        """
        chord = MeanAxisTarget(substrate, speed, body.stations, body.weights)

        def target(t: float) -> Target:
            c = chord(t)
            e1 = np.array([math.cos(c.angle), math.sin(c.angle)])
            e2 = np.array([-e1[1], e1[0]])
            mean, mean_dot = c.position - 0.5 * e1, c.velocity - 0.5 * c.angular_velocity * e2
            if self.offset is None:
                f = substrate.frame(c.s)
                rel = f.position - mean
                a = float(rel @ e1)
                a_dot = float((speed * f.derivative - mean_dot) @ e1 + c.angular_velocity * (rel @ e2))
            else:
                a, a_dot = self.offset, 0.0
            return Target(s=c.s, position=mean + a * e1, velocity=mean_dot + a_dot * e1 + a * c.angular_velocity * e2,
                          angle=c.angle, angular_velocity=c.angular_velocity)

        return target


@dataclass(frozen=True, eq=False)
class CentrifugalOnly(OrientationTarget):
    """The mean-axis pose whose feedforward keeps only the centrifugal part (the accelerations set to zero)."""

    name = "mean_axis_centrifugal_only"
    listed = False
    acceleration_feedforward: float = 1.0

    def bind(self, substrate, speed, body):
        """The mean-axis pose with zero commanded accelerations.

        Parameters
        ----------
        substrate : Curve
        speed : float
        body : FloatingBody

        Returns
        -------
        callable
        """
        chord = MeanAxisTarget(substrate, speed, body.stations, body.weights)
        return lambda t: dataclasses.replace(chord(t), acceleration=np.zeros(2), angular_acceleration=0.0)


def routes() -> dict:
    """The orientation targets measured, by label.

    Returns
    -------
    dict of str to OrientationTarget or str
    """
    return {"PD alone (mean_axis)": "mean_axis",
            "acceleration feedforward k = 0.5": fb.MeanAxis(acceleration_feedforward=0.5),
            "acceleration feedforward k = 1 (conforming_scenario)": fb.MeanAxis(acceleration_feedforward=1.0),
            "centrifugal part only": CentrifugalOnly(),
            "d* = foot of eta(s) on the chord": ChordPoint(),
            "d* = Pbar + 0.45 e1*": ChordPoint(offset=0.45),
            "d* = Pbar + 0.55 e1*": ChordPoint(offset=0.55)}


def _row(sol, windows, t_show) -> dict:
    errors, t = np.abs(commanded_errors(sol)), sol.t
    peaks = [errors[(t >= lo) & (t <= hi)].max(axis=0) for lo, hi in windows]
    return {"peaks": peaks, "conformity": conformity(sol, t_show, window=windows[0])}


def compute(fast: bool = False) -> dict:
    """The table (see the module docstring).

    Parameters
    ----------
    fast : bool
        t in [0, 60], the window [40, 60].

    Returns
    -------
    dict
    """
    t_end, windows = (60.0, FAST_WINDOWS) if fast else (330.0, WINDOWS)
    t_show = min(310.0, t_end)
    rows, walls = {}, {}
    start = time.perf_counter()
    rows["paper's controller (n = 1)"] = _row(fb.simulate(fb.paper_scenario(n_modes=1, t_end=t_end)), windows, t_show)
    walls["paper's controller (n = 1)"] = time.perf_counter() - start
    for label, target in routes().items():
        start = time.perf_counter()
        sol = fb.simulate(fb.paper_scenario(t_end=t_end, orientation_target=target, **CONFORMING))
        rows[label] = _row(sol, windows, t_show)
        walls[label] = time.perf_counter() - start
    return {"fast": fast, "windows": windows, "t_show": t_show, "rows": rows, "walls": walls}


def markdown(result: dict) -> str:
    """The table as markdown.

    Parameters
    ----------
    result : dict
        From :func:`compute`.

    Returns
    -------
    str
    """
    cmd = ".venv/bin/python -m validation.pd_lag" + (" --fast" if result["fast"] else "")
    windows = result["windows"]
    head = ["route"] + [f"PD {e} [{lo:g}, {hi:g}]" for lo, hi in windows for e in ("e1", "e2", "angle")] + [
        f"RMS gap t = {result['t_show']:g}", "curvature ratio", "head point", "wall [s]"]
    lines = [f"Measured by `{cmd}`: quasi-static, paper substrate; the conforming rows n = 2+1 with the curvature "
             "feedforward, the constant-curvature field and the springs' reaction; PD: peak |error| against the "
             "commanded pose over each window.", "", "| " + " | ".join(head) + " |",
             "|" + "---|" * len(head)]
    for label, row in result["rows"].items():
        c = row["conformity"]
        cells = [label] + [f"{v:.2e}" for p in row["peaks"] for v in p] + [
            f"{c.rms_gap:.2e}", f"{c.curvature_ratio:.4f}", f"{c.head_point_error[0]:.2e}",
            f"{result['walls'][label]:.1f}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    """Command line: ``--fast``, ``--out DIR`` or ``--publish``.

    Parameters
    ----------
    argv : list of str, optional
    """
    p = _common.parser(__doc__.split("\n\n")[0])
    p.add_argument("--fast", action="store_true", help="t in [0, 60] only (seconds)")
    args = p.parse_args(argv)
    _common.report({"pd_lag.md": markdown(compute(fast=args.fast))}, _common.out_dir(args))


if __name__ == "__main__":
    main()
