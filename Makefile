# Two commands for a fresh machine: `make demo` and `make test`.
# Both create .venv on first use and are no-ops for set-up afterwards.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
# CPU build by default; users with a GPU: make demo TORCH_SPEC="torch==2.13.0 --index-url ..."
TORCH_SPEC ?= torch==2.13.0
STAMP := $(VENV)/.hmrl-installed

.PHONY: demo test test-slow test-all lint docs-check bench clean

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q $(TORCH_SPEC)
	$(PY) -m pip install -q -e ".[dev]"
	@touch $(STAMP)

demo: $(STAMP)
	$(PY) -m hmrl.demo

test: $(STAMP)
	$(PY) -m pytest -q

# the slow tests outside tests/test_docs.py (docs-check runs those): CI runs them too
test-slow: $(STAMP)
	$(PY) -m pytest -q -m slow --ignore=tests/test_docs.py

test-all: $(STAMP)
	$(PY) -m pytest -q -m ""

lint: $(STAMP)
	$(PY) -m ruff check hmrl scripts tests

docs-check: $(STAMP)
	$(PY) -m pytest -q -m "" tests/test_docs.py

bench: $(STAMP)
	$(PY) scripts/bench_env.py

clean:
	rm -rf $(VENV) outputs multirun runs
