"""Validation scripts of exu_floatbeam: each computes a table or figure that docs/validation.md reports.

Run one from the repository root with the project's environment, e.g.::

    .venv/bin/python -m validation.modes_table              # writes results/validation/modes_table.md
    .venv/bin/python -m validation.modes_table --publish    # updates the tracked validation/out/modes_table.md

Every script exposes ``compute(fast=False)`` and ``main(argv=None)``; the test
suite runs ``compute(fast=True)`` of each (tests/test_validation_smoke.py), and
``--fast`` runs it from the command line. What the scripts share is in
``validation/_lib/``.
"""
