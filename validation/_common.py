"""Shared parts of the validation scripts: the output folder, atomic writes, the print/write tail."""

from __future__ import annotations

import argparse
from pathlib import Path

from exu_floatbeam._io import atomic_write_bytes, check_output_folder

ROOT = Path(__file__).resolve().parents[1]
OUT = Path(__file__).resolve().parent / "out"          # the published, tracked results
SCRATCH = ROOT / "results" / "validation"              # default of a run (ignored by git)


def parser(description: str | None) -> argparse.ArgumentParser:
    """An argument parser with the common ``--out`` and ``--publish`` options.

    Parameters
    ----------
    description : str

    Returns
    -------
    argparse.ArgumentParser
    """
    p = argparse.ArgumentParser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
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


def write_text(name: str, text: str, out_dir=None) -> Path:
    """Write ``text`` atomically to ``out_dir / name`` (default the scratch folder).

    Parameters
    ----------
    name : str
    text : str
    out_dir : path, optional

    Returns
    -------
    pathlib.Path
    """
    out = check_output_folder(out_dir if out_dir is not None else SCRATCH)
    return atomic_write_bytes(out / name, text.encode())


def report(tables: dict[str, str], out_dir: Path) -> list[Path]:
    """The scripts' common tail: print each table, write it to ``out_dir / name``, print the paths.

    Parameters
    ----------
    tables : dict
        File name -> markdown text.
    out_dir : pathlib.Path

    Returns
    -------
    list of pathlib.Path
    """
    paths = []
    for name, text in tables.items():
        print(text)
        paths.append(write_text(name, text, out_dir))
    print("wrote " + ", ".join(map(str, paths)))
    return paths
