"""Docstrings against the code they document (after python-control's docstrings_test).

For every public function and method of the package with a numpydoc ``Parameters``
section, the names it documents must be the function's parameters, and every parameter
must be documented there; a renamed or removed argument then fails here instead of
leaving a stale docstring. ``self``/``cls`` are exempt, and so are the block kernels'
fixed arguments (the contract of :mod:`beltsync.primitives.base` documents them once).
"""

import importlib
import inspect
import pkgutil
import re

import pytest

import beltsync
import beltsync_assembly_line

SECTION = re.compile(r"^(\s*)Parameters\n\1-{10,}\n", re.MULTILINE)
ENTRY = re.compile(r"^([*\w][\w, *]*?)\s*:")


def modules():
    """Every module of the toolbox and of the paper's application beside it."""
    found = []
    for package in (beltsync, beltsync_assembly_line):
        for info in pkgutil.walk_packages(package.__path__, f"{package.__name__}."):
            found.append(importlib.import_module(info.name))
    return found


def documented(doc: str) -> list[str] | None:
    """Names in the docstring's Parameters section, or None if it has none."""
    match = SECTION.search(doc)
    if not match:
        return None
    indent = len(match.group(1))
    lines = [line for line in doc[match.end():].splitlines() if line.strip()]
    names = []
    for i, line in enumerate(lines):
        depth = len(line) - len(line.lstrip())
        following = lines[i + 1].strip() if i + 1 < len(lines) else ""
        if depth < indent or (following and set(following) <= {"-"}):
            break                            # the next section's title
        if depth > indent:
            continue                         # a description line
        entry = ENTRY.match(line.strip()) or re.match(r"^([*\w][\w, *]*)$", line.strip())
        if entry is None:
            break
        names += [n.strip().lstrip("*") for n in entry.group(1).split(",")]
    return names


def functions():
    seen = []
    for module in modules():
        for name, obj in vars(module).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
                continue
            if inspect.isfunction(obj):
                seen.append((f"{module.__name__}.{name}", obj))
            elif inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    function = getattr(member, "__func__", member)
                    if inspect.isfunction(function) and (not attr.startswith("_")
                                                         or attr == "__init__"):
                        seen.append((f"{module.__name__}.{name}.{attr}", function))
    return seen


KERNEL_ARGUMENTS = {"t", "x", "u", "p", "y", "dx", "xh"}


def test_documented_parameters_are_the_signatures():
    problems = []
    checked = 0
    for qualified, function in functions():
        names = documented(inspect.getdoc(function) or "")
        if names is None:
            continue
        checked += 1
        signature = [n for n in inspect.signature(function).parameters
                     if n not in ("self", "cls")]
        missing = [n for n in names if n not in signature]
        undocumented = [n for n in signature if n not in names
                        and not (n in KERNEL_ARGUMENTS and set(signature) <= KERNEL_ARGUMENTS)]
        if missing or undocumented:
            problems.append(f"{qualified}: documents {missing or '-'} not in the signature; "
                            f"leaves {undocumented or '-'} undocumented")
    assert checked > 50, "the parser found too few Parameters sections to be working"
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("doc, names", [
    ("Run.\n\nParameters\n----------\na, b : float\n    Both.\n**kw\n    More.\n\n"
     "Returns\n-------\nint\n", ["a", "b", "kw"]),
    ("Nothing to see.", None),
])
def test_the_parser_reads_numpydoc(doc, names):
    assert documented(doc) == names
