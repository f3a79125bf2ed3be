""":class:`Diagram`: write a diagram in Python, save it as the YAML file it stands for.

Nothing is checked while building: :meth:`Diagram.load` (or ``beltsync.load(d.to_dict())``)
runs the same loader as a file, on the structure in memory, so a mistake is reported in
the same one line, naming the field (``<dict>: blocks.plant.type: ...``).
"""

from __future__ import annotations

from pathlib import Path

import yaml

from beltsync.primitives.callables import callable_name
from beltsync.primitives.lti import lti_params

__all__ = ["Diagram"]


def _plain(value):
    """`value` with numpy arrays and scalars turned into lists and floats (YAML), and
    callables (a python_function's) into the names they are recorded under in this
    process (:func:`beltsync.primitives.callables.callable_name`)."""
    if callable(value):
        return callable_name(value)
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    return value


def _flow(mapping: dict) -> str:
    """`mapping` as one line of flow-style YAML, keys in their order."""
    return yaml.safe_dump(mapping, default_flow_style=True, sort_keys=False,
                          width=10**6).strip()


class Diagram:
    """A diagram under construction.

    Parameters
    ----------
    name : str
        The diagram's name (an identifier).
    description : str, optional
    parameters : dict, optional
        Diagram parameters: numbers, lists or expression strings (``"2*pi"``).

    Examples
    --------
    >>> d = Diagram("lag")
    >>> d.add("ref", "step", step_time=0, final=1).add("plant", "transfer_function",
    ...       num=[1], den=[0.5, 1])
    >>> d.connect("ref.y", "plant.u").log("plant.y")
    >>> model = d.load()
    """

    def __init__(self, name: str, description: str = "", parameters: dict | None = None):
        self.name = name
        self.description = description
        self.parameters = dict(parameters or {})
        self.blocks: dict = {}
        self.wires: list = []
        self.inputs: dict = {}
        self.outputs: dict = {}
        self.logged: list = []          # (label or None, source)
        self.settings: dict = {}
        self.stop_rule: dict | None = None
        self.flags: list = []
        self.seed = None

    def parameter(self, name: str, value) -> "Diagram":
        """Add a diagram parameter (a number, list or expression)."""
        self.parameters[name] = value
        return self

    def add(self, name: str, type: str, **params) -> "Diagram":
        """Add a block of `type` (a primitive, or a composite on the library path)
        with its parameters (numbers, lists, arrays or expressions; callables for a
        ``python_function``; ``system=`` a python-control LTI object for an ``lti``,
        written as its state-space data)."""
        if type == "lti" and "system" in params:
            params = {**lti_params(params.pop("system")), **params}
        self.blocks[name] = {"type": type, **params}
        return self

    def connect(self, source: str, *targets: str) -> "Diagram":
        """Wire output `source` (``"a.y"``, ``"a.y[0]"``) to each input in `targets`."""
        for target in targets:
            self.wires.append(f"{source} -> {target}")
        return self

    def input(self, name: str, *targets: str) -> "Diagram":
        """Declare a diagram input `name` feeding the block inputs `targets`."""
        self.inputs[name] = list(targets)
        return self

    def output(self, name: str, source: str) -> "Diagram":
        """Declare a diagram output `name` showing block output `source`."""
        self.outputs[name] = source
        return self

    def log(self, source: str, label: str | None = None) -> "Diagram":
        """Log the signal `source` (``"arm.theta"``), under `label` if given."""
        self.logged.append((label, source))
        return self

    def solver(self, method: str | None = None, step=None, stop_time=None, rtol=None,
               atol=None) -> "Diagram":
        """Set the run settings (method ``ode1``..``ode5``, ``RK45``, ...; step and stop
        time in s)."""
        given = {"method": method, "step": step, "stop_time": stop_time, "rtol": rtol,
                 "atol": atol}
        self.settings.update({k: v for k, v in given.items() if v is not None})
        return self

    def stop(self, signal: str, below=None, above=None, after=None) -> "Diagram":
        """End the run when `signal` is below (or above) a threshold, after `after` s."""
        rule = {"signal": signal}
        rule.update({k: v for k, v in (("below", below), ("above", above),
                                       ("after", after)) if v is not None})
        self.stop_rule = rule
        return self

    def fail_on(self, *signals: str) -> "Diagram":
        """End the run with a failure when one of the flag `signals` is raised."""
        self.flags += list(signals)
        return self

    # -- output -------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The diagram as the structure of its YAML file."""
        data = {"diagram": self.name}
        if self.description:
            data["description"] = self.description
        if self.parameters:
            data["parameters"] = _plain(self.parameters)
        if self.seed is not None:
            data["seed"] = self.seed
        if self.inputs:
            data["inputs"] = dict(self.inputs)
        if self.outputs:
            data["outputs"] = dict(self.outputs)
        data["blocks"] = _plain(self.blocks)
        if self.wires:
            data["wires"] = list(self.wires)
        if self.settings:
            data["solver"] = _plain(self.settings)
        if self.stop_rule:
            data["stop"] = _plain(self.stop_rule)
        if self.flags:
            data["fail_on"] = list(self.flags)
        if self.logged:
            if all(label is None for label, _ in self.logged):
                data["log"] = [source for _, source in self.logged]
            else:
                data["log"] = {label or source: source for label, source in self.logged}
        return data

    def to_yaml(self) -> str:
        """The diagram file's text (blocks one per line)."""
        data = self.to_dict()
        blocks = data.pop("blocks")
        tail = {k: data.pop(k) for k in list(data) if k not in
                ("diagram", "description", "parameters", "seed", "inputs", "outputs")}
        text = yaml.safe_dump(data, sort_keys=False, default_flow_style=False)
        text += "blocks:\n" + "".join(f"  {name}: {_flow(spec)}\n"
                                      for name, spec in blocks.items())
        if tail:
            text += yaml.safe_dump(tail, sort_keys=False, default_flow_style=None)
        return text

    def save(self, path) -> Path:
        """Write :meth:`to_yaml` to `path` (``NAME.yaml``); returns the path."""
        path = Path(path)
        path.write_text(self.to_yaml(), encoding="utf-8")
        return path

    def load(self, set: dict | None = None, library=None, allow_python: bool = False):
        """The diagram resolved and checked: ``beltsync.load(self.to_dict(), ...)`` (no
        file is written; a mistake is reported as ``<dict>: FIELD: ...``)."""
        from beltsync.api.loading import load
        return load(self.to_dict(), set=set, library=library, allow_python=allow_python)
