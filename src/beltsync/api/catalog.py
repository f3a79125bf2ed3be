"""``beltsync.block_types``: every primitive block type, described."""

from __future__ import annotations

__all__ = ["block_types", "block_reference"]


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
        Only the types of beltsync itself (what docs/blocks.md holds), not those of
        installed block libraries.
    """
    from beltsync.primitives.base import block_types as registry
    kinds = [kind for kind in registry().values()
             if not builtin_only or kind.__module__.startswith("beltsync.")]
    how = {"linear": "exact (its matrices)",
           "jacobian": "exact Jacobian from `Block.jacobian`; in a diagram's "
                       "linearization, forward differences of its functions",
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
                      f"{', '.join(s.get('feedthrough', ())) or '-'} | "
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
