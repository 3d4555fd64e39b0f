"""The table of which model variants each engine runs, generated from the engines' own declarations.

Each engine declares once what it supports (:data:`exu_floatbeam.galerkin.SUPPORTED_VARIANTS`, its compiled
kernels :data:`exu_floatbeam.kernels.COMPILED_VARIANTS`, :data:`exu_floatbeam.exudyn_model.SUPPORTED_VARIANTS`);
this module turns the three declarations into the Markdown table of ``docs/variants.md``::

    python -m exu_floatbeam.variant_table --write docs/variants.md

``tests/unit/test_variant_table.py`` fails when the file differs from what the declarations give.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ._io import atomic_write_text
from .model.basis import BasisFamily
from .model.deformation import Deformation
from .model.elastic import ElasticLaw
from .model.head import HeadFeedback
from .model.shape import ShapeFeedback
from .model.target import OrientationTarget
from .variant_choices import ON_OFF_FIELDS, USER_DEFINED, VARIANT_OBJECT_FIELDS

FAMILIES = {"deformation": Deformation, "head_feedback": HeadFeedback, "shape_feedback": ShapeFeedback,
            "basis": BasisFamily, "elastic": ElasticLaw, "orientation_target": OrientationTarget}
EXTRA_CHOICES = {"basis": ("custom",)}          # a Basis object given directly (model.basis.GivenBasis)
COLUMNS = ("standalone (numpy)", "standalone (compiled)", "Exudyn")
HEADER = """# Variants by engine

Which choice of each `Scenario` field each engine runs. Generated from the engines' declarations
(`exu_floatbeam.galerkin.SUPPORTED_VARIANTS`, `exu_floatbeam.kernels.COMPILED_VARIANTS`,
`exu_floatbeam.exudyn_model.SUPPORTED_VARIANTS`) by `python -m exu_floatbeam.variant_table --write docs/variants.md`;
do not edit by hand (`tests/unit/test_variant_table.py` fails when this page is stale). "user-defined" is a
variant class of your own (a subclass of the family's base); the standalone engine runs what its compiled kernels
do not cover on the numpy path, with a `PerformanceWarning` naming it: besides the "no" below, a substrate without
a closed form (`SplineCurve`, a user's `Curve`).
"""


def declarations() -> dict[str, dict[str, tuple[str, ...]]]:
    """The three declarations, by column of :data:`COLUMNS`.

    Returns
    -------
    dict of str to dict
        Column name to the declaration (Scenario field to the supported choice names).
    """
    from .exudyn_model.supported import SUPPORTED_VARIANTS as exudyn
    from .galerkin import SUPPORTED_VARIANTS as standalone
    from .kernels import COMPILED_VARIANTS as compiled

    return dict(zip(COLUMNS, (standalone, compiled, exudyn)))


def choices(field: str) -> tuple[str, ...]:
    """Every choice of ``field``: the package's registered variants (and a user's), or ``"off"``/``"on"``.

    Parameters
    ----------
    field : str
        A field of :data:`~exu_floatbeam.variant_choices.VARIANT_OBJECT_FIELDS` or
        :data:`~exu_floatbeam.variant_choices.ON_OFF_FIELDS`.

    Returns
    -------
    tuple of str
    """
    if field in ON_OFF_FIELDS:
        return ("off", "on")
    family = FAMILIES[field]
    own = tuple(n for n in family.names() if family._registry[n].__module__.startswith("exu_floatbeam."))
    return (*own, *EXTRA_CHOICES.get(field, ()), USER_DEFINED)


def markdown() -> str:
    """``docs/variants.md``: one row per field and choice, a column per engine.

    Returns
    -------
    str
    """
    decl = declarations()
    lines = [HEADER, f"| field | choice | {' | '.join(COLUMNS)} |", "|---|---|" + "---|" * len(COLUMNS)]
    for field in (*VARIANT_OBJECT_FIELDS, *ON_OFF_FIELDS):
        for choice in choices(field):
            marks = ["yes" if choice in decl[column][field] else "no" for column in COLUMNS]
            lines.append(f"| `{field}` | `{choice}` | {' | '.join(marks)} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    """Print the table, or write it (``--write PATH``).

    Parameters
    ----------
    argv : list of str, optional

    Returns
    -------
    int
        The exit status.
    """
    parser = argparse.ArgumentParser(prog="python -m exu_floatbeam.variant_table", description=__doc__.split("\n")[0])
    parser.add_argument("--write", metavar="PATH", help="write the table to PATH (atomically) instead of printing it")
    args = parser.parse_args(argv)
    text = markdown()
    if args.write:
        atomic_write_text(Path(args.write), text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
