"""The continuum snake's gait optimised by CMA-ES (``fb.optimize``), against PyElastica's published coefficients.

PyElastica's continuum snake (:mod:`validation._lib.snake_case`) at its period T = 2 s, mu held at the example's
0.0892: the six B-spline coefficients of the muscle-couple amplitude b(s), each in [0, 5e-3] N m, start flat at the
mean of the published ones (3.43e-3 N m each) and are optimised for the forward speed |COM(11 T) - COM(2 T)| / 9 T
of the package's reduced model (the objective is minus that speed), with CMA-ES through ``fb.optimize``: 8 points
per generation, each generation one sweep on a local pool of 2 workers, seed 1. The run records go into
``results/validation/snake_gait_optimisation_runs/`` (or ``--runs DIR``); a rerun replays them instead of
running them again (the report counts the replayed evaluations).

    .venv/bin/python -m validation.snake_gait_optimisation [--fast] [--peer] [--runs DIR] [--out DIR | --publish]

``--fast``: 4 generations (32 evaluations) instead of 12 (96). ``--peer``: also one PyElastica run of the optimised
gait (the optional extra ``[peer]``; about 40 s). Writes ``snake_gait_optimisation.md``, ``.json`` (coefficients
found, speeds, evaluations, wall times, the generations) and ``.png`` (best speed against the evaluations; the
amplitudes b(s): flat start, published, optimised).
"""

from __future__ import annotations

import io
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

import exu_floatbeam as fb
from exu_floatbeam.model.loads.muscle import spline_amplitude
from validation._lib.publish import SCRATCH, out_dir, parser, write_files
from validation._lib.snake_case import OPTIMISED_B, ModelChoice, SnakeCase, package_scenario, package_speed

NAME = "snake_gait_optimisation"
B_MAX = 5e-3                                   # N m, upper bound of every coefficient
FLAT = float(np.mean(OPTIMISED_B))             # N m, the flat start
POPSIZE, GENERATIONS, FAST_GENERATIONS, WORKERS, SEED = 8, 12, 4, 2, 1
KEYS = [f"muscle_torques.coefficients.{i}" for i in range(len(OPTIMISED_B))]


def negative_speed(solution) -> float:
    """The objective: minus the forward speed of a run of the case [m/s] (module level: sent to the workers).

    Parameters
    ----------
    solution : Solution

    Returns
    -------
    float
    """
    return -package_speed(solution)


def _moment_scale(scenario) -> float:
    return scenario.beam.force_scale * scenario.beam.length_scale       # N m per nondimensional moment


def _speed(coefficients_si) -> float:
    """The package's forward speed with the coefficients ``coefficients_si`` [N m] (one run in this process)."""
    return package_speed(fb.simulate(package_scenario(SnakeCase(b_coeff=tuple(coefficients_si)))))


def compute(fast: bool = False, runs: Path | None = None, peer: bool = False) -> dict:
    """Optimise the six coefficients (module docstring) and evaluate the published and the optimised gaits.

    Parameters
    ----------
    fast : bool
        4 generations instead of 12.
    runs : Path, optional
        The folder of the run records (default ``results/validation/snake_gait_optimisation_runs``).
    peer : bool
        Also run PyElastica on the optimised gait.

    Returns
    -------
    dict
        ``coefficients`` (start, published, optimised, N m), ``speed`` (m/s, the package's, and PyElastica's of
        the optimised gait with ``peer``), ``evaluations``, ``replayed``, ``wall_s``, ``generations``.
    """
    base = package_scenario(SnakeCase(b_coeff=(FLAT,) * len(OPTIMISED_B)), ModelChoice())
    scale = _moment_scale(base)
    start = time.perf_counter()
    fb.simulate(replace(base, t_end=5.0 * base.output_step))    # compile / load the kernels before the pools fork
    warm = time.perf_counter() - start
    runs = SCRATCH / f"{NAME}_runs" if runs is None else runs
    generations = FAST_GENERATIONS if fast else GENERATIONS
    result = fb.optimize(base, {k: (0.0, B_MAX / scale) for k in KEYS}, negative_speed, sigma0=0.25,
                         popsize=POPSIZE, max_generations=generations, max_evaluations=POPSIZE * generations,
                         seed=SEED, out=runs / "evaluations.csv", workers=WORKERS, progress=True)
    found = [result.best[k] * scale for k in KEYS]
    speeds = {"flat_start": _speed((FLAT,) * len(OPTIMISED_B)), "published": _speed(OPTIMISED_B),
              "optimised": -result.best_value}
    if peer:
        from validation._lib.snake_case import run_pyelastica

        speeds["optimised_pyelastica"] = run_pyelastica(SnakeCase(b_coeff=tuple(found)))["metrics"]["speed"]
    return {"coefficients": {"flat_start": [FLAT] * len(OPTIMISED_B), "published": list(OPTIMISED_B),
                             "optimised": found},
            "speed": speeds, "evaluations": result.evaluations, "replayed": result.replayed,
            "wall_s": result.wall_s, "warm_up_s": warm, "generations": result.generations, "fast": fast,
            "settings": {"bounds_Nm": [0.0, B_MAX], "popsize": POPSIZE, "max_generations": generations,
                         "seed": SEED, "workers": WORKERS, "sigma0": 0.25, "period_s": base.muscle_torques.period
                         * base.beam.time_scale, "mu": SnakeCase().mu}}


