"""``beltsync.block_types``: every primitive block type, described."""

from __future__ import annotations

__all__ = ["block_types"]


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
