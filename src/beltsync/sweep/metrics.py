"""What a sweep's rows measure: the ``metrics:`` of a study's ``sweep:`` section.

``metrics:`` is a list; each item is one of

- ``final(SIGNAL)``, ``min(SIGNAL)``, ``max(SIGNAL)``: the last, smallest or largest
  logged value of a signal over the run (the rows the run logs, the located stop
  crossing included). ``SIGNAL`` is a log label of the diagram (``tip_speed``), or the
  path a label logs (``tip.speed``), with an element index for a vector signal
  (``theta[1]``, counted from 0 as in wires). The column is named as written
  (``max(theta[1])``); ``{COLUMN: METRIC}`` names it otherwise
  (``{peak_tip_speed: max(tip_speed)}``);
- ``signals``: ``final``, ``min`` and ``max`` of every element of every logged signal
  (the default when a study gives no ``metrics:``);
- ``table3``: the paper's Table 3 columns of an engagement (a diagram logging
  ``theta``, ``theta_dot``, ``tip_speed`` and ``range``, see
  :mod:`beltsync.analysis.engagement`): ``caught``, ``engagement_time_s``,
  ``miss_distance_m``, ``vP_max_m_s`` and the joint angle (deg, unwrapped) and speed
  (rad/s) extremes;
- ``engagement``: what an engagement costs and how it ends
  (:func:`beltsync.analysis.engagement_metrics.design_metrics`; the diagram must log
  :data:`~beltsync.analysis.engagement_metrics.DESIGN_SIGNALS`): ``outcome``,
  ``impact_speed_m_s``, peak torque and joint speed per joint, ``energy_J``,
  ``path_length_m``, the joint speed limit and the time at it, the time without a
  solution.

``final``/``min``/``max`` and ``table3`` come from the batch's per-run extremes, so the
runs keep no log; ``engagement`` integrates over the whole logged run (energy, path
length, times), so a sweep asking for it keeps each run's log while its chunk runs
(memory: chunk x steps x logged values).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
from beltsync.sim.layout import make_layout

__all__ = ["Metric", "MetricSet", "SETS", "FUNCTIONS", "parse_metric", "resolve_metrics",
           "model_metrics",
           "TABLE3_COLUMNS", "ENGAGEMENT_COLUMNS"]

FUNCTIONS = ("final", "min", "max")
SETS = ("signals", "table3", "engagement")

#: Table 3's columns: (name, kind); kinds are "float", "bool" or "text".
TABLE3_COLUMNS = (("caught", "bool"), ("engagement_time_s", "float"),
                  ("miss_distance_m", "float"), ("vP_max_m_s", "float"),
                  ("theta1_min_deg", "float"), ("theta1_max_deg", "float"),
                  ("theta2_min_deg", "float"), ("theta2_max_deg", "float"),
                  ("dtheta1_min_rad_s", "float"), ("dtheta1_max_rad_s", "float"),
                  ("dtheta2_min_rad_s", "float"), ("dtheta2_max_rad_s", "float"))

#: The engagement set's columns (joints numbered 1 and 2, as in the paper).
ENGAGEMENT_COLUMNS = (("outcome", "text"), ("impact_speed_m_s", "float"),
                      ("peak_torque1_N_m", "float"), ("peak_torque2_N_m", "float"),
                      ("peak_joint_speed1_rad_s", "float"),
                      ("peak_joint_speed2_rad_s", "float"),
                      ("max_joint_speed_rad_s", "float"), ("energy_J", "float"),
                      ("path_length_m", "float"), ("within_joint_speed_limit", "bool"),
                      ("joint_limit_time_s", "float"), ("no_solution_time_s", "float"))

_FORM = re.compile(r"\s*(?P<function>[A-Za-z_]\w*)\s*\(\s*(?P<signal>[A-Za-z_][\w.]*)"
                   r"\s*(?:\[\s*(?P<element>\d+)\s*\])?\s*\)\s*")


@dataclass(frozen=True)
class Metric:
    """One extreme metric: `function` (final, min, max) of element `element` (None:
    a scalar signal) of the logged signal `label`, in the column `column`."""

    column: str
    function: str
    label: str
    element: int | None


def parse_metric(text: str) -> tuple:
    """``(function, signal, element)`` of ``"max(theta[1])"``.

    Raises
    ------
    ValueError
        For text of another form, or a function other than final, min, max.
    """
    match = _FORM.fullmatch(text) if isinstance(text, str) else None
    if match is None:
        raise ValueError(f"{text!r}: expected final(SIGNAL), min(SIGNAL), max(SIGNAL) "
                         f"(SIGNAL a log label, SIGNAL[k] for an element) or a set "
                         f"({', '.join(SETS)})")
    if match["function"] not in FUNCTIONS:
        raise ValueError(f"unknown metric {match['function']!r} in {text!r} (one of "
                         f"{', '.join(FUNCTIONS)}, or a set: {', '.join(SETS)})")
    element = match["element"]
    return match["function"], match["signal"], None if element is None else int(element)


@dataclass(frozen=True)
class MetricSet:
    """The metrics of a sweep, resolved against one diagram's log.

    Attributes
    ----------
    extremes : tuple of Metric
        The ``final``/``min``/``max`` columns (``signals`` expanded into them).
    table3, engagement : bool
        Whether those sets are asked for.
    order : tuple
        The columns' order: each entry a Metric, ``"table3"`` or ``"engagement"``.
    """

    extremes: tuple = ()
    table3: bool = False
    engagement: bool = False
    order: tuple = ()

    @property
    def needs_log(self) -> bool:
        """Whether the runs must keep their logs (the engagement set integrates)."""
        return self.engagement

    def columns(self) -> tuple:
        """``(name, kind)`` of every metric column, in order."""
        sets = {"table3": TABLE3_COLUMNS, "engagement": ENGAGEMENT_COLUMNS}
        out = []
        for entry in self.order or self.extremes:
            out += list(sets[entry]) if isinstance(entry, str) else [(entry.column, "float")]
        return tuple(out)

    def from_extremes(self, final: dict, low: dict, high: dict, stop_reason: str,
                      stop_time: float) -> dict:
        """The extreme and Table 3 columns of one run from its per-signal last, smallest
        and largest values (``{label: float or array}``, as a batch keeps them)."""
        tables = {"final": final, "min": low, "max": high}
        row = {}
        for m in self.extremes:
            value = np.asarray(tables[m.function][m.label], dtype=float).reshape(-1)
            row[m.column] = float(value[0 if m.element is None else m.element])
        if self.table3:
            caught = stop_reason == "condition"
            theta_low, theta_high = (np.asarray(low["theta"], float),
                                     np.asarray(high["theta"], float))
            speed_low, speed_high = (np.asarray(low["theta_dot"], float),
                                     np.asarray(high["theta_dot"], float))
            row.update({
                "caught": bool(caught),
                "engagement_time_s": float(stop_time) if caught else None,
                "miss_distance_m": float(np.asarray(low["range"]).reshape(-1)[0]),
                "vP_max_m_s": float(np.asarray(high["tip_speed"]).reshape(-1)[0]),
                # the extremes of the degrees are the degrees of the extremes (monotone)
                "theta1_min_deg": float(np.degrees(theta_low[0])),
                "theta1_max_deg": float(np.degrees(theta_high[0])),
                "theta2_min_deg": float(np.degrees(theta_low[1])),
                "theta2_max_deg": float(np.degrees(theta_high[1])),
                "dtheta1_min_rad_s": float(speed_low[0]),
                "dtheta1_max_rad_s": float(speed_high[0]),
                "dtheta2_min_rad_s": float(speed_low[1]),
                "dtheta2_max_rad_s": float(speed_high[1])})
        return row

    def from_result(self, result) -> dict:
        """Every metric column of one whole run (a
        :class:`~beltsync.sim.results.Run`)."""
        final, low, high = {}, {}, {}
        for label, values in result.signals.items():
            values = np.asarray(values, dtype=float)
            if values.shape[0] == 0:
                continue
            final[label], low[label], high[label] = (values[-1], values.min(axis=0),
                                                     values.max(axis=0))
        row = self.from_extremes(final, low, high, result.stop_reason, result.stop_time)
        if self.engagement:
            row.update(engagement_columns(result))
        return row


def engagement_columns(result) -> dict:
    """The engagement set's columns of one run (see the module docstring)."""
    from beltsync.analysis.engagement_metrics import design_metrics
    metrics = design_metrics(result)
    torque, speed = metrics["peak_torque_N_m"], metrics["peak_joint_speed_rad_s"]
    return {"outcome": metrics["outcome"], "impact_speed_m_s": metrics["impact_speed_m_s"],
            "peak_torque1_N_m": torque[0], "peak_torque2_N_m": torque[1],
            "peak_joint_speed1_rad_s": speed[0], "peak_joint_speed2_rad_s": speed[1],
            "max_joint_speed_rad_s": metrics["max_joint_speed_rad_s"],
            "energy_J": metrics["energy_J"], "path_length_m": metrics["path_length_m"],
            "within_joint_speed_limit": metrics["within_joint_speed_limit"],
            "joint_limit_time_s": metrics["joint_limit_time_s"],
            "no_solution_time_s": metrics["no_solution_time_s"]}


