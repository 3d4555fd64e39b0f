"""Every code block of README.md and docs/*.md runs as printed, each in a fresh empty folder.

A page's fenced blocks are picked up by their language: ``python`` blocks run as a script (``python block.py``),
``bash`` blocks with ``bash -e``, each in a new temporary folder with this interpreter's environment first on
the PATH (as after ``source .venv/bin/activate``) and the Agg backend; they must exit 0, print no traceback and
no Exudyn warning about friction. A block whose first line is ``# NAME.py``, ``# NAME.toml``, ``# NAME.sh`` or
``# NAME.csv`` is a file of that name: it is written into the folder of every block of its page, and some block
of the page must use it. Blocks that only show output or the commands of other tools say so by their language
(``text``, ``console``, ...); a block without a language is an error. Inputs come with the package (its example
curve, ``exu_floatbeam/data/path.csv``), never from the checkout. Pages with a test of their own
(``OWN_TESTS``) are run there; new pages are picked up here by themselves.
"""
import functools
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
OWN_TESTS = {"docs/sweeps.md": "tests/unit/test_sweep_docs.py"}     # runs every block of that page itself
FENCE = re.compile(r"^```([^\n`]*)\n(.*?)^```[ \t]*$", re.S | re.M)
RUN = {"python", "bash"}
FILE = re.compile(r"#\s*([\w.-]+\.(?:py|toml|sh|csv))\b")
FORBIDDEN = ("Traceback (most recent call last)", "will not work as intended")
TIMEOUT = 900


def _page_name(page: Path) -> str:
    return str(page.relative_to(ROOT))


def blocks(page: Path):
    """``(language, file name or None, code, line)`` of every fenced block of ``page``."""
    text = page.read_text()
    out = []
    for match in FENCE.finditer(text):
        lang, code = match.group(1).strip(), match.group(2)
        first = next((line for line in code.splitlines() if not line.startswith("#!")), "")
        named = FILE.match(first)
        out.append((lang, named.group(1) if named else None, code, text[:match.start()].count("\n") + 1))
    return out


def runnable():
    cases = []
    for page in PAGES:
        if _page_name(page) in OWN_TESTS:
            continue
        for lang, name, code, line in blocks(page):
            if lang in RUN and name is None:
                cases.append(pytest.param(page, lang, code, id=f"{_page_name(page)}:{line}"))
    return cases


def test_every_block_says_its_language_and_every_file_block_is_used():
    for page in PAGES:
        found = blocks(page)
        unnamed = [line for lang, _, _, line in found if not lang]
        assert not unnamed, f"{_page_name(page)}: blocks without a language at lines {unnamed}"
        for lang, name, _, line in found:
            if lang == "toml":
                assert name is not None, f"{_page_name(page)}:{line}: a toml block is a file (# NAME.toml)"
            if name is not None and _page_name(page) not in OWN_TESTS:
                users = [c for _, n, c, _ in found if n is None and name in c]
                assert users, f"{_page_name(page)}:{line}: no block of the page uses the file {name}"
    for page, test in OWN_TESTS.items():
        assert (ROOT / page).exists() and (ROOT / test).exists(), (page, test)
    assert len(runnable()) >= 5


def _environment() -> dict:
    bin_dir = str(Path(sys.executable).parent)
    env = dict(os.environ, MPLBACKEND="Agg", PATH=f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}")
    env.pop("PYTHONPATH", None)          # the installed package, as a user has it
    if not _installed_is_this_checkout():  # (a worktree beside the checkout the environment was installed from)
        env["PYTHONPATH"] = str(ROOT)
    return env


@functools.lru_cache(maxsize=1)
def _installed_is_this_checkout() -> bool:
    probe = subprocess.run([sys.executable, "-c", "import exu_floatbeam; print(exu_floatbeam.__file__)"],
                           capture_output=True, text=True, cwd="/", env={k: v for k, v in os.environ.items()
                                                                           if k != "PYTHONPATH"})
    return probe.returncode == 0 and probe.stdout.strip().startswith(str(ROOT))


@pytest.mark.slow
@pytest.mark.parametrize("page, lang, code", runnable())
def test_the_block_runs_as_printed_from_an_empty_folder(page, lang, code, tmp_path):
    for _, name, text, _ in blocks(page):
        if name is not None:
            (tmp_path / name).write_text(text)
    script = tmp_path / ("block.py" if lang == "python" else "block.sh")
    script.write_text(code)
    command = [sys.executable, script.name] if lang == "python" else ["bash", "-e", script.name]
    run = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=TIMEOUT, env=_environment())
    output = run.stdout + run.stderr
    assert run.returncode == 0, output[-3000:]
    for text in FORBIDDEN:
        assert text not in output, output[-3000:]
