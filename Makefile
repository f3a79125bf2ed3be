# beltsync: `make test` and `make report` each build .venv from pyproject.toml when it is
# missing or older than pyproject.toml, so a fresh machine with Python 3.11 and pip suffices.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: test test-fast readme fuzz report bench docs venv clean chromium

venv: $(STAMP)

$(STAMP): pyproject.toml setup.py
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

# pytest-xdist: one worker per core (-n auto), each test file on one worker
# (--dist loadfile: a module's fixtures and compiled structures are made once)
PARALLEL := -n auto --dist loadfile

# The view's tests (tests/view/test_browser.py) drive a headless Chromium through
# Playwright: the distribution's package, as Playwright's own browser download may not
# be reachable. Installed here with apt-get where it is missing (as root, or through
# sudo); without it those tests fail, saying so (they are never skipped), and the
# rest of the suite still runs.
CHROMIUM ?= /usr/bin/chromium
chromium:
	@if [ ! -x $(CHROMIUM) ] && command -v apt-get >/dev/null 2>&1; then \
		echo "installing chromium (apt-get) for the browser tests"; \
		SUDO=$$( [ "$$(id -u)" -eq 0 ] || echo sudo ); \
		$$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium \
			>/dev/null || { $$SUDO apt-get update -qq >/dev/null && \
			$$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium \
			>/dev/null; } || \
		echo "could not install chromium: the browser tests will fail, saying so"; \
	fi

# headless: the figure tests, examples/ (tests/api/test_examples.py) and the installed
# wheel's commands (tests/test_wheel.py, offline from this environment) run under it
test: $(STAMP) chromium
	MPLBACKEND=Agg $(BIN)/python -m pytest $(PARALLEL)

# the edit loop: every test but those marked slow (tests/conftest.py: compiled-engine
# runs, subprocesses, long reference runs, PDFs, the browser); `make test` runs them all
test-fast: $(STAMP) chromium
	MPLBACKEND=Agg $(BIN)/python -m pytest $(PARALLEL) -m "not slow"

# README's commands as written, from the wheel installed into a fresh environment with
# an empty compile cache, from an empty folder (tests/test_readme_commands.py): a few
# minutes, so `make test` leaves it out and .ci/run calls it after `make test`
readme: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m pytest --readme tests/test_readme_commands.py -q

# The property-based tests with at least 10,000 generated cases each (the "fuzz"
# Hypothesis profile) instead of the few hundred of `make test`: the loader's
# (tests/diagram/test_properties.py, 12,000), every subcommand's
# (tests/test_cli_properties.py, 10,488; an hour or more on a 2-core machine) and
# those of sweep specs, data files, lookup tables and the API's arguments
# (tests/test_reliability_properties.py, 10,000 each).
fuzz: $(STAMP)
	BELTSYNC_HYPOTHESIS_PROFILE=fuzz MPLBACKEND=Agg $(BIN)/python -m pytest \
		tests/diagram/test_properties.py tests/test_cli_properties.py \
		tests/test_reliability_properties.py \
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
