"""Resource limits of diagrams and composite blocks, checked before anything is allocated.

A diagram is data written by a person, but it may come from anywhere; these limits keep
a hostile or mistyped file from hanging the loader or filling the memory. Each is far
above what a block diagram of this toolbox needs (the paper's model: 30 primitives, 17
states, signals of at most 2 elements). Over a limit the loader raises one
:class:`~beltsync.errors.DiagramError` naming the field, the value and the limit
(:func:`over`). ``docs/diagrams.md`` lists them.
"""

from __future__ import annotations

from beltsync.errors import DiagramError

__all__ = ["MAX_FILE_BYTES", "MAX_YAML_NODES", "MAX_NAME_LENGTH", "MAX_TEXT_LENGTH",
           "MAX_REFERENCE_LENGTH", "MAX_SIGNAL_SIZE", "MAX_BLOCK_ELEMENTS", "MAX_ELEMENTS",
           "MAX_BLOCK_STATES", "MAX_STATES",
           "MAX_PRIMITIVES", "MAX_TF_ORDER", "MAX_STEPS", "SEED_LIMIT", "LIMITS", "over"]

#: Bytes of one YAML file; a longer file (or a device such as /dev/zero) is refused
#: after reading this many bytes plus one.
MAX_FILE_BYTES = 1_000_000
#: YAML nodes of one file counted with every alias expanded (``*a`` counts as the whole
#: of ``&a`` each time): an alias "bomb" of nested references is refused before it is
#: built into values.
MAX_YAML_NODES = 200_000
#: Characters of a name (diagram, block, parameter, port, input, output, log label).
MAX_NAME_LENGTH = 64
#: Characters of a text: a description, a text or choice parameter, an expression.
MAX_TEXT_LENGTH = 2000
#: Characters of a signal reference such as ``manipulator.arm.theta[0:2]``.
MAX_REFERENCE_LENGTH = 256
#: Elements of one port, of a ``size:`` parameter, and along each axis of an array
#: parameter (a gain of size n is an n x n matrix, 8 n**2 bytes).
MAX_SIGNAL_SIZE = 1000
#: Input and output elements of one primitive block, all ports together.
MAX_BLOCK_ELEMENTS = 10_000
#: Input and output elements of a whole model, all primitives together.
MAX_ELEMENTS = 200_000
#: States (continuous and held) of one primitive block.
MAX_BLOCK_STATES = 1000
#: States of a whole model, all primitives together.
MAX_STATES = 10_000
#: Primitive blocks of a whole model, composites expanded (a composite used twice in a
#: composite used twice ... multiplies).
MAX_PRIMITIVES = 10_000
#: Order (degree of the denominator) of a transfer function.
MAX_TF_ORDER = 100
#: Steps of one run, stop_time / step (the log keeps every step).
MAX_STEPS = 10 ** 8
#: Seeds are whole numbers 0 <= seed < SEED_LIMIT (exact in a float: 2**53).
SEED_LIMIT = 2 ** 53

#: Every limit by name, with what it bounds (for the documentation and ``--json``).
LIMITS = {
    "MAX_FILE_BYTES": (MAX_FILE_BYTES, "bytes of one YAML file"),
    "MAX_YAML_NODES": (MAX_YAML_NODES, "YAML nodes of one file, aliases expanded"),
    "MAX_NAME_LENGTH": (MAX_NAME_LENGTH, "characters of a name"),
    "MAX_TEXT_LENGTH": (MAX_TEXT_LENGTH, "characters of a description, text value or "
                                         "expression"),
    "MAX_REFERENCE_LENGTH": (MAX_REFERENCE_LENGTH, "characters of a signal reference"),
    "MAX_SIGNAL_SIZE": (MAX_SIGNAL_SIZE, "elements of a port, a size: parameter, or an "
                                         "array parameter along each axis"),
    "MAX_BLOCK_ELEMENTS": (MAX_BLOCK_ELEMENTS, "input and output elements of one "
                                               "primitive block"),
    "MAX_ELEMENTS": (MAX_ELEMENTS, "input and output elements of a model"),
    "MAX_BLOCK_STATES": (MAX_BLOCK_STATES, "states of one primitive block"),
    "MAX_STATES": (MAX_STATES, "states of a model"),
    "MAX_PRIMITIVES": (MAX_PRIMITIVES, "primitive blocks of a model, composites expanded"),
    "MAX_TF_ORDER": (MAX_TF_ORDER, "order of a transfer function"),
    "MAX_STEPS": (MAX_STEPS, "steps of a run (stop_time / step)"),
    "SEED_LIMIT": (SEED_LIMIT, "seeds are whole numbers 0 <= seed < SEED_LIMIT"),
}


def over(what: str, value, limit, *, file: str | None, line: int | None = None,
         field: str | None = None) -> DiagramError:
    """The error for `value` of `what` (``"length"``, ``"size"``) over `limit`:
    ``FILE:LINE: FIELD: size 100000 is over the limit of 1000``.

    Returns (does not raise) the error, so that callers write ``raise over(...)``.
    """
    shown = f"{value:,}" if isinstance(value, int) else f"{value:g}"
    return DiagramError(f"{what} {shown} is over the limit of {limit:,}", file=file,
                        line=line, field=field)
