# beltsync: `make test` and `make report` each build .venv from pyproject.toml when it is
# missing or older than pyproject.toml, so a fresh machine with Python 3.11 and pip suffices.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: test fuzz report bench docs venv clean

venv: $(STAMP)

$(STAMP): pyproject.toml setup.py
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

# headless: the figure tests, examples/ (tests/api/test_examples.py) and the installed
# wheel's commands (tests/test_wheel.py, offline from this environment) run under it
test: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m pytest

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

# The documentation site (mkdocs.yml): docs/ and the API reference from the docstrings,
# into site/; strict, so a broken link or reference fails (tests/test_docs.py too)
docs: $(STAMP)
	$(BIN)/mkdocs build --strict --site-dir site

bench: $(STAMP)
	$(BIN)/beltsync bench

clean:
	rm -rf $(VENV) build dist site src/*.egg-info .pytest_cache
