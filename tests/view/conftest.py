"""Fixtures of the view's tests: the small test diagram's run, and one headless
Chromium for the whole session, driven by Playwright.

The browser is the distribution's (``/usr/bin/chromium``; ``make test`` installs it
with apt-get where it is missing, as Playwright's own download may not be
reachable). Without it the browser tests FAIL with a message saying how to install
it; they are never skipped, so a CI run cannot pass without running them.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data"
#: The browser the tests drive (Debian's package; BELTSYNC_CHROMIUM overrides).
CHROMIUM = os.environ.get("BELTSYNC_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run"]


@pytest.fixture(scope="session")
def loop_model():
    """tests/view/data/view_loop.yaml, loaded (a composite inside a composite)."""
    import beltsync
    return beltsync.load(DATA / "view_loop.yaml")


@pytest.fixture(scope="session")
def loop_result(loop_model):
    """Its run on the python engine (201 rows: no compile)."""
    return loop_model.simulate(engine="python")


@pytest.fixture(scope="session")
def loop_page(loop_result, tmp_path_factory):
    """The view of the run, written to a file."""
    path = tmp_path_factory.mktemp("view") / "view_loop.html"
    loop_result.view().save(path)
    return path


@pytest.fixture(scope="session")
def browser_context():
    """A headless Chromium (an empty profile of its own) for the session."""
    if not (os.path.isfile(CHROMIUM) and os.access(CHROMIUM, os.X_OK)):
        pytest.fail(f"the browser tests need Chromium at {CHROMIUM} (Debian: "
                    "apt-get install -y chromium; `make test` installs it), or "
                    "BELTSYNC_CHROMIUM=/path/to/chromium", pytrace=False)
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.fail("the browser tests need the playwright package (pip install "
                    "-e '.[test]')", pytrace=False)
    profile = tempfile.mkdtemp(prefix="beltsync-chromium-")
    with sync_playwright() as driver:
        context = driver.chromium.launch_persistent_context(
            profile, executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS,
            viewport={"width": 1280, "height": 900})
        try:
            yield context
        finally:
            context.close()
            shutil.rmtree(profile, ignore_errors=True)


class Page:
    """A browser tab and every console message and page error it gave."""

    def __init__(self, context):
        self.tab = context.new_page()
        self.problems = []
        self.tab.on("console", lambda m: self.problems.append(f"console.{m.type}: {m.text}")
                    if m.type in ("error", "warning") else None)
        self.tab.on("pageerror", lambda e: self.problems.append(f"page error: {e}"))

    def close(self):
        self.tab.close()


@pytest.fixture
def browser_page(browser_context):
    page = Page(browser_context)
    yield page
    page.close()
