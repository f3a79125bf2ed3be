"""The documentation site builds, strictly: every page of docs/ is in the navigation,
every link between pages and every anchor resolves, and the API reference documents
every public name of ``import beltsync`` (``make docs`` runs the same build)."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import beltsync

ROOT = Path(__file__).resolve().parents[1]
# not --quiet: it hides the warnings that --strict counts, and the build passes anyway
MKDOCS = [sys.executable, "-m", "mkdocs", "build", "--strict"]


def build(config: Path, site: Path) -> subprocess.CompletedProcess:
    return subprocess.run([*MKDOCS, "--config-file", str(config), "--site-dir", str(site)],
                          capture_output=True, text=True, cwd=config.parent)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    folder = tmp_path_factory.mktemp("site")
    done = build(ROOT / "mkdocs.yml", folder)
    assert done.returncode == 0, done.stderr
    return folder


def test_every_page_of_docs_is_built(site):
    pages = {path.relative_to(ROOT / "docs").with_suffix(".html")
             for path in (ROOT / "docs").rglob("*.md")}
    built = {path.relative_to(site) for path in site.rglob("*.html")}
    assert pages <= built


def test_the_api_reference_documents_every_public_name(site):
    reference = "".join(path.read_text() for path in (site / "reference").glob("*.html"))
    for name in beltsync.__all__:
        if name in ("__version__", "ENGINES"):      # a string and a tuple: no docstring
            continue
        assert f'id="beltsync.' in reference and f".{name}\"" in reference, name


@pytest.mark.parametrize("broken", ["[a page](no_such_page.md)",
                                    "[an anchor](api.md#no-such-heading)"])
def test_a_broken_link_fails_the_build(tmp_path, broken):
    """The check can fail: the same site with one broken link does not build."""
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    shutil.copy(ROOT / "mkdocs.yml", tmp_path / "mkdocs.yml")
    (tmp_path / "src").symlink_to(ROOT / "src")
    with open(tmp_path / "docs" / "index.md", "a") as page:
        page.write(f"\n{broken}\n")
    done = build(tmp_path / "mkdocs.yml", tmp_path / "site")
    assert done.returncode != 0
    assert "no_such_page.md" in done.stderr or "no-such-heading" in done.stderr
