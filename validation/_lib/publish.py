"""Where the validation scripts write, and how: the output folder, the command line, atomic writes.

A run writes into ``results/validation/`` (ignored by git) unless given ``--out DIR``; ``--publish`` writes
into the tracked ``validation/out/`` instead, the folder that docs/validation.md cites.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from exu_floatbeam._io import atomic_write_bytes, check_output_folder

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "validation" / "out"                      # the published, tracked results
SCRATCH = ROOT / "results" / "validation"              # default of a run (ignored by git)


class _Parser(argparse.ArgumentParser):
    """Refuses ``--fast`` with ``--publish``: the tracked results are full runs."""

    def parse_args(self, args=None, namespace=None):
        parsed = super().parse_args(args, namespace)
        if parsed.fast and parsed.publish:
            self.error("--fast runs are not published: drop --fast, or write them with --out DIR")
        return parsed


def parser(description: str | None) -> argparse.ArgumentParser:
    """An argument parser with the common ``--fast``, ``--out`` and ``--publish`` options.

    Parameters
    ----------
    description : str

    Returns
    -------
    argparse.ArgumentParser
    """
    p = _Parser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fast", action="store_true", help="the smoke test's short version (what compute(fast=True) runs)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--out", type=Path, default=None, help=f"output folder (default {SCRATCH.relative_to(ROOT)})")
    where.add_argument("--publish", action="store_true", help=f"write into the tracked {OUT.relative_to(ROOT)}")
    return p


def out_dir(args) -> Path:
    """The output folder the parsed ``args`` ask for (checked writable).

    Parameters
    ----------
    args : argparse.Namespace
        From :func:`parser`.

    Returns
    -------
    pathlib.Path
    """
    return check_output_folder(OUT if args.publish else (args.out or SCRATCH))


def write_files(files: dict[str, bytes], folder: Path) -> list[Path]:
    """Write each ``name: content`` of ``files`` atomically into ``folder`` (names may contain a subfolder).

    Parameters
    ----------
    files : dict of str to bytes
    folder : pathlib.Path

    Returns
    -------
    list of pathlib.Path
    """
    paths = []
    for name, data in files.items():
        target = Path(folder) / name
        paths.append(atomic_write_bytes(check_output_folder(target.parent) / target.name, data))
    return paths


def report(tables: dict[str, str], folder: Path) -> list[Path]:
    """The scripts' common tail: print each markdown table, write it to ``folder / name``, print the paths.

    Parameters
    ----------
    tables : dict of str to str
        File name -> markdown text.
    folder : pathlib.Path

    Returns
    -------
    list of pathlib.Path
    """
    for text in tables.values():
        print(text)
    paths = write_files({name: text.encode() for name, text in tables.items()}, folder)
    print("wrote " + ", ".join(map(str, paths)))
    return paths


def table_main(name: str, compute, markdown, description: str, argv=None) -> int:
    """The command line of a script whose result is one markdown table ``name``: ``--fast``, ``--out``, ``--publish``.

    Parameters
    ----------
    name : str
        File name of the table, e.g. ``"modes_table.md"``.
    compute : callable
        ``compute(fast=...) -> result``.
    markdown : callable
        ``markdown(result) -> str``.
    description : str
        The script's docstring (``--help``).
    argv : list of str, optional

    Returns
    -------
    int
        The exit status, 0.
    """
    args = parser(description).parse_args(argv)
    report({name: markdown(compute(fast=args.fast))}, out_dir(args))
    return 0
