"""What a block type declares: its signals (:class:`Signal`) and parameters
(:class:`Parameter`), with sizes, units, defaults and domains.

:mod:`beltsync.primitives.base` builds the block contract on these.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.callables import callable_name

__all__ = ["Signal", "Parameter", "signal_labels"]


@dataclass(frozen=True)
class Signal:
    """A named vector signal of a block: an input, an output or a state.

    Parameters
    ----------
    name : str
        Port name, unique among the block's inputs (or outputs, or states).
    size : int or str
        Number of elements; a signal of size 1 is a scalar. A text names the
        parameter (or derived value) that sizes the signal: ``Signal("u",
        size="n")`` has ``p.n`` elements, resolved when a block is made
        (:meth:`sized_for`), so a block type whose sizes follow its parameters
        declares that on the signal instead of overriding ``input_signals`` and its
        siblings.
    unit : str
        Physical unit of every element (``"rad/s"``, ``"N*m"``, ``"-"``).
    description : str
        One line for people: what the signal is, with the paper's symbol.
    feedthrough : tuple of str
        Outputs only: the inputs whose current value this output depends on directly
        (not through a state). Used to find algebraic loops port by port.
    initial : str, optional
        States only: the parameter holding the initial value (same size).
    count : int or str, optional
        Numbered ports: the signal stands for ports ``name1``, ``name2``, ...,
        ``name<count>`` (a text names the parameter or derived value giving the
        count), each of `size` elements; a size that resolves to a sequence gives
        each port its own (``Signal("u", size="sizes", count="ports")``: a mux).
        ``None``: one port called `name`.
    direct_if : str, optional
        Outputs only: a parameter or derived value that says whether the
        `feedthrough` is there (a gain whose K is zero feeds nothing through); an
        output whose value is false declares none.

    An output's `feedthrough` may name a numbered input: it then feeds through every
    port of it. :meth:`ports_for` resolves all of this for a block's parameters.
    """

    name: str
    size: int | str = 1
    unit: str = "-"
    description: str = ""
    feedthrough: tuple[str, ...] = ()
    initial: str | None = None
    count: int | str | None = None
    direct_if: str | None = None

    def sized_for(self, p) -> "Signal":
        """This signal with its size resolved for parameters `p`: itself if the size
        is a number, else a copy of ``int(getattr(p, size))`` elements."""
        if not isinstance(self.size, str):
            return self
        return dataclasses.replace(self, size=int(getattr(p, self.size)))

    def port_names(self, p) -> tuple[str, ...]:
        """The names of the ports this signal stands for, for parameters `p`."""
        if self.count is None:
            return (self.name,)
        return tuple(f"{self.name}{j + 1}" for j in range(_value(p, self.count)))

    def ports_for(self, p, numbered: dict | None = None) -> tuple["Signal", ...]:
        """The ports this declaration stands for with parameters `p`: sizes, counts
        and feedthrough resolved.

        Parameters
        ----------
        p : namedtuple
            The block's parameters (and derived values).
        numbered : dict, optional
            ``{input name: port names}`` of the block's numbered inputs, so that a
            feedthrough naming one expands to its ports.
        """
        feeds = tuple(port for name in self.feedthrough
                      for port in (numbered or {}).get(name, (name,)))
        if self.direct_if is not None and not getattr(p, self.direct_if):
            feeds = ()
        size = getattr(p, self.size) if isinstance(self.size, str) else self.size
        fields = dict(feedthrough=feeds, count=None, direct_if=None)
        if self.count is None:
            return (dataclasses.replace(self, size=int(size), **fields),)
        names = self.port_names(p)
        sizes = np.broadcast_to(np.asarray(size, dtype=int).reshape(-1), (len(names),))
        return tuple(dataclasses.replace(self, name=name, size=int(n),
                                         description=f"{self.description} {j + 1}".strip(),
                                         **fields)
                     for j, (name, n) in enumerate(zip(names, sizes)))

    def labels(self) -> list[str]:
        """python-control signal labels: ``[name]`` or ``[name[0], ..., name[n-1]]``."""
        return signal_labels(self.name, self.size)


def _value(p, value) -> int:
    """`value`, or the parameter or derived value of `p` it names."""
    return int(getattr(p, value)) if isinstance(value, str) else int(value)


def signal_labels(name: str, size: int) -> list[str]:
    """Labels of a signal of `size` elements, as python-control names them."""
    if size == 1:
        return [name]
    return [f"{name}[{i}]" for i in range(size)]


_DOMAINS = ("real", "positive", "nonnegative", "integer", "positive_integer",
            "bool", "choice", "text", "file", "sample_time", "callable")


@dataclass(frozen=True)
class Parameter:
    """A named parameter of a block type.

    Parameters
    ----------
    name : str
        Parameter name (python identifier).
    default : object
        Default value; ``None`` makes the parameter required.
    unit : str
        Physical unit (``"kg"``, ``"m"``, ``"-"``).
    description : str
        One line: what it is, with the paper's symbol and equation.
    domain : str
        One of ``real``, ``positive`` (> 0), ``nonnegative`` (>= 0), ``integer``,
        ``positive_integer``, ``bool``, ``choice`` (one of `choices`), ``text``,
        ``file`` (text naming a file: in a diagram, a relative name is taken from the
        folder of the file that writes it), ``sample_time`` (a positive number Ts, a
        pair ``[Ts, offset]`` with ``0 <= offset < Ts``, -1 for inherited or inf for
        constant; always a read-only pair ``[Ts, offset]`` once coerced), ``callable``
        (a Python callable, kept as its recorded name, or text ``module:function``:
        :mod:`beltsync.primitives.callables`).
        Applies to every element of an array parameter.
    shape : tuple
        ``()`` for a scalar, ``(n,)`` for a vector of fixed length, ``("*",)`` for a
        vector of any length, ``("*", "*")`` for a matrix of any shape.
    choices : tuple of str
        Allowed values when ``domain == "choice"``.
    infinite : bool
        Whether ``inf`` and ``-inf`` are allowed (a limit that is not there); NaN
        never is.
    """

    name: str
    default: Any
    unit: str = "-"
    description: str = ""
    domain: str = "real"
    shape: tuple = ()
    choices: tuple[str, ...] = ()
    infinite: bool = False

    def __post_init__(self):
        if self.domain not in _DOMAINS:
            raise ValueError(f"parameter {self.name}: unknown domain {self.domain!r}")

    def coerce(self, value: Any, block: str) -> Any:
        """Check `value` against the declaration and return it in canonical form.

        Scalars become ``float`` (``int`` for integer domains, ``bool`` for ``bool``,
        ``str`` for ``choice``, ``text`` and ``file``); arrays become read-only float arrays.

        Raises
        ------
        ParameterError
            Naming the block, the parameter and the value, and what was expected.
        """
        where = f"block {block!r}: parameter {self.name!r}"
        if value is None:
            raise ParameterError(f"{where} is required ({self.description or self.unit})")
        if self.domain == "callable" and callable(value):
            return callable_name(value)
        if self.domain == "callable" and not isinstance(value, str):
            raise ParameterError(f"{where}: expected a callable or 'module:function', "
                                 f"got {value!r}")
        if self.domain == "callable":
            return value
        if self.domain in ("choice", "text", "file"):
            if not isinstance(value, str):
                raise ParameterError(f"{where}: expected a string, got {value!r}")
            if self.domain == "choice" and value not in self.choices:
                raise ParameterError(
                    f"{where}: {value!r} is not one of {', '.join(self.choices)}")
            return value
        if self.domain == "bool":
            if isinstance(value, (bool, np.bool_)):
                return bool(value)
            if isinstance(value, (int, float)) and value in (0, 1):
                return bool(value)
            raise ParameterError(f"{where}: expected true or false, got {value!r}")
        if isinstance(value, bool) or isinstance(value, str):
            raise ParameterError(f"{where}: expected a number, got {value!r}")
        if self.domain == "sample_time":
            return _sample_time(value, where)
        try:
            array = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(f"{where}: expected a number or a list of numbers, "
                                 f"got {value!r}") from None
        self._check_shape(array, where)
        if self.infinite and np.any(np.isnan(array)):
            raise ParameterError(f"{where}: expected numbers or +-inf, got {value!r}")
        if not self.infinite and not np.all(np.isfinite(array)):
            raise ParameterError(f"{where}: expected finite numbers, got {value!r}")
        self._check_domain(array, where, value)
        if self.shape == ():
            scalar = float(array)
            return int(scalar) if self.domain in ("integer", "positive_integer") else scalar
        array.setflags(write=False)
        return array

    def _check_shape(self, array: np.ndarray, where: str) -> None:
        if len(self.shape) != array.ndim:
            kind = {0: "a number", 1: "a list of numbers", 2: "a list of rows"}
            raise ParameterError(f"{where}: expected {kind.get(len(self.shape), 'an array')}"
                                 f"{self._shape_text()}, got shape {array.shape}")
        for want, got in zip(self.shape, array.shape):
            if want != "*" and want != got:
                raise ParameterError(f"{where}: expected{self._shape_text()}, "
                                     f"got shape {array.shape}")

    def _shape_text(self) -> str:
        if self.shape == ():
            return ""
        return " of shape (" + ", ".join(map(str, self.shape)) + ("," if len(self.shape) == 1 else "") + ")"

    def _check_domain(self, array: np.ndarray, where: str, value: Any) -> None:
        if self.domain == "positive" and not np.all(array > 0):
            raise ParameterError(f"{where} must be positive, got {value!r}")
        if self.domain == "nonnegative" and not np.all(array >= 0):
            raise ParameterError(f"{where} must be non-negative, got {value!r}")
        if self.domain in ("integer", "positive_integer"):
            if not np.all(array == np.round(array)):
                raise ParameterError(f"{where} must be a whole number, got {value!r}")
            if self.domain == "positive_integer" and not np.all(array > 0):
                raise ParameterError(f"{where} must be a positive whole number, "
                                     f"got {value!r}")

    def describe(self) -> dict:
        """JSON-ready description."""
        default = self.default
        if isinstance(default, np.ndarray):
            default = default.tolist()
        elif isinstance(default, tuple):
            default = list(default)
        if isinstance(default, float) and default in (float("inf"), -float("inf")):
            default = "inf" if default > 0 else "-inf"     # JSON has no infinity
        out = {"name": self.name, "default": default, "unit": self.unit,
               "description": self.description, "domain": self.domain}
        if self.shape != ():
            out["shape"] = list(self.shape)
        if self.choices:
            out["choices"] = list(self.choices)
        if self.infinite:
            out["infinite"] = True
        return out


def _sample_time(value: Any, where: str) -> np.ndarray:
    """A sample time as the read-only pair ``[Ts, offset]``: from a positive number
    Ts (offset 0), a pair ``[Ts, offset]`` (Ts positive and finite, ``0 <= offset <
    Ts``), -1 (inherited) or inf (constant)."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    expected = ("expected a positive number Ts, a pair [Ts, offset], -1 (inherited) or "
                f"inf (constant), got {value!r}")
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{where}: {expected}") from None
    if array.ndim == 0:
        ts = float(array)
        if not (ts > 0 or ts == -1.0) or np.isnan(ts):
            raise ParameterError(f"{where}: {expected}")
        pair = np.array([ts, 0.0])
    elif array.shape == (2,):
        ts, offset = float(array[0]), float(array[1])
        if not (np.isfinite(ts) and ts > 0):
            raise ParameterError(f"{where}: the period Ts of [Ts, offset] must be a "
                                 f"positive number, got {value!r}")
        if not (np.isfinite(offset) and 0.0 <= offset < ts):
            raise ParameterError(f"{where}: the offset of [Ts, offset] must be in [0, Ts) "
                                 f"= [0, {ts:g}), got {value!r}")
        pair = np.array([ts, offset])
    else:
        raise ParameterError(f"{where}: {expected}")
    pair.setflags(write=False)
    return pair
