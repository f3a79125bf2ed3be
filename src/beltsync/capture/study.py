"""Capture-region maps: where each guidance law catches the slot (``studies/capture.yaml``).

A capture study is the ``capture:`` mapping of a study file's ``guidance:`` section
(``beltsync.capture.report``; the study file is also a report: ``beltsync report
studies/capture.yaml``)::

    study: capture_maps
    ...
    guidance:
      ...
      capture:
        grid: {x: [-2.5, 2.5], y: [-2.5, 2.5], points: 40}  # cell centres, points^2
        maps:                          # each: every law x belt speed x v_Pe, on the grid
          - {laws: [lhg, pursuit, pn, soft], v_belt: [0.5, 1.5, 2.5], v_Pe: [3.0]}
        limits:                        # the belt speed up to which a law catches from
          law: lhg                     # given start points (a ladder of speeds)
          points: [[-0.5, -0.5], [-1.0, -0.5]]
          v_Pe: [1.0, 3.0, 3.75, 4.25]
          v_belt: {from: 0.25, to: 4.0, step: 0.25}
        seed: 1                        # noise realisation of every run
        out: ../reports/capture        # where the tables and figures go

``capture:`` may instead name another study file whose section it is.

``python -m beltsync.capture studies/capture.yaml`` runs it (:func:`run_capture`) and
writes ``capture.csv`` (one row per run, unreachable start points included, a failed
run a row with its reason), ``limits.csv``, ``summary.csv`` and ``summary.txt`` (the
capture fraction and medians per law, belt speed and v_Pe), ``capture.parquet`` where
pyarrow is installed, and the maps (``map_*.png``, :mod:`beltsync.capture.figures`).
"""

from __future__ import annotations

import csv
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from beltsync.capture.laws import LAWS
from beltsync.capture.runs import ROW_FIELDS, grid_points, run_rows
from beltsync.diagram.yamlio import LineDict, LineList, load_yaml
from beltsync.errors import DiagramError

__all__ = ["CaptureStudy", "load_capture", "grid_points", "map_tasks", "limit_tasks",
           "run_capture", "stored_rows", "summarise", "belt_limits", "read_rows", "write_rows"]

_KEYS = ("grid", "maps", "limits", "seed", "out")


@dataclass(frozen=True)
class CaptureStudy:
    """A capture study file, checked."""

    name: str
    file: str
    grid: tuple            # (x_min, x_max, y_min, y_max, points)
    maps: tuple            # of (laws, v_belt values, v_Pe values)
    limits: dict | None    # law, points, v_Pe, v_belt (list)
    seed: int
    out: Path

    def fingerprints(self) -> dict:
        """What the stored rows depend on, as texts: ``maps`` for ``capture.csv`` (grid,
        maps, seed), ``limits`` for ``limits.csv`` (the ladder, seed). Stored rows belong
        to this study when their fingerprint matches (``fingerprint.json``)."""
        return {"maps": json.dumps({"grid": self.grid, "maps": self.maps,
                                    "seed": self.seed}),
                "limits": json.dumps({"limits": self.limits, "seed": self.seed})}


def _fail(message, file, line, field):
    raise DiagramError(message, file=file, line=line, field=field)


def _numbers(value, file, line, field, positive=False) -> list:
    if not isinstance(value, list) or not value or any(
            isinstance(v, bool) or not isinstance(v, (int, float)) for v in value):
        _fail("expected a list of numbers", file, line, field)
    if positive and any(v <= 0 for v in value):
        _fail("expected positive numbers", file, line, field)
    return [float(v) for v in value]


