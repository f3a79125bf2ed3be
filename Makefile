# beltsync: `make test` and `make report` each build .venv from pyproject.toml when it is
# missing or older than pyproject.toml, so a fresh machine with Python 3.11 and pip suffices.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: test test-fast fuzz report bench venv clean

venv: $(STAMP)

$(STAMP): pyproject.toml setup.py
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

# pytest-xdist: one worker per core (-n auto), each test file on one worker
# (--dist loadfile: a module's fixtures and compiled structures are made once)
PARALLEL := -n auto --dist loadfile

# headless: the figure tests, examples/ (tests/api/test_examples.py) and the installed
# wheel's commands (tests/test_wheel.py, offline from this environment) run under it
test: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m pytest $(PARALLEL)

# the edit loop: every test but those marked slow (tests/conftest.py: compiled-engine
# runs, subprocesses, long reference runs, PDFs); `make test` still runs them all
test-fast: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m pytest $(PARALLEL) -m "not slow"

# The property-based tests with at least 10,000 generated cases each (the "fuzz"
# Hypothesis profile) instead of the few hundred of `make test`: the loader's
# (tests/diagram/test_properties.py, 12,000) and every subcommand's
# (tests/test_cli_properties.py, 10,488; an hour or more on a 2-core machine).
fuzz: $(STAMP)
	BELTSYNC_HYPOTHESIS_PROFILE=fuzz MPLBACKEND=Agg $(BIN)/python -m pytest \
		tests/diagram/test_properties.py tests/test_cli_properties.py \
		-q -s -p no:cacheprovider --hypothesis-show-statistics

report: $(STAMP)
	$(BIN)/beltsync report -o reports/beltsync-report.pdf

bench: $(STAMP)
	$(BIN)/beltsync bench

clean:
	rm -rf $(VENV) build dist src/*.egg-info .pytest_cache
