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
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from beltsync.errors import BeltsyncError, DiagramError

__all__ = ["FilePlaces", "allowed_folders"]


def allowed_folders(folders) -> tuple:
    """`folders` (paths, or None) as resolved folders; each must be an existing folder.

    Raises
    ------
    BeltsyncError
        ``--allow-path DIR: not a folder`` for one that is not.
    TypeError
        `folders` is not a list of paths (a single text is taken as one folder).
    """
    if folders is None:
        return ()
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
    return tuple(out)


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
        Folders the user allowed besides each file's own (resolved).
    """

    folders: dict = field(default_factory=dict)
    allowed: tuple = ()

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
