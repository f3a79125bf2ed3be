"""A batch case's parameters without resolving the whole diagram again.

The cases of a batch (:mod:`beltsync.sim.batch`) differ from the first only in a few
overrides, most often the seed alone. Resolving each case from its file costs about
3 ms (every expression evaluated, every block made and checked, the wires, the flat
model and its layout), more than the run itself. :class:`CaseDeriver` resolves the
first case once and derives each other case from it: it walks the resolved tree in the
order :func:`beltsync.diagram.resolve.resolve_spec` does and evaluates again only what
can differ, by name:

- a parameter of a model (the diagram's, or a composite's, in file order) is evaluated
  again if its override changed, its value given at the use site changed, or its
  expression names a parameter evaluated again before it;
- a primitive is made again (coerced, checked, its signals found, as ``make_block``
  does) if one of its written parameters names such a parameter or one of its
  overrides changed; its other parameters keep the first case's values;
- a composite is resolved inside only if a value given at its use site or an override
  inside it changed.

Every value evaluated again goes through the same functions as a resolution
(``evaluate_raw``, ``evaluate_with_overrides``' rules, ``Parameter.coerce``,
``make_params``), so a derived case's parameters are those of the case resolved alone,
bit for bit. The names an expression uses are found from its syntax tree, which can
only over-count (a name in an expression that does not use it), never miss one: the
values of an expression depend on nothing but the names it reads.

A remade primitive must keep the first case's structure (type, ports, sizes,
feedthrough, states, sample period and the numba types of its parameters); else
:class:`StructureChanged`. Whatever this module does not derive (a ``file``
parameter, a solver setting that changes, an override naming something unknown, any
error) raises :class:`NeedsResolution`: the case is then resolved from its file as
before, which gives the same result or the resolution's own error message.
"""

from __future__ import annotations

import ast
import copy
import functools
from dataclasses import dataclass

import numpy as np

from beltsync.diagram.params import evaluate_raw
from beltsync.diagram.scopes import Raw, is_word_default, raw_overrides, split_overrides
from beltsync.diagram.settings import check_seed, number_field
from beltsync.diagram.tree import Stop
from beltsync.primitives.base import Block
from beltsync.sim.numba_support import type_key
from beltsync.sim.semantics import Rules

__all__ = ["CaseDeriver", "DerivedCase", "NeedsResolution", "StructureChanged",
           "names_in", "rules_for"]

#: Parameter domains whose values are text (as ``resolve.TEXT_DOMAINS``).
_TEXT_DOMAINS = ("choice", "text", "file", "callable")


class NeedsResolution(Exception):
    """This case cannot be derived: resolve it from its file."""


class StructureChanged(Exception):
    """A derived case changes a block's structure (`args[0]`: the block's path)."""


@dataclass
class DerivedCase:
    """One case's run arguments.

    Attributes
    ----------
    params : tuple
        Each flat leaf's parameter tuple, in the layout's order.
    x0 : ndarray, shape (n_states,)
        The initial state.
    threshold, after : float
        The stop condition's threshold and arming time (s).
    seed : float or None
        The diagram's seed parameter.
    changed : tuple of str
        Paths of the leaves made again (the others are the first case's objects).
    """

    params: tuple
    x0: np.ndarray
    threshold: float
    after: float
    seed: object
    changed: tuple


def names_in(raw) -> frozenset:
    """The names a raw YAML value may read from a scope: every name of its expression
    (lists item by item), and the stripped text itself (a text parameter's value is
    looked up whole). Numbers and booleans read nothing."""
    if isinstance(raw, Raw):
        raw = raw.text
    if isinstance(raw, str):
        return _names_of_text(raw)
    if isinstance(raw, (list, tuple)):
        return frozenset().union(*(names_in(item) for item in raw)) if raw else frozenset()
    return frozenset()


@functools.lru_cache(maxsize=4096)
def _names_of_text(text: str) -> frozenset:
    names = {text.strip()}
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return frozenset(names)     # evaluate_raw fails on it, or takes it as a word
    names.update(node.id for node in ast.walk(tree) if isinstance(node, ast.Name))
    return frozenset(names)


def _changed_keys(a: dict, b: dict) -> set:
    """Keys whose raw override differs between `a` and `b` (present in one only, too)."""
    return {k for k in a.keys() | b.keys()
            if k not in a or k not in b or _text(a[k]) != _text(b[k])}


def _text(value):
    return value.text if isinstance(value, Raw) else value


def _under(keys: set, name: str) -> set:
    """The keys below block `name` (``"name.rest"`` -> ``"rest"``)."""
    prefix = name + "."
    return {k[len(prefix):] for k in keys if k.startswith(prefix)}