def load_capture(path) -> CaptureStudy:
    """Read and check a capture study: the ``guidance: capture:`` section of a study
    file (format in the module docstring), or of the study file it names.

    Raises
    ------
    DiagramError
        ``FILE:LINE: FIELD: what is wrong`` for the first problem.
    """
    path = Path(path)
    file = str(path)
    top = load_yaml(path)
    if not isinstance(top, LineDict) or "study" not in top:
        _fail("a study file starts with 'study: NAME'", file, 1, "study")
    guidance = top.get("guidance")
    if not isinstance(guidance, LineDict) or "capture" not in guidance:
        _fail("expected a 'guidance:' section with 'capture:'", file, top.line, "guidance")
    data = guidance["capture"]
    if isinstance(data, str):
        return load_capture((path.resolve().parent / data).resolve())
    return capture_from_mapping(data, str(top["study"]), file, path.resolve().parent)


def capture_from_mapping(data, name: str, file: str, base: Path) -> CaptureStudy:
    """Check a ``capture:`` mapping of `file` (paths relative to `base`)."""
    if not isinstance(data, LineDict):
        _fail("expected {grid, maps, limits, seed, out}", file, None, "guidance.capture")
    for key in data:
        if key not in _KEYS:
            _fail(f"unknown key {key!r} (allowed: {', '.join(_KEYS)})", file,
                  data.line_of(key), f"guidance.capture.{key}")
    grid = data.get("grid")
    if not isinstance(grid, LineDict) or set(grid) != {"x", "y", "points"}:
        _fail("expected {x: [min, max], y: [min, max], points: N}", file,
              data.line_of("grid") if "grid" in data else data.line,
              "guidance.capture.grid")
    x = _numbers(grid["x"], file, grid.line_of("x"), "guidance.capture.grid.x")
    y = _numbers(grid["y"], file, grid.line_of("y"), "guidance.capture.grid.y")
    points = grid["points"]
    if len(x) != 2 or len(y) != 2 or x[0] >= x[1] or y[0] >= y[1]:
        _fail("expected [min, max] with min < max", file, grid.line, "guidance.capture.grid")
    if isinstance(points, bool) or not isinstance(points, int) or points < 2:
        _fail(f"expected a whole number >= 2, got {points!r}", file,
              grid.line_of("points"), "guidance.capture.grid.points")
    maps = []
    items = data.get("maps")
    if not isinstance(items, LineList) or not items:
        _fail("expected a list of {laws: [...], v_belt: [...], v_Pe: [...]}", file,
              data.line_of("maps") if "maps" in data else data.line,
              "guidance.capture.maps")
    for i, item in enumerate(items):
        where = f"guidance.capture.maps[{i}]"
        if not isinstance(item, LineDict) or set(item) != {"laws", "v_belt", "v_Pe"}:
            _fail("expected {laws: [...], v_belt: [...], v_Pe: [...]}", file,
                  items.line_of(i), where)
        laws = item["laws"]
        if not isinstance(laws, list) or not laws or any(law not in LAWS for law in laws):
            _fail(f"expected a list of laws ({', '.join(LAWS)})", file,
                  item.line_of("laws"), f"{where}.laws")
        maps.append((tuple(laws),
                     tuple(_numbers(item["v_belt"], file, item.line_of("v_belt"),
                                    f"{where}.v_belt", positive=True)),
                     tuple(_numbers(item["v_Pe"], file, item.line_of("v_Pe"),
                                    f"{where}.v_Pe", positive=True))))
    limits = None
    if "limits" in data:
        spec = data["limits"]
        if not isinstance(spec, LineDict) or set(spec) != {"law", "points", "v_Pe",
                                                           "v_belt"}:
            _fail("expected {law, points, v_Pe, v_belt: {from, to, step}}", file,
                  data.line_of("limits"), "guidance.capture.limits")
        if spec["law"] not in LAWS:
            _fail(f"expected one of {', '.join(LAWS)}", file, spec.line_of("law"),
                  "guidance.capture.limits.law")
        pts = spec["points"]
        if not isinstance(pts, list) or not pts or any(
                not isinstance(p, list) or len(p) != 2 for p in pts):
            _fail("expected a list of [x, y] points (m)", file, spec.line_of("points"),
                  "guidance.capture.limits.points")
        ladder = spec["v_belt"]
        if not isinstance(ladder, dict) or set(ladder) != {"from", "to", "step"} or any(
                isinstance(v, bool) or not isinstance(v, (int, float)) or v <= 0
                for v in ladder.values()) or ladder["from"] > ladder["to"]:
            _fail("expected {from: v, to: v, step: dv}, positive, from <= to", file,
                  spec.line_of("v_belt"), "guidance.capture.limits.v_belt")
        n = int(math.floor((ladder["to"] - ladder["from"]) / ladder["step"] + 1e-9)) + 1
        limits = {"law": spec["law"],
                  "points": [tuple(_numbers(p, file, spec.line_of("points"),
                                            "guidance.capture.limits.points")) for p in pts],
                  "v_Pe": _numbers(spec["v_Pe"], file, spec.line_of("v_Pe"),
                                   "guidance.capture.limits.v_Pe", positive=True),
                  "v_belt": [round(ladder["from"] + k * ladder["step"], 10)
                             for k in range(n)]}
    seed = data.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        _fail(f"expected a whole number >= 0, got {seed!r}", file, data.line_of("seed"),
              "guidance.capture.seed")
    out = base / str(data.get("out", f"../reports/{name}"))
    return CaptureStudy(name, file, (x[0], x[1], y[0], y[1], int(points)), tuple(maps),
                        limits, int(seed), out.resolve())


