"""The command line as a user's shell sees it: exit codes, one-line errors before any work, Ctrl-C, --version."""
import os
import re
import shutil
import subprocess
import sys
import time

import pytest

import exu_floatbeam as fb

CLI = [sys.executable, "-m", "exu_floatbeam.cli"]


def _run(args, cwd=None, timeout=60, prefix=()):
    start = time.perf_counter()
    r = subprocess.run([*prefix, *CLI, *args], capture_output=True, text=True, cwd=cwd, timeout=timeout)
    return r, time.perf_counter() - start


def test_version_and_help():
    r, _ = _run(["--version"])
    assert r.returncode == 0 and r.stdout.strip() == f"exu-floatbeam {fb.__version__}"
    r, _ = _run(["--help"])
    assert r.returncode == 0 and "exu-floatbeam paper" in r.stdout and "exu-floatbeam sweep" in r.stdout
    assert "``" not in r.stdout and ":func:" not in r.stdout


def test_an_output_path_that_is_a_file_fails_at_once(tmp_path):
    target = tmp_path / "taken"
    target.write_text("mine")
    r, took = _run(["paper", "--out", str(target)])
    assert r.returncode == 2 and took < 20, (r.returncode, took)
    assert "Traceback" not in r.stderr and "it exists and is not a folder" in r.stderr
    assert target.read_text() == "mine"


# root writes into read-only folders; drop the capability that allows it, as an ordinary user would be
_UNPRIVILEGED = (("setpriv", "--bounding-set=-dac_override,-dac_read_search") if os.geteuid() == 0 else ())


@pytest.mark.skipif(os.geteuid() == 0 and shutil.which("setpriv") is None, reason="needs setpriv as root")
def test_a_read_only_output_folder_fails_at_once(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        r, took = _run(["paper", "--out", str(locked / "x")], prefix=_UNPRIVILEGED)
        assert r.returncode == 2 and took < 20 and "Traceback" not in r.stderr, (r.returncode, took, r.stderr)
        assert "cannot write into" in r.stderr and "Permission denied" in r.stderr
        # the default output folder results/paper from a read-only current folder
        r, took = _run(["paper"], cwd=locked, prefix=_UNPRIVILEGED)
        assert r.returncode == 2 and took < 20 and "Traceback" not in r.stderr, (r.returncode, took, r.stderr)
        assert "results/paper" in r.stderr
    finally:
        locked.chmod(0o755)


# Ctrl-C at t = 20 of the run, however fast the machine: the progress callback sends SIGINT to its own process
# (the default SIGINT handler first: a suite started as a background job inherits SIGINT ignored)
_INTERRUPT_AT_20 = """
import os, signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)
import exu_floatbeam.cli as cli
real = cli.ProgressPrinter.__call__
def call(self, t):
    if t >= 20.0 and not getattr(self, "sent", False):
        self.sent = True
        os.kill(os.getpid(), signal.SIGINT)
    real(self, t)
cli.ProgressPrinter.__call__ = call
sys.exit(cli.main(sys.argv[1:]))
"""


@pytest.mark.parametrize("engine", ["galerkin", "exudyn"])
def test_ctrl_c_ends_with_the_time_reached_and_code_130(tmp_path, engine):
    r = subprocess.run([sys.executable, "-c", _INTERRUPT_AT_20, "paper", "--deformation", "dynamic", "--engine",
                        engine, "--out", str(tmp_path)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 130, r.stderr
    assert re.search(r"interrupted at t = (19\.\d|2\d)", r.stderr) and "Traceback" not in r.stderr, r.stderr
    assert not any(tmp_path.iterdir())            # nothing half-written