class CaseDeriver:
    """Derive cases from a resolved first case (see the module docstring).

    Parameters
    ----------
    model : beltsync.diagram.tree.Subsystem
        The first case, resolved (a diagram).
    overrides : dict
        The overrides it was resolved with (``load_model``'s, raw text values).
    layout : Layout
        Its layout (the flat leaves' order of the parameter tuples).
    rules : Rules
        Its stop condition and logged signals.
    """

    def __init__(self, model, overrides: dict, layout, rules):
        self.model, self.layout, self.rules = model, layout, rules
        self.overrides = raw_overrides(dict(overrides))
        leaves = layout.flat.leaves
        self.index = {leaf.path: i for i, leaf in enumerate(leaves)}
        self.params = tuple(leaf.block.params for leaf in leaves)
        self.x0 = layout.initial_state()
        self._specs, self._kinds = {}, {}     # what the walk reads, per spec and type
        spec = model.spec
        self._settings_names = frozenset()
        if spec.solver is not None:
            self._settings_names = frozenset().union(*(
                names_in(getattr(spec.solver, f)) for f in ("step", "stop_time", "rtol",
                                                            "atol")))
        self._stop_names = (names_in(spec.stop.threshold) | names_in(spec.stop.after)
                            if spec.stop is not None else frozenset())

    def derive(self, overrides: dict) -> DerivedCase:
        """The run arguments of the case resolved with `overrides` (raw text values).

        Raises
        ------
        NeedsResolution
            If the case must be resolved from its file.
        StructureChanged
            If a block of the case differs in structure from the first case's.
        """
        case = raw_overrides(dict(overrides))
        changed = _changed_keys(case, self.overrides)
        blocks: dict = {}
        try:
            scope, affected = self._model(self.model, (), case, changed, {}, frozenset(),
                                          blocks)
            threshold, after = self.rules.threshold, self.rules.after
            if affected & self._settings_names:
                raise NeedsResolution("a solver setting may change")
            if affected & self._stop_names:
                threshold, after = self._stop(scope)
        except Exception as error:  # noqa: BLE001 - a load gives the error its message
            raise NeedsResolution(str(error)) from None
        params, x0 = list(self.params), self.x0
        if blocks:
            x0 = x0.copy()
        for path, block in blocks.items():
            i = self.index[path]
            self._same_structure(path, self.layout.flat.leaves[i].block, block)
            params[i] = block.params
            x0[self.layout.state_slice(i)] = block.initial_state()
        seed = scope.get("seed")
        return DerivedCase(tuple(params), x0, threshold, after, seed, tuple(blocks))

    # -- the walk over the resolved tree, in resolve_spec's order ---------------------
    def _static(self, spec):
        """What the walk reads of `spec` on every case, worked out once: its parameters
        (name, raw value, line, the names the value reads) and its blocks (name, spec,
        the names any written parameter reads, the names of each)."""
        found = self._specs.get(id(spec))
        if found is not None:
            return found
        params_spec = dict(spec.parameters)
        lines = dict(spec.parameter_lines)
        if spec.kind == "diagram" and spec.seed is not None:
            params_spec.setdefault("seed", spec.seed)
            lines.setdefault("seed", spec.lines.get("seed"))
        params = [(name, raw, lines.get(name), names_in(raw))
                  for name, raw in params_spec.items()]
        blocks = []
        for name, block_spec in spec.blocks.items():
            each = {key: names_in(raw) for key, raw in block_spec.params.items()}
            blocks.append((name, block_spec, frozenset().union(*each.values()), each))
        found = self._specs[id(spec)] = (params_spec, params, blocks)
        return found

    def _model(self, model, path: tuple, case: dict, changed: set, given: dict,
               given_names: frozenset, blocks: dict) -> tuple[dict, set]:
        """The new scope of `model` (at `path`) and the names evaluated again in it;
        remade primitives go into `blocks` by path. `case` and `changed` are the
        overrides (and the changed keys) relative to this model, `given` the values
        at its use site that changed, `given_names` every parameter given there."""
        spec = model.spec
        params_spec, params, static_blocks = self._static(spec)
        own, per_block = split_overrides(case) if case else ({}, {})
        own_changed = {k for k in changed if "." not in k}
        if any(k not in params_spec for k in own_changed):
            raise NeedsResolution("an override names no parameter")
        scope = model.params
        affected: set = set()
        for name, raw, line, names in params:
            if name in own:
                if name in own_changed or names_in(own[name]) & affected:
                    scope = scope if affected else dict(scope)
                    scope[name] = evaluate_raw(
                        _text(own[name]), scope, file="--set", line=None,
                        field=".".join(path + (name,)),
                        words=is_word_default(params_spec, name))
                    affected.add(name)
            elif name in given_names:
                if name in given or name in own_changed:
                    if name not in given:
                        raise NeedsResolution("an override of a given value removed")
                    scope = scope if affected else dict(scope)
                    scope[name] = given[name]
                    affected.add(name)
            elif name in own_changed or (affected and names & affected):
                scope = scope if affected else dict(scope)
                scope[name] = evaluate_raw(raw, scope, file=spec.file, line=line,
                                           field=f"parameters.{name}")
                affected.add(name)
        if spec.kind == "diagram" and "seed" in affected:
            check_seed(scope["seed"], file="--set", line=None, field="seed")
        heads = {k.partition(".")[0] for k in changed if "." in k}
        if any(name not in spec.blocks for name in heads):
            raise NeedsResolution("an override names no block")
        for name, block_spec, reads, each in static_blocks:
            inner_case = per_block.get(name)
            if not (name in heads or (affected and reads & affected)
                    or (inner_case and affected)):
                continue                     # nothing it reads or is given changed
            inner_case = inner_case or {}
            inner_changed = _under(changed, name) if name in heads else set()
            node = model.nodes[name]
            if node.block is not None:
                self._primitive(node, block_spec, scope, affected, each, inner_case,
                                inner_changed, path + (name,), blocks)
                continue
            inner = node.model
            new_given = {}
            for key, raw in block_spec.params.items():
                if each[key] & affected:
                    words = is_word_default(inner.spec.parameters, key)
                    value = evaluate_raw(raw, scope, file=spec.file,
                                         line=block_spec.param_lines.get(key),
                                         field=f"blocks.{name}.{key}", words=words)
                    if isinstance(value, str) and not words:
                        raise NeedsResolution("a word where a number is expected")
                    new_given[key] = value
            if new_given or inner_changed or inner_case:
                self._model(inner, path + (name,), inner_case, inner_changed, new_given,
                            frozenset(block_spec.params), blocks)
        return scope, affected

    def _primitive(self, node, block_spec, scope: dict, affected: set, each: dict,
                   case: dict, changed: set, path: tuple, blocks: dict) -> None:
        """Make the primitive `node` again if a parameter of it may change (`each`:
        the names each written parameter reads)."""
        base = node.block
        kind = base.type
        declared = self._declared(kind)
        keys = [k for k, names in each.items() if names & affected]
        keys += [k for k, raw in case.items() if k in changed or names_in(raw) & affected]
        keys += [k for k in changed if k not in case]          # an override removed
        if not keys:
            return
        if any(k not in declared or declared[k][1].domain == "file" for k in keys):
            raise NeedsResolution("an unknown or file parameter")
        values = list(base.params[:len(kind.params)])
        where = ".".join(path)
        for key in dict.fromkeys(keys):
            index, par = declared[key]
            text = par.domain in _TEXT_DOMAINS
            if key in case:
                value = evaluate_raw(_text(case[key]), scope, file="--set", line=None,
                                     field=f"{where}.{key}", words=False, text=text)
            elif key in block_spec.params:
                value = evaluate_raw(block_spec.params[key], scope, file=node.file,
                                     line=block_spec.param_lines.get(key),
                                     field=f"blocks.{block_spec.name}.{key}", words=False,
                                     text=text)
            else:
                value = par.default
            values[index] = par.coerce(value, block_spec.name)
        p = kind.make_params(values)
        blocks[where] = Block(name=base.name, type=kind, params=p,
                              inputs=tuple(kind.input_signals(p)),
                              outputs=tuple(kind.output_signals(p)),
                              states=tuple(kind.state_signals(p)),
                              held_states=tuple(kind.held_signals(p)))

    def _declared(self, kind) -> dict:
        found = self._kinds.get(kind)
        if found is None:
            found = self._kinds[kind] = {p.name: (i, p) for i, p in enumerate(kind.params)}
        return found

    def _same_structure(self, path: str, base, block) -> None:
        if (block.inputs != base.inputs or block.outputs != base.outputs
                or block.states != base.states or block.held_states != base.held_states
                or block.sample_period != base.sample_period
                or block.sample_offset != base.sample_offset):
            raise StructureChanged(path)
        # the numba types of the parameters, field by field (a field that is the first
        # case's object has its type)
        if type(block.params) is not type(base.params) or any(
                new is not old and type_key(new) != type_key(old)
                for new, old in zip(block.params, base.params)):
            raise StructureChanged(path)

    def _stop(self, scope: dict) -> tuple[float, float]:
        """The stop condition's threshold and arming time in `scope`, as
        ``resolve_run_settings`` evaluates them."""
        stop, file = self.model.spec.stop, self.model.file
        threshold = number_field(stop.threshold, scope, file, stop.lines.get(stop.direction),
                            f"stop.{stop.direction}")
        after = number_field(stop.after, scope, file, stop.lines.get("after"), "stop.after",
                        nonnegative=True)
        return threshold, after


def rules_for(base_rules, case: DerivedCase, model, layout):
    """`base_rules` (the first case's :class:`~beltsync.sim.semantics.Rules`) for a
    derived case of `model` (the first case) and its `layout`: the case's seed, stop
    threshold and arming time (the rules made again, as ``Rules`` makes them, when the
    threshold or the arming time differs)."""
    seed = case.seed
    if case.threshold == base_rules.threshold and case.after == base_rules.after:
        rules = copy.copy(base_rules)
        rules.seed = int(seed) if isinstance(seed, float) else seed
        return rules
    stop = model.stop
    return Rules(_RulesSource(Stop(stop.signal, case.threshold, stop.direction, case.after),
                              model.fail_on, {"seed": seed}), layout)


@dataclass
class _RulesSource:
    """What :class:`~beltsync.sim.semantics.Rules` reads of a model."""

    stop: object
    fail_on: tuple
    params: dict
