"""Free-free Timoshenko bending frequencies: analytic vs FE vs Euler-Bernoulli, as a markdown table.

    .venv/bin/python -m validation.modes_table [--publish]   # writes modes_table.md (2 s)
"""

from __future__ import annotations

import numpy as np

from exu_floatbeam import BeamParameters, bending_frequencies
from exu_floatbeam.model.fe import fe_bending_frequencies
from exu_floatbeam.model.modes import euler_bernoulli_roots
from validation._lib.publish import table_main

ALPHA1 = 3.12


def compute(fast: bool = False) -> dict:
    """Frequencies for slenderness l/r in (10, 20, 50, 100) (fast: 10 and 100, 3 modes)."""
    slenderness = (10, 100) if fast else (10, 20, 50, 100)
    n = 3 if fast else 5
    rows = []
    for sl in slenderness:
        beam = BeamParameters.nondimensional(alpha1=ALPHA1, alpha2=1.0 / sl ** 2)
        analytic = bending_frequencies(beam, n)
        fe = fe_bending_frequencies(beam.alpha1, beam.alpha2, n)
        eb = euler_bernoulli_roots(n) ** 2 * np.sqrt(beam.alpha1 * beam.alpha2)
        rows.append({"slenderness": sl, "cut_off": 1.0 / np.sqrt(beam.alpha2), "analytic": analytic, "fe": fe,
                     "euler_bernoulli": eb, "max_rel_fe": float(np.max(np.abs(fe / analytic - 1.0)))})
    return {"alpha1": ALPHA1, "n": n, "rows": rows}


def markdown(result: dict) -> str:
    lines = [f"# Free-free Timoshenko bending frequencies (alpha1 = {result['alpha1']}, units 1/t_bar)", "",
             "analytic: roots of the frequency equation (exu_floatbeam.model.modes); FE: linear elements, reduced "
             "shear integration, Richardson-extrapolated over 400/800/1600 elements (exu_floatbeam.model.fe); "
             "EB: Euler-Bernoulli a_k^2 sqrt(alpha1 alpha2). * marks modes above the cut-off 1/sqrt(alpha2).", "",
             "| l/r | mode | analytic | FE | rel. diff | Euler-Bernoulli |", "|---|---|---|---|---|---|"]
    for row in result["rows"]:
        for k, (a, f, e) in enumerate(zip(row["analytic"], row["fe"], row["euler_bernoulli"]), start=1):
            star = "*" if a > row["cut_off"] else ""
            lines.append(f"| {row['slenderness']} | {k} | {a:.10f}{star} | {f:.10f} | {abs(f / a - 1):.1e} | {e:.6f} |")
    worst = max(r["max_rel_fe"] for r in result["rows"])
    lines += ["", f"Largest relative analytic/FE difference: {worst:.1e}.", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    """Command line: ``--fast``, ``--out DIR`` or ``--publish``; writes ``modes_table.md``."""
    return table_main("modes_table.md", compute, markdown, __doc__, argv)


if __name__ == "__main__":
    raise SystemExit(main())
