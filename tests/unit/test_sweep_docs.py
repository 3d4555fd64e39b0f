"""Every code block of docs/sweeps.md runs as printed, each from an empty folder.

Python blocks are executed (``__name__ == "__main__"``) with the folder as the current directory; a block whose
first line is ``# NAME`` is a file of that name (a script or a spec) that another block or the text runs. The TOML
spec runs through the CLI, shortened only by its documented ``--set`` options; the bash block runs with this
interpreter's folder first on PATH. The two SLURM recipes run on this machine with stand-ins for SLURM's commands
(``sbatch`` starts the batch script here, ``scancel`` ends it, ``srun`` is ``mpiexec``) and for the virtual
environment that they activate.
"""
import os
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "sweeps.md"
FENCE = re.compile(r"^```(\w*)\n(.*?)^```$", re.S | re.M)
SHORT = ["--set", "t_end=50", "--set", "speed=0.25"]    # short runs that still pass the change of curvature (t = 40)
FILES = {"gains.toml", "gains_mpi.py", "gains_slurm.py", "gains.sh"}     # each run by a test below
STAND_INS = {
    "sbatch": '#!/bin/bash\n# runs a copy of the batch script here (the caller may delete it), detached in its own '
              'process group\njob="$(dirname "$0")/job-$RANDOM$RANDOM.sh"\ncp "$1" "$job"\n'
              'setsid bash "$job" > "$job.log" 2>&1 < /dev/null &\necho "$!" >> "$(dirname "$0")/jobs"\n'
              'echo "Submitted batch job $!"\n',
    "scancel": '#!/bin/bash\nkill -TERM -- "-$1" 2> /dev/null || true\n',
    "srun": '#!/bin/bash\nexec mpiexec -n "$SLURM_NTASKS" "$@"\n',
}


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


def test_every_block_is_run_by_a_test_below():
    langs = [lang for lang, _, _ in blocks()]
    assert langs and set(langs) <= {"python", "toml", "bash"}, langs
    assert set(files()) == FILES
    unnamed = [(lang, code) for lang, name, code in blocks() if name is None]
    assert {lang for lang, _ in unnamed} == {"python", "bash"} and len(PYTHON) == len(unnamed) - 1 >= 3


def fake_slurm(tmp_path: Path) -> dict:
    """The stand-ins on PATH and a HOME whose ``venvs/floatbeam`` activates this interpreter's environment."""
    bin_dir = tmp_path / "slurm-bin"
    bin_dir.mkdir()
    for name, text in STAND_INS.items():
        (bin_dir / name).write_text(text)
        (bin_dir / name).chmod(0o755)
    activate = tmp_path / "home" / "venvs" / "floatbeam" / "bin" / "activate"
    activate.parent.mkdir(parents=True)
    activate.write_text(f'export PATH="{Path(sys.executable).parent}:$PATH"\n')
    return {"PATH": f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}", "HOME": str(tmp_path / "home"),
            "MPLBACKEND": "Agg"}


def end_jobs(tmp_path: Path) -> None:
    jobs = tmp_path / "slurm-bin" / "jobs"
    for pgid in (jobs.read_text().split() if jobs.exists() else []):
        try:
            os.killpg(int(pgid), 9)
        except ProcessLookupError:
            pass


def need_mpiexec() -> None:
    pytest.importorskip("mpi4py")
    bin_dir = str(Path(sys.executable).parent)
    if shutil.which("mpiexec", path=f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}") is None:
        pytest.skip("no mpiexec (pip install mpich)")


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
    need_mpiexec()
    scripts = [code for lang, name, code in blocks() if lang == "bash" and name is None]
    assert len(scripts) == 1 and "gains_mpi.py" in scripts[0]
    (tmp_path / "gains_mpi.py").write_text(files()["gains_mpi.py"])
    bin_dir = str(Path(sys.executable).parent)
    env = dict(os.environ, PATH=f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}", MPLBACKEND="Agg")
    run = subprocess.run(["bash", "-e", "-c", scripts[0]], cwd=tmp_path, capture_output=True, text=True,
                         timeout=600, env=env)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "'ok': 4" in run.stdout and (tmp_path / "gains.csv").exists()


@pytest.mark.slow
def test_the_sbatch_script_runs_the_spec_with_srun_as_mpiexec(tmp_path):
    need_mpiexec()
    env = dict(os.environ, **fake_slurm(tmp_path), SLURM_NTASKS="3")   # sbatch would say 65 (--ntasks)
    work = tmp_path / "work"
    work.mkdir()
    for name in ("gains.sh", "gains.toml"):
        (work / name).write_text(files()[name])
    run = subprocess.run(["bash", "gains.sh"], cwd=work, capture_output=True, text=True, timeout=900, env=env)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "36 runs in" in run.stdout and "(36 ok, 0 failed, 0 crashed)" in run.stdout
    assert "floatbeam/bin/activate: No such file" not in run.stderr                 # the stand-in venv was used


@pytest.mark.slow
def test_the_dask_jobqueue_script_runs_with_sbatch_starting_the_jobs_here(tmp_path, monkeypatch, capsys):
    pytest.importorskip("dask_jobqueue")
    for key, value in fake_slurm(tmp_path).items():
        monkeypatch.setenv(key, value)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setattr(sys, "argv", ["gains_slurm.py", "4"])       # the script's documented argument: N points
    namespace = {"__name__": "__main__"}

    def too_long(signum, frame):
        raise TimeoutError("the jobqueue sweep did not finish in 600 s (did the stand-in jobs start? see their .log)")

    previous = signal.signal(signal.SIGALRM, too_long)
    signal.alarm(600)
    try:
        exec(compile(files()["gains_slurm.py"], "docs/sweeps.md gains_slurm.py", "exec"), namespace)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
        if "cluster" in namespace:
            namespace["cluster"].close()
        end_jobs(tmp_path)
    assert "#SBATCH -A myproject" in capsys.readouterr().out        # it printed the batch script it submits
    result = namespace["result"]
    assert len(result) == 4 and result.counts()["ok"] == 4 and (work / "gains.png").stat().st_size > 10000
    assert (tmp_path / "slurm-bin" / "jobs").read_text().split()      # the workers came from "sbatch"