def markdown(data: dict) -> str:
    """The report: coefficients, speeds, evaluations, wall time.

    Parameters
    ----------
    data : dict
        Of :func:`compute`.

    Returns
    -------
    str
    """
    c, s = data["coefficients"], data["speed"]
    fmt = ", ".join
    lines = ["# The continuum snake's gait optimised by CMA-ES (`fb.optimize`)", "",
             "`.venv/bin/python -m validation.snake_gait_optimisation" + (" --fast`" if data["fast"] else
                                                                          " --peer --publish`"), "",
             f"T = {data['settings']['period_s']:g} s, mu = {data['settings']['mu']:.4f} held; six coefficients in "
             f"[0, {B_MAX:g}] N m from a flat start; {POPSIZE} points per generation, seed {SEED}, a local pool of "
             f"{WORKERS} workers on a shared, loaded 2-core machine.", "",
             "| gait | coefficients b_0..b_5 (1e-3 N m) | forward speed, package (m/s) |", "|---|---|---|"]
    for name, label in (("flat_start", "flat start"), ("published", "PyElastica's published"),
                        ("optimised", "optimised here")):
        lines.append(f"| {label} | {fmt(f'{1e3 * v:.2f}' for v in c[name])} | {s[name]:.5f} |")
    if "optimised_pyelastica" in s:
        lines += ["", f"PyElastica on the optimised gait: {s['optimised_pyelastica']:.5f} m/s "
                      f"({s['optimised'] / s['optimised_pyelastica'] - 1.0:+.2%} package vs PyElastica)."]
    lines += ["", f"Optimised / published speed: {s['optimised'] / s['published']:.3f}. {data['evaluations']} "
                  f"evaluations in {len(data['generations'])} generations ({data['replayed']} replayed from "
                  f"records), wall {data['wall_s']:.1f} s (kernels compiled beforehand in "
                  f"{data['warm_up_s']:.1f} s).", ""]
    return "\n".join(lines)


def figure(data: dict) -> bytes:
    """Best speed against the evaluations; the amplitude profiles b(s) (PNG).

    Parameters
    ----------
    data : dict
        Of :func:`compute`.

    Returns
    -------
    bytes
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    gens = data["generations"]
    evaluations = [g["evaluations"] for g in gens]
    best_so_far = np.minimum.accumulate([g["best_value"] for g in gens])
    axes[0].plot(evaluations, -best_so_far, "o-", color="C3", label="best so far (CMA-ES)")
    axes[0].plot(evaluations, [-g["best_value"] for g in gens], ".", color="C3", alpha=0.5,
                 label="best of the generation")
    axes[0].axhline(data["speed"]["published"], color="C0", ls="--", label="PyElastica's coefficients")
    axes[0].axhline(data["speed"]["flat_start"], color="0.5", ls=":", label="flat start")
    axes[0].set(xlabel="evaluations", ylabel="forward speed (m/s)", title="optimisation, T = 2 s")
    axes[0].legend()
    sigma = np.linspace(0.0, 1.0, 101)
    styles = {"flat_start": ("0.5", ":", "flat start"), "published": ("C0", "--", "PyElastica's published"),
              "optimised": ("C3", "-", "optimised here")}
    for name, (color, ls, label) in styles.items():
        axes[1].plot(sigma, 1e3 * spline_amplitude(data["coefficients"][name])(sigma), color=color, ls=ls,
                     label=label)
    axes[1].set(xlabel="arc length from the head, s / L", ylabel="couple amplitude b (1e-3 N m)",
                title="muscle-couple amplitude")
    axes[1].legend()
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    return buffer.getvalue()


def main(argv=None) -> int:
    """The command line (module docstring).

    Parameters
    ----------
    argv : list of str, optional

    Returns
    -------
    int
        0 when the optimised gait is at least as fast as the flat start, else 1.
    """
    p = parser(__doc__)
    p.add_argument("--runs", type=Path, default=None, help="folder of the run records (resumable)")
    p.add_argument("--peer", action="store_true", help="also run PyElastica on the optimised gait")
    args = p.parse_args(argv)
    folder = out_dir(args)
    data = compute(args.fast, args.runs, args.peer)
    files = {f"{NAME}.md": markdown(data).encode(), f"{NAME}.json": json.dumps(data, indent=1).encode(),
             f"{NAME}.png": figure(data)}
    paths = write_files(files, folder)
    print(files[f"{NAME}.md"].decode())
    print("wrote " + ", ".join(map(str, paths)))
    return 0 if data["speed"]["optimised"] >= data["speed"]["flat_start"] else 1


if __name__ == "__main__":
    sys.exit(main())
