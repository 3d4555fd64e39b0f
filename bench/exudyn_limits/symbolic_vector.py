"""Exudyn 1.13.6: recording an expression on a named symbolic Vector of 8 or more entries kills the process.

    python bench/exudyn_limits/symbolic_vector.py          # runs N = 7, 8, 20, each in its own subprocess
    python bench/exudyn_limits/symbolic_vector.py --one N  # the bare reproduction (N >= 8 aborts this process)

Measured with exudyn 1.13.6: N = 7 records; N = 8 and N = 20 abort ("free(): invalid pointer", SIGABRT: exit
code -6 from subprocess, 134 from a shell; N = 20 segfaulted, SIGSEGV, in an earlier run). A symbolic force of any
FFRF body (7 or more coordinates: 6 rigid plus the modes)
needs such a Vector, so symbolic user functions cannot carry the package's loads.
"""

import subprocess
import sys


def one(n: int) -> None:
    """The reproduction: a named symbolic Vector of ``n`` entries, one expression recorded on it."""
    import exudyn as exu

    es = exu.symbolic
    es.SetRecording(True)
    q = es.Vector("q", [0.0] * n)
    y = 2.0 * q[0] + q[n - 1]
    print(f"N = {n}: recorded {y}", flush=True)


def main() -> int:
    if len(sys.argv) == 3 and sys.argv[1] == "--one":
        one(int(sys.argv[2]))
        return 0
    import exudyn as exu

    print(f"exudyn {exu.__version__}")
    for n in (7, 8, 20):
        done = subprocess.run([sys.executable, __file__, "--one", str(n)], capture_output=True, text=True)
        last = (done.stdout + done.stderr).strip().splitlines()
        print(f"N = {n}: exit code {done.returncode}" + (f", last output: {last[-1]}" if last else ""), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
