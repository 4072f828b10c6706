# Developer and CI entry points. `make test` is what .ci/run (and so CI) runs.
PYTHON ?= $(shell command -v python3.11 >/dev/null 2>&1 && echo python3.11 || echo python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.stamp
# bench and its runtime dependencies only: what `make demo` needs (no test extras)
RUNTIME_STAMP := $(VENV)/.stamp-runtime

.PHONY: test wheel-check demo clean

# (Re)build the environment when it is missing or pyproject.toml changed since the last install.
$(RUNTIME_STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e .
	touch $(RUNTIME_STAMP)

# ... and with the test extras (ruff, mypy, pytest, sympy, cluster), for `make test`.
$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP) $(RUNTIME_STAMP)

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy
	$(BIN)/pytest

# The package as users get it: build the wheel (no editable install, no checkout on the path), install it
# into a fresh environment in a temporary directory, and run `bench reproduce` and `bench record` from
# there. Fails if the wheel holds anything but bench, or if a command needs a file outside the package.
wheel-check: $(STAMP)
	@set -eu; tmp=$$(mktemp -d); trap 'rm -rf "$$tmp"' EXIT; \
	rm -rf build; \
	$(BIN)/pip wheel --quiet --no-deps --wheel-dir "$$tmp/dist" .; \
	wheel=$$(ls "$$tmp"/dist/bench-*.whl); \
	$(BIN)/python -c 'import sys, zipfile; top = {n.split("/")[0] for n in zipfile.ZipFile(sys.argv[1]).namelist()}; extra = sorted(t for t in top if t != "bench" and not t.startswith("bench-")); sys.exit(f"wheel holds {extra}" if extra else None)' "$$wheel"; \
	$(PYTHON) -m venv "$$tmp/venv"; \
	"$$tmp/venv/bin/pip" install --quiet "$$wheel"; \
	cd "$$tmp"; \
	env -u PYTHONPATH "$$tmp/venv/bin/python" -c 'import bench, sys; sys.exit(None if bench.__file__.startswith(sys.prefix) else f"bench imported from {bench.__file__}")'; \
	env -u PYTHONPATH "$$tmp/venv/bin/bench" reproduce -o "$$tmp/r"; \
	env -u PYTHONPATH "$$tmp/venv/bin/bench" record --case mistuned -o "$$tmp/m.h5"; \
	test -s "$$tmp/r/summary.md" && test -s "$$tmp/m.h5"; \
	echo "wheel-check: $$(basename "$$wheel") installed and ran bench reproduce and bench record from $$tmp"

demo: $(RUNTIME_STAMP)
	$(BIN)/bench reproduce -o reproduction --overwrite
	$(BIN)/bench cases

clean:
	rm -rf $(VENV) build dist *.egg-info .mypy_cache .ruff_cache .pytest_cache demo reproduction
	find . -name __pycache__ -type d -prune -exec rm -rf {} +

# Regenerate the golden values (tests/golden/*.json, see tools/golden.py); review the diff before committing.
.PHONY: golden
golden: $(STAMP)
	$(BIN)/python -m tools.golden --write
