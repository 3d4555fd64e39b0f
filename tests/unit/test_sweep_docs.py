"""Every code block of docs/sweeps.md runs as printed, each from an empty folder.

Python blocks are executed (``__name__ == "__main__"``) with the folder as the current directory; a block whose
first line is ``# NAME`` is a file of that name (a script or a spec) that a later block runs. The TOML spec runs
through the CLI, shortened only by its documented ``--set`` options; the bash block runs with this interpreter's
folder first on PATH. The two SLURM recipes need a cluster and are the only blocks not run (named below).
"""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "sweeps.md"
FENCE = re.compile(r"^```(\w*)\n(.*?)^```$", re.S | re.M)
SHORT = ["--set", "t_end=50", "--set", "speed=0.25"]    # short runs that still pass the change of curvature (t = 40)
NOT_RUN = {"gains_slurm.py": "submits its workers with sbatch", "gains.sh": "is an sbatch script (srun)"}


def blocks():
    """(language, file name or None, code) of every fenced block, in page order."""
    out = []
    for lang, code in FENCE.findall(DOC.read_text()):
        lines = code.splitlines()
        first = next((line for line in lines if not line.startswith("#!")), "")
        match = re.match(r"#\s*([\w.-]+\.(?:py|toml|sh))\b", first)
        out.append((lang, match.group(1) if match else None, code))
    return out


def files():
    return {name: code for _, name, code in blocks() if name is not None}


def run_cli(args, cwd):
    return subprocess.run([sys.executable, "-m", "exu_floatbeam.cli", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=900, env=dict(os.environ, MPLBACKEND="Agg"))


def test_every_block_has_a_language_and_only_the_slurm_recipes_are_not_run():
    langs = [lang for lang, _, _ in blocks()]
    assert langs and set(langs) <= {"python", "toml", "bash"}, langs
    assert set(NOT_RUN) <= set(files())
    runnable = [b for b in blocks() if b[1] not in NOT_RUN]
    assert len(runnable) == len(blocks()) - len(NOT_RUN) >= 6


PYTHON = [code for lang, name, code in blocks() if lang == "python" and name is None]


@pytest.mark.slow
@pytest.mark.parametrize("index", range(len(PYTHON)))
def test_python_block_runs_from_an_empty_folder(index, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__main__"}
    exec(compile(PYTHON[index], f"docs/sweeps.md python block {index}", "exec"), namespace)
    result = namespace.get("result")
    if result is not None:                      # a block that ran a sweep: every run ok, the export written
        assert len(result) > 0 and result.counts()["ok"] == len(result)
        assert result.path is not None and result.path.exists()


@pytest.mark.slow
def test_the_spec_runs_through_the_cli(tmp_path):
    (tmp_path / "gains.toml").write_text(files()["gains.toml"])
    run = run_cli(["sweep", "gains.toml", *SHORT], tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "36 runs in results/gains.csv (36 ok, 0 failed, 0 crashed)" in run.stdout.replace(str(tmp_path) + "/", "")
    assert (tmp_path / "results" / "gains.png").stat().st_size > 10000
    assert len(list((tmp_path / "results" / "gains.runs").glob("*.json"))) == 36 + 1    # records and the plan


@pytest.mark.slow
def test_the_bash_block_runs_the_mpi_script(tmp_path):
    pytest.importorskip("mpi4py")
    bin_dir = str(Path(sys.executable).parent)
    if shutil.which("mpiexec", path=f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}") is None:
        pytest.skip("no mpiexec (pip install mpich)")
    scripts = [code for lang, name, code in blocks() if lang == "bash" and name not in NOT_RUN]
    assert len(scripts) == 1 and "gains_mpi.py" in scripts[0]
    (tmp_path / "gains_mpi.py").write_text(files()["gains_mpi.py"])
    env = dict(os.environ, PATH=f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}", MPLBACKEND="Agg")
    run = subprocess.run(["bash", "-e", "-c", scripts[0]], cwd=tmp_path, capture_output=True, text=True,
                         timeout=600, env=env)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "'ok': 4" in run.stdout and (tmp_path / "gains.csv").exists()
