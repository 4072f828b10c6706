# Developer and CI entry points. `make test` is what .ci/run (and so CI) runs.
PYTHON ?= $(shell command -v python3.11 >/dev/null 2>&1 && echo python3.11 || echo python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.stamp

.PHONY: test demo clean

# (Re)build the environment when it is missing or pyproject.toml changed since the last install.
$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy
	$(BIN)/pytest

demo: $(STAMP)
	$(BIN)/bench reproduce -o reproduction --overwrite
	$(BIN)/bench cases

clean:
	rm -rf $(VENV) build dist *.egg-info .mypy_cache .ruff_cache .pytest_cache demo reproduction
	find . -name __pycache__ -type d -prune -exec rm -rf {} +

# Regenerate the golden values (tests/golden/*.json, see tools/golden.py); review the diff before committing.
.PHONY: golden
golden: $(STAMP)
	$(BIN)/python -m tools.golden --write
