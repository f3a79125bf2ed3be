"""Python callables named by block parameters (domain ``callable``): recorded when
passed from Python, imported by ``module:function`` only while allowed.

Importing a module runs its code, so a diagram file that names a function is refused
unless the user allows it (:func:`allowed`); a callable passed from Python is recorded
in this process (:func:`callable_name`) and found again by its name without an import.
"""

from __future__ import annotations

import contextlib
import contextvars
import importlib

from beltsync.errors import BeltsyncError, ParameterError

__all__ = ["CallableError", "allowed", "callable_name", "resolve_callable"]

_ALLOWED = contextvars.ContextVar("beltsync_allow_python", default=False)
_CALLABLES: dict = {}         # name -> callable, recorded or imported in this process


class CallableError(BeltsyncError):
    """A user's callable raised, or returned the wrong number of values, during a run
    (the command's exit status 3: trouble in a run, not bad input)."""

    exit_status = 3


@contextlib.contextmanager
def allowed(allow: bool = True):
    """Within the ``with`` block, diagrams may name Python functions to import
    (``module:function``); outside it they are refused."""
    token = _ALLOWED.set(bool(allow))
    try:
        yield
    finally:
        _ALLOWED.reset(token)


def callable_name(function) -> str:
    """The name under which `function` is recorded in this process: its
    ``module:qualname``, with ``@`` and its id when that does not import back to it
    (a lambda, a function defined inside another)."""
    module = getattr(function, "__module__", None) or "__main__"
    qualname = getattr(function, "__qualname__", None) or type(function).__name__
    name = f"{module}:{qualname}"
    try:
        found = _import(name)
    except Exception:           # not importable by name: any failure
        found = None
    if found is not function:
        name = f"{name}@{id(function):x}"
    _CALLABLES[name] = function
    return name


def _import(name: str):
    module_name, _, attribute = name.partition(":")
    target = importlib.import_module(module_name)
    for part in attribute.split("."):
        target = getattr(target, part)
    return target


def resolve_callable(name: str, parameter: str):
    """The callable named `name` (``module:function``): one recorded in this process,
    else imported if allowed (:func:`allowed`).

    Raises
    ------
    ParameterError
        If the name is malformed, refused (not allowed), or names nothing callable.
    """
    if name in _CALLABLES:
        return _CALLABLES[name]
    module_name, colon, attribute = name.partition(":")
    if not colon or not module_name or not attribute or "@" in name:
        raise ParameterError(f"parameter {parameter!r} = {name!r}: expected "
                             "'module:function'")
    if not _ALLOWED.get():
        raise ParameterError(f"parameter {parameter!r} = {name!r}: naming Python code "
                             "to import is refused unless allowed (beltsync simulate "
                             "--allow-python, or allow_python=True in the API): loading "
                             "a diagram never runs code by itself")
    try:
        function = _import(name)
    except Exception as error:      # an import runs the module: any failure
        raise ParameterError(f"parameter {parameter!r} = {name!r}: cannot import it "
                             f"({type(error).__name__}: {error})") from None
    if not callable(function):
        raise ParameterError(f"parameter {parameter!r} = {name!r} is not callable")
    _CALLABLES[name] = function
    return function