def map_tasks(study: CaptureStudy) -> list:
    """Every run of the maps: law x belt speed x v_Pe x grid point."""
    xs, ys = grid_points(study.grid)
    tasks = []
    for laws, belts, engagement_speeds in study.maps:
        for law in laws:
            for v_belt in belts:
                for v_Pe in engagement_speeds:
                    for y in ys:
                        for x in xs:
                            tasks.append({"law": law, "x_P0": float(x), "y_P0": float(y),
                                          "v_belt": v_belt, "v_Pe": v_Pe,
                                          "seed": study.seed})
    return tasks


def limit_tasks(study: CaptureStudy) -> list:
    """The runs of ``limits``: each start point x v_Pe x the ladder of belt speeds."""
    if study.limits is None:
        return []
    spec = study.limits
    return [{"law": spec["law"], "x_P0": x, "y_P0": y, "v_belt": v_belt, "v_Pe": v_Pe,
             "seed": study.seed}
            for (x, y) in spec["points"] for v_Pe in spec["v_Pe"]
            for v_belt in spec["v_belt"]]


def write_rows(rows: list, path: Path, parquet: bool = True) -> list:
    """Write rows as CSV (and Parquet beside it where pyarrow is installed); returns
    the files written."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="", encoding="utf-8") as stream:
        writer = csv.DictWriter(stream, fieldnames=ROW_FIELDS)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ("" if row.get(k) is None else row.get(k))
                             for k in ROW_FIELDS})
    files = [path]
    if parquet:
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            return files
        table = pa.Table.from_pylist([{k: row.get(k) for k in ROW_FIELDS} for row in rows])
        pq.write_table(table, path.with_suffix(".parquet"))
        files.append(path.with_suffix(".parquet"))
    return files


_NUMERIC = {f for f in ROW_FIELDS if f not in ("law", "outcome", "stop_reason", "message",
                                              "within_joint_speed_limit")}


def read_rows(path: Path) -> list:
    """Rows of a CSV written by :func:`write_rows`, with numbers and booleans."""
    rows = []
    with open(path, newline="", encoding="utf-8") as stream:
        for raw in csv.DictReader(stream):
            row = {}
            for k, v in raw.items():
                if v == "":
                    row[k] = None
                elif k in _NUMERIC:
                    row[k] = float(v)
                elif k == "within_joint_speed_limit":
                    row[k] = v == "True"
                else:
                    row[k] = v
            rows.append(row)
    return rows


def _median(values) -> float | None:
    values = [v for v in values if v is not None]
    return float(np.median(values)) if values else None


def summarise(rows: list) -> list:
    """Per law, belt speed and v_Pe: reachable start points, the capture fraction,
    the medians over the catches of engagement time, impact speed and peak torque
    (larger joint), the share of catches within the joint speed limit, and the count of
    each miss reason."""
    groups = {}
    for row in rows:
        groups.setdefault((row["law"], row["v_belt"], row["v_Pe"]), []).append(row)
    out = []
    for (law, v_belt, v_Pe), group in groups.items():
        runs = [r for r in group if r["outcome"] != "unreachable"]
        catches = [r for r in runs if r["outcome"] == "catch"]
        torque = [max(r["peak_torque1_N_m"], r["peak_torque2_N_m"]) for r in catches]
        entry = {"law": law, "v_belt": v_belt, "v_Pe": v_Pe, "points": len(runs),
                 "capture_fraction": len(catches) / len(runs) if runs else None,
                 "median_time_s": _median([r["engagement_time_s"] for r in catches]),
                 "median_impact_speed_m_s": _median([r["impact_speed_m_s"]
                                                     for r in catches]),
                 "median_peak_torque_N_m": _median(torque),
                 "within_limit_fraction": (sum(bool(r["within_joint_speed_limit"])
                                               for r in catches) / len(catches)
                                           if catches else None)}
        for reason in ("no_solution", "joint_limit", "time_out", "error"):
            entry[reason] = sum(r["outcome"] == reason for r in runs)
        out.append(entry)
    order = {law: i for i, law in enumerate(LAWS)}
    return sorted(out, key=lambda e: (order.get(e["law"], 99), e["v_belt"], e["v_Pe"]))


def belt_limits(rows: list) -> list:
    """From the ladder runs: per start point and v_Pe, the largest belt speed up to
    which every speed of the ladder caught (None if the lowest missed), and the belt
    speeds above it that caught all the same."""
    groups = {}
    for row in rows:
        groups.setdefault((row["x_P0"], row["y_P0"], row["v_Pe"]), []).append(row)
    out = []
    for (x, y, v_Pe), group in groups.items():
        group = sorted(group, key=lambda r: r["v_belt"])
        limit = None
        for r in group:
            if r["outcome"] != "catch":
                break
            limit = r["v_belt"]
        above = [r["v_belt"] for r in group
                 if r["outcome"] == "catch" and (limit is None or r["v_belt"] > limit)]
        first_miss = next((r for r in group if r["outcome"] != "catch"), None)
        out.append({"law": group[0]["law"], "x_P0": x, "y_P0": y, "v_Pe": v_Pe,
                    "catches_up_to_m_s": limit, "also_catches_at": above,
                    "first_miss_m_s": first_miss["v_belt"] if first_miss else None,
                    "first_miss_outcome": first_miss["outcome"] if first_miss else None,
                    "ladder": [r["v_belt"] for r in group]})
    return out


def summary_text(summary: list, limits: list) -> str:
    """The summary and the limits as a plain-text table."""
    lines = [f"{'law':8} {'v_belt':>6} {'v_Pe':>5} {'points':>6} {'capture':>7} "
             f"{'T_med':>6} {'dv_med':>7} {'tau_med':>8} {'in_lim':>6} "
             f"{'no_sol':>6} {'j_lim':>5} {'t_out':>5} {'err':>4}"]

    def f(v, fmt):
        return "-" if v is None else format(v, fmt)
    for e in summary:
        lines.append(f"{e['law']:8} {e['v_belt']:6.2f} {e['v_Pe']:5.2f} {e['points']:6d} "
                     f"{f(e['capture_fraction'], '7.3f')} {f(e['median_time_s'], '6.3f')} "
                     f"{f(e['median_impact_speed_m_s'], '7.3f')} "
                     f"{f(e['median_peak_torque_N_m'], '8.0f')} "
                     f"{f(e['within_limit_fraction'], '6.3f')} {e['no_solution']:6d} "
                     f"{e['joint_limit']:5d} {e['time_out']:5d} {e['error']:4d}")
    if limits:
        lines += ["", "belt speed up to which the law catches from each start point "
                      "(every ladder speed up to it caught):"]
        for e in limits:
            above = ", ".join(f"{v:g}" for v in e["also_catches_at"]) or "none"
            lines.append(f"  {e['law']} from ({e['x_P0']:g}, {e['y_P0']:g}) m, v_Pe "
                         f"{e['v_Pe']:g} m/s: up to {f(e['catches_up_to_m_s'], 'g')} m/s; "
                         f"first miss {f(e['first_miss_m_s'], 'g')} m/s "
                         f"({e['first_miss_outcome'] or '-'}); catches above: {above}")
    return "\n".join(lines)


def stored_rows(study: CaptureStudy) -> dict:
    """The rows in ``study.out`` that belong to `study`: ``{"maps": rows}`` and/or
    ``{"limits": rows}``, each present only where its fingerprint matches."""
    out = study.out
    try:
        stored = json.loads((out / "fingerprint.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    found = {}
    for part, name in (("maps", "capture.csv"), ("limits", "limits.csv")):
        if isinstance(stored, dict) and stored.get(part) == study.fingerprints()[part]:
            try:
                found[part] = read_rows(out / name)
            except OSError:
                pass
    return found


def run_capture(study: CaptureStudy, jobs: int = 0, progress=None,
                figures: bool = True, reuse: tuple = ()) -> dict:
    """Run the maps and the limits of `study` and write everything into ``study.out``.

    Parameters
    ----------
    study : CaptureStudy
        From :func:`load_capture`; its ``out`` folder receives the tables and
        figures.
    jobs : int
        Worker processes, as :func:`beltsync.capture.runs.run_rows` takes them.
    progress : callable, optional
        Called with ``(done, total)`` as rows come in.
    figures : bool
        Also draw the map figures.
    reuse : tuple of {"maps", "limits"}
        Parts whose rows are taken from ``study.out`` instead of run, where they belong
        to this study (:func:`stored_rows`); the others are run.

    Returns
    -------
    dict
        ``rows``, ``limit_rows``, ``summary``, ``limits``, ``seconds``, ``runs_per_s``,
        ``ran`` (the parts run), ``files``, ``text``.
    """
    start = time.perf_counter()
    stored = {k: v for k, v in stored_rows(study).items() if k in reuse}
    ran_parts = [part for part in ("maps", "limits") if part not in stored]
    rows = stored.get("maps") or run_rows(map_tasks(study), jobs=jobs, progress=progress)
    limit_rows = stored.get("limits")
    if limit_rows is None:
        limit_rows = run_rows(limit_tasks(study), jobs=jobs, progress=progress)
    seconds = time.perf_counter() - start
    summary = summarise(rows)
    limits = belt_limits(limit_rows)
    out = study.out
    files = write_rows(rows, out / "capture.csv") + write_rows(limit_rows,
                                                               out / "limits.csv")
    with open(out / "summary.csv", "w", newline="", encoding="utf-8") as stream:
        writer = csv.DictWriter(stream, fieldnames=list(summary[0]))
        writer.writeheader()
        writer.writerows(summary)
    ran = sum(r["outcome"] != "unreachable" for part, group in
              (("maps", rows), ("limits", limit_rows)) if part in ran_parts for r in group)
    text = summary_text(summary, limits)
    text += (f"\n\nthis command ran {', '.join(ran_parts) or 'nothing'}: {ran} runs in "
             f"{seconds:.0f} s, {ran / max(seconds, 1e-9):.1f} runs/s"
             + (f"; reused the stored {', '.join(stored)}" if stored else ""))
    (out / "summary.txt").write_text(text + "\n", encoding="utf-8")
    (out / "fingerprint.json").write_text(json.dumps(study.fingerprints()), encoding="utf-8")
    files += [out / "summary.csv", out / "summary.txt"]
    if figures:
        from beltsync.capture.figures import capture_maps
        files += capture_maps(rows, study, out)
    return {"rows": rows, "limit_rows": limit_rows, "summary": summary, "limits": limits,
            "seconds": seconds, "runs_per_s": ran / max(seconds, 1e-9), "ran": ran_parts,
            "files": files, "text": text}
