"""Which files a diagram may read: data files (``file`` parameters, as ``from_data``'s)
resolved and kept inside the folders the user trusts.

A diagram may come from someone else; it must not read the user's other files. A
relative name is taken from the folder of the YAML file that writes it (a composite's
name from the composite's folder; a diagram given to the API as text from the folder
given for it, by default the working folder; a ``--set`` value from the working
folder). The name, with every symbolic link followed, must then lie inside that folder,
or inside a folder the user allowed (``--allow-path DIR``, the API's ``allow_paths``);
an absolute name or ``..`` leading outside is refused, naming the option that allows
it. What is read of an accepted file, and its size limit, is
:func:`beltsync.primitives.data.read_series`'s.

The commands that run studies (``report``, ``reproduce``, ``capture``) load their
diagrams in many places, in this process and in the worker processes they start: their
``--allow-path`` folders hold for the whole command through :func:`allowing` (the
environment variable :data:`ALLOWED_ENV`, which the workers inherit), and every load
made meanwhile allows them as if given to it.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from beltsync.errors import BeltsyncError, DiagramError

__all__ = ["FilePlaces", "allowed_folders", "allowing", "ALLOWED_ENV"]

#: The folders :func:`allowing` allows for its duration (absolute, os.pathsep between).
ALLOWED_ENV = "BELTSYNC_ALLOWED_FOLDERS"


def _allowed_now() -> tuple:
    """The folders :func:`allowing` allows at the moment (none outside it)."""
    text = os.environ.get(ALLOWED_ENV, "")
    return tuple(Path(folder) for folder in text.split(os.pathsep) if folder)


def allowed_folders(folders) -> tuple:
    """`folders` (paths, or None) as resolved folders; each must be an existing folder.
    Those :func:`allowing` allows at the moment follow them.

    Raises
    ------
    BeltsyncError
        ``--allow-path DIR: not a folder`` for one that is not.
    TypeError
        `folders` is not a list of paths (a single text is taken as one folder).
    """
    if folders is None:
        return _allowed_now()
    if isinstance(folders, (str, Path)):
        folders = [folders]
    try:
        folders = list(folders)
    except TypeError:
        raise TypeError(f"allow_paths must be a list of folders (str or Path), got "
                        f"{type(folders).__name__}") from None
    out = []
    for folder in folders:
        if not isinstance(folder, (str, Path)):
            raise TypeError(f"allow_paths must be a list of folders (str or Path); an "
                            f"item is {type(folder).__name__}")
        path = Path(folder).expanduser()
        if not path.is_dir():
            raise BeltsyncError(f"--allow-path {folder}: not a folder")
        out.append(path.resolve())
    return tuple(out) + _allowed_now()


@contextmanager
def allowing(folders):
    """Allow `folders` (``--allow-path``) to every diagram load made in this process,
    and in the processes it starts, until the block ends (see the module docstring).

    Raises
    ------
    BeltsyncError
        ``--allow-path DIR: not a folder`` (:func:`allowed_folders`).
    """
    added = [str(f) for f in allowed_folders(folders) if f not in _allowed_now()]
    if not added:
        yield
        return
    before = os.environ.get(ALLOWED_ENV)
    os.environ[ALLOWED_ENV] = os.pathsep.join([*filter(None, [before]), *added])
    try:
        yield
    finally:
        if before is None:
            os.environ.pop(ALLOWED_ENV, None)
        else:
            os.environ[ALLOWED_ENV] = before


@dataclass
class FilePlaces:
    """Where a model's relative file names are taken from, and which folders its files
    may be in.

    Attributes
    ----------
    folders : dict
        ``{file: folder}``: a file whose relative names are taken from another folder
        than its own (a diagram given as text).
    allowed : tuple of Path
        Folders the user allowed besides each file's own (resolved; default those
        :func:`allowing` allows at the moment).
    """

    folders: dict = field(default_factory=dict)
    allowed: tuple = field(default_factory=_allowed_now)

    def folder_of(self, written_in: str) -> Path:
        """The folder the relative names written in `written_in` are taken from
        (``"--set"``: the working folder)."""
        if written_in == "--set":
            return Path.cwd().resolve()
        return Path(self.folders.get(written_in) or Path(written_in).resolve().parent)

    def place(self, value: str, written_in: str, *, file: str, line: int | None,
              field: str) -> str:
        """`value` (a file name written in `written_in`) as an absolute path inside the
        folder of `written_in` or an allowed folder.

        Raises
        ------
        DiagramError
            At `file`, `line`, `field`: the name leads outside those folders.
        """
        folder = self.folder_of(written_in)
        path = folder / Path(value).expanduser()
        try:
            real = path.resolve()
        except (OSError, RuntimeError) as error:    # a symbolic link loop
            raise DiagramError(f"data file {value!r}: cannot resolve it "
                               f"({type(error).__name__})", file=file, line=line,
                               field=field) from None
        roots = (folder.resolve(),) + tuple(self.allowed)
        if not any(real == root or real.is_relative_to(root) for root in roots):
            raise DiagramError(f"data file {value!r} is outside the folder {folder} of "
                               "the file that names it (a diagram reads only files "
                               "there); allow its folder with --allow-path DIR (the "
                               "API: allow_paths=[DIR])", file=file, line=line,
                               field=field)
        return str(real)
