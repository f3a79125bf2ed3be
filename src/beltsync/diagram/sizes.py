"""Sizes of primitive blocks checked against :mod:`beltsync.diagram.limits`: the
parameter values before a block is made (a ``size:`` of 10**9 would have the gain
allocate a dense matrix of 8e18 bytes), the block once made, and the model's running
totals (:class:`Tally`, so that composites nested in composites cannot multiply the
primitives past the limit before anything notices).
"""

from __future__ import annotations

import numpy as np

from beltsync.diagram.limits import (MAX_BLOCK_ELEMENTS, MAX_BLOCK_STATES, MAX_ELEMENTS,
                                     MAX_PRIMITIVES, MAX_SIGNAL_SIZE, MAX_STATES,
                                     MAX_TEXT_LENGTH, MAX_TF_ORDER, over)
from beltsync.errors import ParameterError

__all__ = ["check_values", "check_block", "Tally"]

#: The smallest positive normal float: a leading coefficient below it cannot be divided
#: by without overflow or lost digits.
_TINY = float(np.finfo(float).tiny)


def check_values(kind, values: dict) -> None:
    """Refuse parameter `values` of block type `kind` that would allocate beyond the
    limits, before the block is made.

    Raises
    ------
    ParameterError
        ``parameter 'NAME' = ...: what is over which limit``.
    """
    for name, value in values.items():
        if isinstance(value, str):
            if len(value) > MAX_TEXT_LENGTH:
                raise ParameterError(f"parameter {name!r}: length {len(value):,} is over "
                                     f"the limit of {MAX_TEXT_LENGTH:,}")
            continue
        shape = np.shape(value) if isinstance(value, np.ndarray) else ()
        for axis in shape:
            if axis > MAX_SIGNAL_SIZE:
                raise ParameterError(f"parameter {name!r}: {axis:,} elements along an "
                                     f"axis is over the limit of {MAX_SIGNAL_SIZE:,}")
        if name == "size" and not isinstance(value, bool) and shape == ():
            try:
                size = float(value)
            except (TypeError, ValueError):
                continue               # make_block names the type error
            if size > MAX_SIGNAL_SIZE:
                raise ParameterError(f"parameter 'size' = {size:g}: size is over the "
                                     f"limit of {MAX_SIGNAL_SIZE:,}")
    if kind.type_name == "transfer_function":
        _check_transfer_function(values)


def _check_transfer_function(values: dict) -> None:
    den = values.get("den")
    if not isinstance(den, np.ndarray) or den.ndim != 1 or den.size == 0:
        return                         # the block's own checks name the shape
    if den.size - 1 > MAX_TF_ORDER:
        raise ParameterError(f"parameter 'den': order {den.size - 1:,} is over the limit "
                             f"of {MAX_TF_ORDER}")
    lead = abs(float(den[0]))
    if 0 < lead < _TINY:
        raise ParameterError(f"parameter 'den' = [{den[0]:g}, ...]: the leading "
                             f"coefficient is below {_TINY:.3g}, the smallest normal "
                             "number; scale the coefficients")
    num = values.get("num")
    if lead > 0:
        with np.errstate(all="ignore"):
            scaled = [den / den[0]]
            if isinstance(num, np.ndarray):
                scaled.append(num / den[0])
        if not all(np.all(np.isfinite(s)) for s in scaled):
            raise ParameterError(f"parameter 'den' = [{den[0]:g}, ...]: dividing the "
                                 "coefficients by the leading one overflows; scale them")


def check_block(block) -> None:
    """Refuse a made `block` whose states or ports exceed the limits."""
    if block.n_states > MAX_BLOCK_STATES:
        raise ParameterError(f"{block.n_states:,} states is over the limit of "
                             f"{MAX_BLOCK_STATES:,} for one block")
    for signal in block.inputs + block.outputs:
        if signal.size > MAX_SIGNAL_SIZE:
            raise ParameterError(f"port {signal.name!r} of {signal.size:,} elements is "
                                 f"over the limit of {MAX_SIGNAL_SIZE:,}")
    elements = block.n_inputs + block.n_outputs
    if elements > MAX_BLOCK_ELEMENTS:
        raise ParameterError(f"{elements:,} input and output elements is over the limit "
                             f"of {MAX_BLOCK_ELEMENTS:,} for one block")


class Tally:
    """Running totals of a model being resolved: primitives, states, signal elements."""

    def __init__(self):
        self.primitives = self.states = self.elements = 0

    def add(self, block, *, file: str, line: int | None, field: str) -> None:
        """Count `block`; DiagramError at its place once a total passes its limit."""
        self.primitives += 1
        self.states += block.n_states
        self.elements += block.n_inputs + block.n_outputs
        for what, total, limit in (("primitive blocks", self.primitives, MAX_PRIMITIVES),
                                   ("states", self.states, MAX_STATES),
                                   ("signal elements", self.elements, MAX_ELEMENTS)):
            if total > limit:
                raise over(f"the model's number of {what}, counted up to this block,",
                           total, limit, file=file, line=line, field=field)
