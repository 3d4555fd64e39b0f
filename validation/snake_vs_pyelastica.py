"""Snake locomotion against PyElastica's continuum snake (Gazzola et al., R. Soc. open sci. 2018).

PyElastica 1.0.0's ``examples/ContinuumSnakeCase`` (a 3D Cosserat rod, 50 elements, position Verlet at
dt = 1e-4 s) and the package's planar reduced model of the same rod and loads
(:mod:`validation._lib.snake_case`: exact strains, ``Krylov(points=(0, 1))`` with n = 6, i.e. 43 coordinates,
the package's MuscleTorques, PlaneFrictionLaw and rotation damping, its compiled Radau IIA loop at rtol 1e-3):
the example's optimised gait at its period T = 2 s, and a sweep of the gait period with the friction
coefficient held at the example's value. Per case: the forward speed of the centre of mass over periods 2 to 11,
its relative difference, the body's lateral half-width, and both codes' wall times (PyElastica's ``integrate``
call; the package's ``simulate`` with its kernels compiled beforehand).

    .venv/bin/python -m validation.snake_vs_pyelastica [--fast] [--json PATH] [--out DIR | --publish]

``--fast`` runs the periods >= 2 s only (T = 2, 3, 4 s; a few minutes), where the reduced model is >= 10x faster
than PyElastica; the periods below cost the reduced model more steps per second of motion (its cost follows
the number of periods, PyElastica's the simulated time). Writes ``snake_vs_pyelastica.md``, ``.json``
(``{"cases": [{"name", "period", "speed_pyelastica", "speed_package", "rel_diff", "lateral_pyelastica",
"lateral_package", "wall_pyelastica_s", "wall_package_s"}, ...]}``) and ``.png`` (COM tracks, body
snapshots, speed against the period); ``--json PATH`` writes the JSON to PATH as well. Exit status 0 only when
every forward speed is within 5 % of PyElastica's. Needs the optional extra ``[peer]`` (pyelastica).
"""

from __future__ import annotations

import io
import json
import os
import sys
from pathlib import Path

import numpy as np

from exu_floatbeam._io import atomic_write_text
from validation._lib.publish import out_dir, parser, write_files
from validation._lib.snake_case import ModelChoice, SnakeCase, run_package, run_pyelastica

EXAMPLE_PERIOD = 2.0
SWEEP = (1.0, 1.5, 2.5, 3.0, 4.0)          # s, with mu held at the example's value
FAST_SWEEP = (3.0, 4.0)
TOLERANCE = 0.05
NAME = "snake_vs_pyelastica"


def compare(period: float, name: str, choice: ModelChoice) -> dict:
    """Both codes on the case of ``period`` (mu held); the JSON row and the tracks for the figure.

    Parameters
    ----------
    period : float
        Gait period T [s].
    name : str
    choice : ModelChoice

    Returns
    -------
    dict
        ``row`` (the JSON schema's fields) and ``runs`` (both codes' results).
    """
    case = SnakeCase(period=period)
    peer = run_pyelastica(case)
    package = run_package(case, choice)
    speed_peer, speed_package = peer["metrics"]["speed"], package["metrics"]["speed"]
    row = {"name": name, "period": period, "speed_pyelastica": speed_peer, "speed_package": speed_package,
           "rel_diff": speed_package / speed_peer - 1.0, "lateral_pyelastica": peer["metrics"]["lateral_body"],
           "lateral_package": package["metrics"]["lateral_body"], "wall_pyelastica_s": peer["wall_s"],
           "wall_package_s": package["wall_s"]}
    print(f"{name}: T = {period:g} s: speed {speed_peer:.5f} (PyElastica) / {speed_package:.5f} m/s (package), "
          f"{row['rel_diff']:+.2%}; wall {peer['wall_s']:.1f} / {package['wall_s']:.2f} s "
          f"({peer['wall_s'] / package['wall_s']:.1f}x)", flush=True)
    return {"row": row, "runs": {"pyelastica": peer, "package": package}}


def compute(fast: bool = False, choice: ModelChoice | None = None) -> list[dict]:
    """The example's gait and the period sweep (``fast``: the periods >= 2 s only), both codes.

    Parameters
    ----------
    fast : bool
    choice : ModelChoice, optional
        The reduced model (default :class:`~validation._lib.snake_case.ModelChoice`).

    Returns
    -------
    list of dict
        Of :func:`compare`, the example first.
    """
    choice = ModelChoice() if choice is None else choice
    results = [compare(EXAMPLE_PERIOD, "optimised gait (example)", choice)]
    return results + [compare(period, f"period sweep T = {period:g} s", choice)
                      for period in (FAST_SWEEP if fast else SWEEP)]


