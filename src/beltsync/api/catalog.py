"""What exists, and checks of names against it: block types, solvers, drawing pages,
the shipped JSON Schemas."""

from __future__ import annotations

from beltsync.api.errors import user_errors

__all__ = ["block_types", "block_reference", "check_solver", "check_page", "json_schema"]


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


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _feeds(signal: dict) -> str:
    """The feeds-through cell: the inputs, ``(if direct)`` when the parameters decide."""
    feeds = ", ".join(signal.get("feedthrough", ())) or "-"
    if signal.get("direct_if") and feeds != "-":
        feeds += f" (if {signal['direct_if']})"
    return feeds


def block_reference(builtin_only: bool = False) -> str:
    """The block reference as Markdown: what ``beltsync blocks --markdown`` prints.

    One section per block type, sorted by name: its summary, the paper's equations,
    how it is linearized, its sample time, and tables of its ports and states
    (size, unit, feedthrough, description) and parameters (default, unit, domain,
    shape, description). Sizes are those of the default parameters; a size that
    follows a parameter is named by it.

    Parameters
    ----------
    builtin_only : bool
        Only the types of beltsync's distribution (what docs/blocks.md holds: the
        toolbox's and the paper's application's,
        :func:`beltsync.diagram.schema.shipped_packages`), not those of other installed
        block libraries.
    """
    from beltsync.diagram.schema import shipped_packages
    from beltsync.primitives.base import block_types as registry
    shipped = shipped_packages()
    kinds = [kind for kind in registry().values()
             if not builtin_only or kind.__module__.split(".")[0] in shipped]
    how = {"linear": "exact (its matrices)",
           "jacobian": "its exact Jacobian (`jacobian`), in a diagram's "
                       "linearization too when every block has an exact linear model "
                       "(else forward differences of the whole diagram)",
           "approximation": "as the linear system of its `analysis_matrices` (a "
                            "delay: its Pade approximation)",
           "differences": "forward differences of its functions (python-control's "
                          "linearize, step 1e-6)"}
    lines = [f"{len(kinds)} block types.", ""]
    for kind in kinds:
        d = kind.describe()
        lines += [f"### `{d['name']}`", "", _cell(d["summary"]), ""]
        facts = [f"linearized: {how[d['linearization']]}"]
        if d["equations"]:
            facts.insert(0, f"paper: {d['equations']}")
        if d["sample_time"]:
            facts.append(f"sampled: parameter or value `{d['sample_time']}`")
        lines += ["; ".join(facts) + ".", ""]
        signals = [(kind_name[:-1], s) for kind_name in ("inputs", "outputs", "states")
                   for s in d[kind_name]]
        if signals:
            lines += ["| signal | name | size | unit | feeds through | description |",
                      "| --- | --- | --- | --- | --- | --- |"]
            lines += [f"| {k} | `{s['name']}` | {s['size']} | {_cell(s['unit'])} | "
                      f"{_feeds(s)} | "
                      f"{_cell(s['description'])} |" for k, s in signals]
            lines.append("")
        if d["params"]:
            lines += ["| parameter | default | unit | domain | description |",
                      "| --- | --- | --- | --- | --- |"]
            for p in d["params"]:
                domain = p["domain"]
                if p.get("shape"):
                    domain += f", shape ({', '.join(map(str, p['shape']))})"
                if p.get("choices"):
                    domain += ": " + ", ".join(p["choices"])
                lines.append(f"| `{p['name']}` | {_cell(repr(p['default']))} | "
                             f"{_cell(p['unit'])} | {_cell(domain)} | "
                             f"{_cell(p['description'])} |")
            lines.append("")
    return "\n".join(lines)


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
