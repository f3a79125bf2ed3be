"""The runs of a sweep, by index: any run's parameters without listing the others.

Run ``i`` of a sweep with D diagrams, G grid points, R random points and S seeds (each
at least 1) is ``i = ((d * G + g) * R + r) * S + s``: seeds vary fastest, then the
random points, then the grid (its last parameter fastest, as :func:`itertools.product`),
then the diagram. Random point ``r`` is
``low + (high - low) * u_j`` with ``u = uniform_unit(random_seed, n_ranges, r)``, the
counter-based stream of the noise blocks: a pure function of the seed and the index, so
a chunk of runs can be made anywhere, in any order, in memory independent of the sweep.
"""

from __future__ import annotations

from dataclasses import dataclass

from beltsync.primitives.sources import uniform_unit
from beltsync.sweep.spec import SweepSpec

__all__ = ["Case", "case", "cases", "chunks"]


@dataclass(frozen=True)
class Case:
    """One run: its index in the sweep, the swept values ``{path: value}``, the
    diagram seed (None: the diagram's own) and the name of its diagram (None: the
    sweep's one diagram)."""

    index: int
    values: dict
    seed: int | None
    diagram: str | None = None

    def overrides(self, spec: SweepSpec) -> dict:
        """The overrides of this run for ``load_model``."""
        out = {**spec.fixed, **self.values}
        if self.seed is not None:
            out["seed"] = float(self.seed)
        return out


def case(spec: SweepSpec, index: int) -> Case:
    """Run `index` of `spec` (``0 <= index < spec.size``)."""
    if not 0 <= index < spec.size:
        raise IndexError(f"run {index} of a sweep of {spec.size}")
    n_seeds = max(len(spec.seeds), 1)
    n_random = max(spec.random_count, 1)
    n_grid = 1
    for _, options in spec.grid:
        n_grid *= len(options)
    rest, s = divmod(index, n_seeds)
    rest, r = divmod(rest, n_random)
    d, g = divmod(rest, n_grid)
    values = {}
    # mixed radix over the grid, last parameter fastest
    digits = []
    for _, options in reversed(spec.grid):
        g, digit = divmod(g, len(options))
        digits.append(digit)
    for (name, options), digit in zip(spec.grid, reversed(digits)):
        values[name] = options[digit]
    if spec.random_count:
        u = uniform_unit(spec.random_seed, len(spec.ranges), r)
        for (name, low, high), unit in zip(spec.ranges, u):
            values[name] = low + (high - low) * float(unit)
    return Case(index, values, spec.seeds[s] if spec.seeds else None,
                spec.choices[d].name if spec.choices else None)


def cases(spec: SweepSpec, start: int = 0, stop: int | None = None) -> list:
    """Runs ``start .. stop - 1`` (default: to the end) of `spec`."""
    stop = spec.size if stop is None else min(stop, spec.size)
    return [case(spec, i) for i in range(start, stop)]


def chunks(spec: SweepSpec, size: int | None = None):
    """``(start, stop)`` of each chunk of `size` runs (default ``spec.chunk``), lazily."""
    size = size or spec.chunk
    for start in range(0, spec.size, size):
        yield start, min(start + size, spec.size)