def resolve_metrics(items, logged: dict, paths: dict) -> MetricSet:
    """Check the study's metric `items` against a diagram's log.

    Parameters
    ----------
    items : sequence
        ``(column or None, text)`` per item of ``metrics:`` (a set's name, or a metric).
    logged : dict
        ``{label: size}`` of the diagram's logged signals, in log order.
    paths : dict
        ``{path: label}``: the signal path each label logs (``tip.speed``).

    Returns
    -------
    MetricSet

    Raises
    ------
    ValueError
        ``(position, message)`` as its args: the item's position in the list and what is
        wrong with it (an unknown metric or signal, an element out of range, a set the
        diagram's log cannot give, a column named twice).
    """
    from beltsync.analysis.engagement import ENGAGEMENT_SIGNALS
    from beltsync.analysis.engagement_metrics import DESIGN_SIGNALS
    extremes, table3, engagement, order = [], False, False, []
    for position, (column, text) in enumerate(items):
        if column is None and text in SETS:
            if text == "signals":
                for label, size in logged.items():
                    for k in ([None] if size == 1 else range(size)):
                        for function in FUNCTIONS:
                            name = label if k is None else f"{label}[{k}]"
                            extremes.append(Metric(f"{function}({name})", function, label, k))
                            order.append(extremes[-1])
                _check_unique(extremes, position)
                continue
            needed = ENGAGEMENT_SIGNALS if text == "table3" else DESIGN_SIGNALS
            missing = [label for label in needed if label not in logged]
            if missing:
                raise ValueError(position, f"{text} needs the diagram to log "
                                 f"{', '.join(needed)} (it does not log "
                                 f"{', '.join(missing)})")
            if (text == "table3" and table3) or (text == "engagement" and engagement):
                raise ValueError(position, f"the set {text!r} is asked for twice")
            table3, engagement = table3 or text == "table3", engagement or text == "engagement"
            order.append(text)
            continue
        try:
            function, signal, element = parse_metric(text)
        except ValueError as error:
            raise ValueError(position, str(error)) from None
        label = signal if signal in logged else paths.get(signal)
        if label is None:
            raise ValueError(position, f"no logged signal {signal!r} (the diagram logs "
                             f"{', '.join(logged) or 'nothing'})")
        size = logged[label]
        if element is None and size != 1:
            raise ValueError(position, f"{signal!r} has {size} elements: name one, "
                             f"{signal}[0] to {signal}[{size - 1}]")
        if element is not None and element >= size:
            raise ValueError(position, f"{signal}[{element}]: {signal!r} has "
                             f"{size} element{'s' if size > 1 else ''} (0 to {size - 1})")
        if size == 1:
            element = None
        extremes.append(Metric(column or "".join(text.split()), function, label, element))
        order.append(extremes[-1])
        _check_unique(extremes, position)
    return MetricSet(tuple(extremes), table3, engagement, tuple(order))


def _check_unique(extremes: list, position: int) -> None:
    names = [m.column for m in extremes]
    taken = {name for name, _ in TABLE3_COLUMNS + ENGAGEMENT_COLUMNS}
    for i, name in enumerate(names):
        if name in names[:i] or name in taken:
            raise ValueError(position, f"the column {name!r} is asked for twice")


def model_metrics(items, model) -> MetricSet:
    """:func:`resolve_metrics` of `items` against the log of `model` (a resolved
    diagram); raises its ValueError."""
    log = make_layout(model, model.solver.step).log
    logged = {label: size for label, (_, size) in log.items()}
    paths = {}
    for label, ref in (model.spec.log or {}).items():
        paths.setdefault(str(ref), label)
    return resolve_metrics(items, logged, paths)
