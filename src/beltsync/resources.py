"""Where beltsync's own data lives: the composite blocks, diagrams and studies.

The repository keeps them at its top level (``blocks/``, ``diagrams/``, ``studies/``);
a wheel ships the same folders as ``beltsync/_data/<kind>`` (``pyproject.toml`` maps
them, nothing is copied by hand). :func:`data_folder` is the one place that knows both:
every other module asks it, never ``Path(__file__).parents[N]``.

Names without a path (``beltsync simulate engagement``, ``beltsync report paper``) are
looked up by :func:`find_diagram` and :func:`find_study`; a composite block's type by
the library path of :func:`library_path`.
"""

from __future__ import annotations

import os
import re
from importlib import resources
from pathlib import Path

from beltsync.errors import DiagramError

__all__ = ["KINDS", "data_folder", "library_path", "packaged_names", "find_diagram",
           "find_study", "is_name", "user_library", "LIBRARY_VARIABLE"]

#: The kinds of data beltsync ships.
KINDS = ("blocks", "diagrams", "studies")

#: Environment variable with more composite-block folders (``os.pathsep`` separated),
#: searched after ``--library`` and before the packaged ``blocks/``.
LIBRARY_VARIABLE = "BELTSYNC_LIBRARY"

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def _checkout_root() -> Path | None:
    """The repository root when beltsync is imported from a source checkout
    (``src/beltsync`` beside ``pyproject.toml``), else None."""
    package = Path(__file__).resolve().parent
    root = package.parent.parent
    if package.parent.name == "src" and (root / "pyproject.toml").is_file():
        return root
    return None


def data_folder(kind: str) -> Path:
    """The folder of `kind` (``"blocks"``, ``"diagrams"`` or ``"studies"``).

    From a source checkout (editable install, ``PYTHONPATH=src``): the repository's
    top-level folder, so edits show at once. From an installed wheel:
    ``beltsync/_data/<kind>`` inside the package.

    Raises
    ------
    ValueError
        For an unknown kind.
    FileNotFoundError
        If the data is missing (a broken installation).
    """
    if kind not in KINDS:
        raise ValueError(f"unknown data kind {kind!r}; expected one of {', '.join(KINDS)}")
    root = _checkout_root()
    if root is not None and (root / kind).is_dir():
        return root / kind
    # a wheel is installed as plain files, so the traversable is a real folder
    folder = Path(str(resources.files("beltsync") / "_data" / kind))
    if not folder.is_dir():
        raise FileNotFoundError(f"beltsync's {kind}/ folder is missing from the "
                                f"installation (looked in {folder})")
    return folder


def is_name(text: str) -> bool:
    """True if `text` is an identifier (a packaged name), not a path."""
    return bool(_NAME.match(text))


def packaged_names(kind: str) -> list[str]:
    """The names of the packaged diagrams (``diagrams/`` and ``diagrams/examples/``) or
    studies, sorted."""
    folder = data_folder(kind)
    files = list(folder.glob("*.yaml"))
    if kind == "diagrams":
        files = [f for f in files + list((folder / "examples").glob("*.yaml"))
                 if _first_key(f) == "diagram"]          # scenarios.yaml is no diagram
    return sorted({f.stem for f in files})


def _first_key(path: Path) -> str | None:
    """The first top-level key of a YAML file (``diagram``, ``scenarios`` ...)."""
    with open(path, encoding="utf-8") as handle:
        for line in handle:
            if line.strip() and not line.lstrip().startswith("#"):
                return line.split(":", 1)[0].strip()
    return None


def _find(kind: str, source, what: str, folders) -> Path:
    path = Path(source)
    text = str(source)
    if path.is_file() or not is_name(text):
        return path         # a path: the loader reports a missing file in its own words
    for folder in folders:
        candidate = folder / f"{text}.yaml"
        if candidate.is_file():
            return candidate
    names = ", ".join(packaged_names(kind)) or "none"
    raise DiagramError(f"no {what} file {text!r} and no packaged {what} of that name "
                       f"(packaged: {names})", file=text)


def find_diagram(source: str | os.PathLike) -> Path:
    """The diagram file `source` names: an existing file, else a packaged diagram
    (``engagement`` -> ``diagrams/engagement.yaml``; ``dc_motor`` ->
    ``diagrams/examples/dc_motor.yaml``). A path that does not exist is returned as
    given, for the loader's "no such file".

    Raises
    ------
    DiagramError
        For a bare name that is neither a file nor a packaged diagram.
    """
    folder = data_folder("diagrams")
    return _find("diagrams", source, "diagram", (folder, folder / "examples"))


def find_study(source: str | os.PathLike | None) -> Path:
    """The study file `source` names (default: the paper's study): an existing file,
    else a packaged study (``paper`` -> ``studies/paper.yaml``)."""
    if source is None:
        source = "paper"
    return _find("studies", source, "study", (data_folder("studies"),))


def library_path(file: str | os.PathLike | None = None, library=None) -> list[Path]:
    """The folders searched for a composite block type, first match wins.

    Parameters
    ----------
    file : path, optional
        The file that uses the type: its folder comes first.
    library : list of path, optional
        Folders given by the user (``--library``). Each must be an existing folder.

    Returns
    -------
    list of Path
        `file`'s folder, the `library` folders, the folders of ``BELTSYNC_LIBRARY``, then
        the packaged ``blocks/``.

    Raises
    ------
    DiagramError
        For a `library` entry (or ``BELTSYNC_LIBRARY`` entry) that is a file or does not
        exist (:func:`user_library`).
    """
    folders = [Path(file).resolve().parent] if file is not None else []
    folders += user_library(library)
    for entry in os.environ.get(LIBRARY_VARIABLE, "").split(os.pathsep):
        if entry.strip():
            folders.append(_library_folder(entry, LIBRARY_VARIABLE))
    folders.append(data_folder("blocks"))
    return folders


def user_library(library) -> list[Path]:
    """The folders of `library` (``--library``), each checked to be an existing folder.

    The one check of a library folder: :func:`library_path`, :func:`beltsync.load`
    and :func:`beltsync.diagram.resolve.load_model` all call it.

    Raises
    ------
    DiagramError
        ``--library: DIR: no such folder`` or ``--library: DIR: is a file, not a
        folder``.
    """
    return [_library_folder(entry, "--library") for entry in library or []]


def _library_folder(entry, where: str) -> Path:
    path = Path(entry)
    if not path.is_dir():
        what = "is a file, not a folder" if path.exists() else "no such folder"
        raise DiagramError(f"{entry}: {what}", file=where)
    return path
