# The README's commands: `make paper`, `make test` (the whole suite) and `make test-fast` (the tests not marked
# slow: under a minute, every module touched). Each sets up .venv itself.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.exu_floatbeam-installed
OUT ?= results/paper

.PHONY: paper test test-fast bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	MPLBACKEND=Agg $(PY) -m exu_floatbeam.cli warm-up
	touch $(STAMP)

paper: $(STAMP)
	MPLBACKEND=Agg $(PY) -m exu_floatbeam.cli paper --out $(OUT)

test: $(STAMP)
	MPLBACKEND=Agg $(PY) -m pytest -q

test-fast: $(STAMP)
	MPLBACKEND=Agg $(PY) -m pytest -q -m "not slow"

bench: $(STAMP)
	@for script in bench/bench_*.py; do echo "== $$script"; MPLBACKEND=Agg $(PY) $$script || exit 1; done

clean:
	rm -rf $(VENV) results .pytest_cache .hypothesis .ruff_cache *.egg-info build
