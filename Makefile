# The README's two commands: `make paper` and `make test`. Each sets up .venv itself.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.exu_floatbeam-installed
OUT ?= results/paper

.PHONY: paper test bench clean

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

bench: $(STAMP)
	@for script in bench/bench_*.py; do echo "== $$script"; MPLBACKEND=Agg $(PY) $$script || exit 1; done

clean:
	rm -rf $(VENV) results .pytest_cache .hypothesis .ruff_cache *.egg-info build
