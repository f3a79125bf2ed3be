"""Why a Table 3 cell of the reproduction is outside tolerance.

:data:`EXPLANATIONS` maps ``(configuration, column)`` to a text; the report shows the
text of every cell outside tolerance, and :data:`FALLBACK` (or :data:`NOISE_FALLBACK`
when the noise spread over seeds covers the deviation) for a cell with none. Texts are
formatted with ``str.format`` and these fields: ``ours``, ``paper``, ``deviation``,
``tolerance`` (the cell's, in its unit), ``unit``, ``unwrapped`` (our value of the
same column with unwrapped angles), ``noise_std`` (its standard deviation over the
noise seeds, or "-"), all numbers formatted with 3 decimals.
"""

from __future__ import annotations

__all__ = ["EXPLANATIONS", "EXPLAINED_NOT_REPRODUCED", "FALLBACK", "NOISE_FALLBACK",
           "explain"]

_DTHETA2_MIN = (
    "Explained, not reproduced. The joint-2 speed minimum is the elbow folding, and "
    "for the two-link arm the elbow's speed is the tip's radial speed (toward the base) "
    "divided by a lever a1 a2 |sin theta2| / r, about 1.2 m over the fold: the paper's "
    "minimum needs the tip moving toward the base 3 to 5 times faster during the fold "
    "than ours does, while the fold's depth (the theta2 minimum) agrees. No Table 2 of "
    "the seed-mean study brings it inside without losing four or more other cells "
    "(the ceiling of beltsync reproduce --study select), nor the start-up form, a "
    "faster start, the speed limit, the noise, a speed estimated from the noisy angles "
    "(it would lift every maximum above 26 rad/s), the sample times, the gain period, "
    "the friction or the catch rule. A slower feedforward (tau_f of 10-30 ms, or none) "
    "deepens the minimum only at the end of the engagement, where the elbow swings "
    "back, and costs more cells elsewhere (beltsync reproduce --study fold and --study "
    "elbow; docs/reproduction.md). It is systematic, not noise (spread over seeds: "
    "{noise_std} rad/s).")

_THETA1_MIN_CONF5 = (
    "Table 3 gives configuration 5 a joint-1 angle minimum of -90 deg and maximum of "
    "180 deg, while its joint-1 speed maximum of 0 says the joint only turns clockwise "
    "from its start of -90 deg. The cell fits no angle convention (docs/reproduction.md): "
    "unwrapped, a joint that only turns clockwise from -90 deg has its minimum far below "
    "-90 deg (ours {unwrapped} deg) and its maximum at -90 deg; wrapped to (-180, 180] "
    "deg, the angle passes -180 deg and jumps to +180 deg, so the minimum is near -180 "
    "deg (ours {ours} deg). The report uses the wrapped convention, in which the "
    "maximum agrees with the paper's 180 deg; the minimum cannot agree in either.")

_VP_MAX_CONF4 = (
    "Configuration 4's tip speed peaks lower than the paper's, in the final approach "
    "(ours {ours} m/s, the paper's {paper}, tolerance {tolerance}; spread over seeds "
    "{noise_std} m/s). The chosen Table 2 has it inside on few seeds; a belt at 0.5 m/s "
    "with v_Pe 4.0 m/s has it on most, but loses as much elsewhere (8.00 cells on the "
    "seed mean against 8.10; the ceiling of beltsync reproduce --study select, "
    "docs/reproduction.md).")

#: ``{(configuration, column): text}``; see the module docstring for the fields.
EXPLANATIONS = {
    **{(conf, "dtheta2_min_rad_s"): _DTHETA2_MIN for conf in (1, 2, 3, 4)},
    (5, "theta1_min_deg"): _THETA1_MIN_CONF5,
    (4, "vP_max_m_s"): _VP_MAX_CONF4,
}

#: The cells whose deviation has a cause the model explains but cannot remove (the
#: elbow's fold, :mod:`beltsync_assembly_line.paper.fold`): the report marks them apart.
EXPLAINED_NOT_REPRODUCED = frozenset((conf, "dtheta2_min_rad_s") for conf in (1, 2, 3, 4))

#: For a cell outside tolerance that has no text of its own.
FALLBACK = (
    "No cause specific to this cell has been identified (ours {ours}, the paper's "
    "{paper}, tolerance {tolerance} {unit}). The noise spread over seeds ({noise_std} "
    "{unit}) does not account for the deviation, so it comes from a modelling choice "
    "the paper leaves open (see the last section) or from a value of the lost Table 2.")

#: For a cell outside tolerance whose deviation is within twice the noise spread.
NOISE_FALLBACK = (
    "The deviation ({deviation} {unit}) is within twice the spread over noise seeds "
    "({noise_std} {unit}): another noise realisation can bring this cell inside the "
    "tolerance of {tolerance} {unit}.")


def _f(value) -> str:
    return "-" if value is None else f"{value:.3f}"


def explain(conf: int, column: str, row: dict) -> str:
    """The explanation of `column` of configuration `conf` being outside tolerance.

    Parameters
    ----------
    conf : int
        Configuration number.
    column : str
        A Table 3 column (``beltsync_assembly_line.paper.table3.COLUMNS``).
    row : dict
        The configuration's row of :func:`beltsync_assembly_line.paper.reproduce.reproduce`
        (``ours``, ``paper``, ``deviation``, ``unwrapped``, ``noise``).
    """
    from beltsync.analysis.engagement import UNITS
    from beltsync_assembly_line.paper.table3 import tolerance
    noise = (row.get("noise") or {}).get(column) or {}
    std = noise.get("std")
    deviation = row["deviation"][column]
    fields = {"ours": _f(row["ours"][column]), "paper": _f(row["paper"][column]),
              "deviation": _f(deviation),
              "tolerance": _f(tolerance(column, row["paper"][column])),
              "unit": UNITS[column], "unwrapped": _f(row["unwrapped"][column]),
              "noise_std": _f(std)}
    text = EXPLANATIONS.get((conf, column))
    if text is None:
        covered = std is not None and deviation is not None and abs(deviation) <= 2 * std
        text = NOISE_FALLBACK if covered else FALLBACK
    return text.format(**fields)