def markdown(results: list[dict], choice: ModelChoice, fast: bool) -> str:
    """The table of the cases and the settings.

    Parameters
    ----------
    results : list of dict
        Of :func:`compare`.
    choice : ModelChoice
    fast : bool

    Returns
    -------
    str
    """
    lines = ["# Snake locomotion: exu_floatbeam against PyElastica's continuum snake", "",
             "`.venv/bin/python -m validation.snake_vs_pyelastica" + (" --fast`" if fast else " --publish`"), "",
             "PyElastica 1.0.0's `ContinuumSnakeCase` (3D Cosserat rod, 50 elements, dt = 1e-4 s) and the package's "
             f"planar reduced model ({choice.basis} basis, n = {choice.n_modes}, exact strains, compiled Radau IIA "
             f"at rtol {choice.rtol:g}, friction regularized at {choice.regularization_velocity:g} m/s), mu = "
             f"{SnakeCase().mu:.4f} held at the example's value. Speed: |COM(11 T) - COM(2 T)| / 9 T; lateral: the "
             "body's half-width across the direction of travel. Wall times on a shared, loaded 2-core machine "
             "(PyElastica's `integrate`, one run; the package's `simulate` after its kernels were compiled, the "
             "minimum of 3 runs).", "",
             "| case | T (s) | speed PyElastica (m/s) | speed package (m/s) | difference | lateral PyElastica (m) "
             "| lateral package (m) | wall PyElastica (s) | wall package (s) | speed-up |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted((r["row"] for r in results), key=lambda row: row["period"]):
        lines.append(f"| {r['name']} | {r['period']:g} | {r['speed_pyelastica']:.5f} | {r['speed_package']:.5f} | "
                     f"{r['rel_diff']:+.2%} | {r['lateral_pyelastica']:.4f} | {r['lateral_package']:.4f} | "
                     f"{r['wall_pyelastica_s']:.1f} | {r['wall_package_s']:.2f} | "
                     f"{r['wall_pyelastica_s'] / r['wall_package_s']:.1f}x |")
    worst = max(abs(r["row"]["rel_diff"]) for r in results)
    lines += ["", f"Largest forward-speed difference {worst:.2%} (goal <= {TOLERANCE:.0%}).", ""]
    return "\n".join(lines)


def figure(results: list[dict]) -> bytes:
    """COM tracks and body snapshots of the example case, speed against the period (PNG).

    Parameters
    ----------
    results : list of dict
        Of :func:`compare`.

    Returns
    -------
    bytes
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    example = next(r for r in results if r["row"]["period"] == EXAMPLE_PERIOD)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    styles = {"pyelastica": ("C0", "PyElastica"), "package": ("C3", "exu_floatbeam")}
    for code, (color, label) in styles.items():
        run = example["runs"][code]
        com = np.array(run["track"]["com"])
        axes[0].plot(com[:, 0], com[:, 1], color=color, label=label)
        for k, nodes in enumerate(run["snapshots"]["nodes"][::2]):         # a quarter period apart, stacked
            nodes = np.array(nodes) - [0.0, 0.15 * k]
            axes[1].plot(nodes[:, 0], nodes[:, 1], color=color, lw=1.5, label=label if k == 0 else None)
    axes[0].set(title=f"COM track, T = {EXAMPLE_PERIOD:g} s", xlabel="forward (m)", ylabel="lateral (m)")
    axes[1].set(title="body over the last period (every T/4, shifted down 0.15 m)", xlabel="forward (m)",
                ylabel="lateral (m)")
    for ax in axes[:2]:
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend()
    rows = sorted((r["row"] for r in results), key=lambda row: row["period"])
    periods = [r["period"] for r in rows]
    axes[2].plot(periods, [r["speed_pyelastica"] for r in rows], "o-", color="C0", label="PyElastica")
    axes[2].plot(periods, [r["speed_package"] for r in rows], "s--", color="C3", label="exu_floatbeam")
    axes[2].set(title="forward speed (mu held)", xlabel="gait period T (s)", ylabel="speed (m/s)")
    axes[2].legend()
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
        0 when every forward speed is within 5 % of PyElastica's, else 1.
    """
    p = parser(__doc__)
    p.add_argument("--json", type=Path, default=None, help="also write the JSON to this path")
    args = p.parse_args(argv)
    folder = out_dir(args)
    choice = ModelChoice()
    results = compute(args.fast, choice)
    document = json.dumps({"cases": [r["row"] for r in results]}, indent=1)
    files = {f"{NAME}.md": markdown(results, choice, args.fast).encode(), f"{NAME}.json": document.encode(),
             f"{NAME}.png": figure(results)}
    paths = write_files(files, folder)
    if args.json is not None:
        paths.append(atomic_write_text(os.fspath(args.json), document))
    print(files[f"{NAME}.md"].decode())
    print("wrote " + ", ".join(map(str, paths)))
    return 0 if all(abs(r["row"]["rel_diff"]) <= TOLERANCE for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
