"""What exists, and checks of names against it: block types, solvers, drawing pages,
the shipped JSON Schemas."""

from __future__ import annotations

from beltsync.api.errors import user_errors

__all__ = ["block_types", "check_solver", "check_page", "json_schema"]


def block_types() -> list[dict]:
    """Every primitive block type: what ``beltsync blocks --json`` prints.

    Returns
    -------
    list of dict
        Per type: ``name``, ``summary``, ``equations`` (the paper's equation numbers),
        ``inputs``/``outputs``/``states`` (name, size, unit, description, and for
        outputs the inputs they feed through from) and ``params`` (name, default,
        unit, domain, description).
    """
    from beltsync.primitives.base import block_types as registry
    return [kind.describe() for kind in registry().values()]


@user_errors
def check_solver(name: str) -> tuple[str, bool]:
    """The canonical name of solver `name` and whether it takes fixed steps.

    Parameters
    ----------
    name : str
        ``ode1`` .. ``ode5``, ``RK45``, ``DOP853``, ``LSODA`` (any case the registry
        accepts).

    Returns
    -------
    (str, bool)
        The method's name, and True for the fixed-step solvers (the ones the fast path
        compiles).

    Raises
    ------
    beltsync.errors.BeltsyncError
        An unknown solver (the message lists the known ones).
    """
    from beltsync.numerics import get_solver, is_fixed_step
    method, _ = get_solver(name)
    return method, is_fixed_step(method)


def check_page(page: str) -> None:
    """Refuse a drawing page that :meth:`beltsync.Model.draw` would refuse (ValueError,
    one line), before anything is drawn or written."""
    from beltsync.diagram.drawing.fitting import parse_page
    parse_page(page)


def json_schema(kind: str) -> dict:
    """The JSON Schema of a `kind` file (``"diagram"``, ``"block"`` or ``"study"``), as
    shipped (``beltsync schema KIND``)."""
    from beltsync.schemas import json_schema as shipped
    return shipped(kind)
