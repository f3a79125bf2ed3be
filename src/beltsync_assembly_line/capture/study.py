"""Capture-region maps: where each guidance law catches the slot (``studies/capture.yaml``).

A capture study is the ``capture:`` mapping of a study file's ``guidance:`` section
(``beltsync_assembly_line.capture.report``; the study file is also a report: ``beltsync report
studies/capture.yaml``)::

    study: capture_maps
    ...
    guidance:
      ...
      capture:
        maps: [capture_map.yaml, capture_map_lhg.yaml]   # sweep studies: each a map group
        limits: capture_limits.yaml                      # a sweep study: the belt speed
                                                         # ladder from given start points
        out: ../reports/capture                          # where tables and figures go

``capture:`` may instead name another study file whose section it is. Each map and the
limits are sweeps (``beltsync sweep FILE``, :mod:`beltsync.sweep`) of the engagement
with a choice of diagrams named by law (``diagram: {lhg: ..., soft: {file: ...,
blocks: {guidance: {type: guidance_soft, ...}}}}``) and the metrics ``table3`` and
``engagement``. A map sweeps ``x_P0`` and ``y_P0`` over evenly spaced cell centres
(``{from, to, count}``: the figures' cells), ``v_belt`` and ``v_Pe``; the limits sweep
the start points (``x_P0``, ``y_P0``), ``v_Pe`` and a ladder of ``v_belt``.

``python -m beltsync_assembly_line.capture studies/capture.yaml`` runs each sweep whose table is not
in ``out/<sweep study>/`` already (``runs.parquet`` with the sweep's fingerprint in
``summary.json``, as ``beltsync sweep FILE --out out/<sweep study>`` writes it, on any
scheduler), then reads the tables (:func:`run_capture`) and writes ``capture.csv`` (one
row per run: unreachable start points and failed runs included),
``limits.csv``, ``summary.csv`` and ``summary.txt`` (the capture fraction and medians
per law, belt speed and v_Pe), and the maps (``map_*.png``,
:mod:`beltsync_assembly_line.capture.figures`).
"""

from __future__ import annotations

import csv
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from beltsync_assembly_line.capture.laws import LAWS
from beltsync_assembly_line.capture.runs import ROW_FIELDS, capture_row
from beltsync.diagram.yamlio import LineDict, LineList, load_yaml
from beltsync.errors import BeltsyncError, DiagramError

__all__ = ["CaptureStudy", "load_capture", "capture_from_mapping", "run_capture",
           "stored_rows", "summarise", "belt_limits", "read_rows", "write_rows",
           "MAP_PARAMETERS"]

_KEYS = ("maps", "limits", "out")
#: What a map sweeps, besides the law: the start point (the figures' cells) and speeds.
MAP_PARAMETERS = ("x_P0", "y_P0", "v_belt", "v_Pe")
#: The metric sets a capture sweep must ask for.
_SETS = ("table3", "engagement")


@dataclass(frozen=True)
class CaptureStudy:
    """A capture study, checked: its map sweeps and ladder sweep
    (:class:`~beltsync.sweep.spec.SweepSpec`) and its output folder."""

    name: str
    file: str
    map_sweeps: tuple
    limits_sweep: object | None
    out: Path

    @property
    def xs(self) -> np.ndarray:
        """The cells' x centres (m), of the first map."""
        return np.array(dict(self.map_sweeps[0].grid)["x_P0"])

    @property
    def ys(self) -> np.ndarray:
        """The cells' y centres (m), of the first map."""
        return np.array(dict(self.map_sweeps[0].grid)["y_P0"])

    @property
    def grid(self) -> tuple:
        """``(x_min, x_max, y_min, y_max, nx, ny)``: the cells' outer edges (m) and
        counts."""
        xs, ys = self.xs, self.ys
        dx, dy = (xs[-1] - xs[0]) / (xs.size - 1), (ys[-1] - ys[0]) / (ys.size - 1)
        return (float(xs[0] - dx / 2), float(xs[-1] + dx / 2), float(ys[0] - dy / 2),
                float(ys[-1] + dy / 2), xs.size, ys.size)

    @property
    def maps(self) -> tuple:
        """``(laws, v_belt values, v_Pe values)`` of each map sweep."""
        out = []
        for spec in self.map_sweeps:
            grid = dict(spec.grid)
            out.append((tuple(c.name for c in spec.choices), grid["v_belt"], grid["v_Pe"]))
        return tuple(out)

    @property
    def seed(self):
        """The noise seed of the maps' runs."""
        seeds = self.map_sweeps[0].seeds
        return seeds[0] if seeds else None

    @property
    def sweeps(self) -> dict:
        """``{part: SweepSpec}``: ``map1``, ``map2``, ... and ``limits``."""
        out = {f"map{i + 1}": spec for i, spec in enumerate(self.map_sweeps)}
        if self.limits_sweep is not None:
            out["limits"] = self.limits_sweep
        return out

    def folder(self, part: str) -> Path:
        """Where the table of `part` goes: ``out/<its sweep study's name>``."""
        return self.out / self.sweeps[part].name


def _fail(message, file, line, field):
    raise DiagramError(message, file=file, line=line, field=field)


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


def _sweep(name, file, line, where, base, kind) -> object:
    """The sweep study `name` (relative to `base`), checked for what a capture needs."""
    from beltsync.sweep.spec import load_sweep
    path = (base / str(name)).resolve()
    if not isinstance(name, str) or not path.is_file():
        _fail(f"no sweep study {name!r} (looked for {path})", file, line, where)
    try:
        spec = load_sweep(path)
    except BeltsyncError as error:
        _fail(f"the sweep does not load: {error}", file, line, where)
    grid = dict(spec.grid)
    needed = MAP_PARAMETERS if kind == "map" else ("v_belt",)
    missing = [p for p in needed if p not in grid]
    if missing:
        _fail(f"{path.name}: a {kind} sweeps {', '.join(needed)} in its grid (missing: "
              f"{', '.join(missing)})", file, line, where)
    if kind == "map" and any(len(grid[p]) < 2 or isinstance(grid[p][0], str)
                             for p in ("x_P0", "y_P0")):
        _fail(f"{path.name}: x_P0 and y_P0 need at least two numbers each (the cells)",
              file, line, where)
    if not spec.choices or any(c.name not in LAWS for c in spec.choices):
        _fail(f"{path.name}: its diagram is a choice named by law ({', '.join(LAWS)})",
              file, line, where)
    asked = {text for column, text in spec.metrics if column is None}
    if not set(_SETS) <= asked:
        _fail(f"{path.name}: a capture sweep asks for the metrics {', '.join(_SETS)}",
              file, line, where)
    return spec


def capture_from_mapping(data, name: str, file: str, base: Path) -> CaptureStudy:
    """Check a ``capture:`` mapping of `file` (paths relative to `base`)."""
    if not isinstance(data, LineDict):
        _fail("expected {maps: [FILE, ...], limits: FILE, out: DIR}", file, None,
              "guidance.capture")
    for key in data:
        if key not in _KEYS:
            _fail(f"unknown key {key!r} (allowed: {', '.join(_KEYS)})", file,
                  data.line_of(key), f"guidance.capture.{key}")
    items = data.get("maps")
    if not isinstance(items, LineList) or not items:
        _fail("expected a list of sweep study files", file,
              data.line_of("maps") if "maps" in data else data.line,
              "guidance.capture.maps")
    maps = tuple(_sweep(item, file, items.line_of(i), f"guidance.capture.maps[{i}]", base,
                        "map") for i, item in enumerate(items))
    names = [spec.name for spec in maps]
    limits = None
    if "limits" in data:
        limits = _sweep(data["limits"], file, data.line_of("limits"),
                        "guidance.capture.limits", base, "ladder")
        names.append(limits.name)
    if len(set(names)) != len(names):
        _fail("two sweeps of the study have the same name (their tables would share a "
              "folder)", file, data.line_of("maps"), "guidance.capture.maps")
    out = base / str(data.get("out", f"../reports/{name}"))
    return CaptureStudy(name, file, maps, limits, out.resolve())


def write_rows(rows: list, path: Path) -> list:
    """Write capture rows as CSV; returns the files written."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="", encoding="utf-8") as stream:
        writer = csv.DictWriter(stream, fieldnames=ROW_FIELDS)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ("" if row.get(k) is None else row.get(k))
                             for k in ROW_FIELDS})
    return [path]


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
    """The sweep tables in ``study.out`` that belong to `study`: ``{part: sweep rows}``
    for each part (``map1``, ..., ``limits``) whose ``summary.json`` carries the
    fingerprint of the part's sweep as it is now."""
    from beltsync.sweep import fingerprint, read_table
    found = {}
    for part, spec in study.sweeps.items():
        folder = study.folder(part)
        try:
            stored = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if isinstance(stored, dict) and stored.get("fingerprint") == fingerprint(spec):
            try:
                found[part] = read_table(folder)
            except (OSError, ImportError, ValueError):
                pass
    return found


def _fixed(spec) -> dict:
    """The map parameters a sweep does not vary: its overrides, else the diagram's."""
    from beltsync.sweep.diagrams import load_choice
    grid = dict(spec.grid)
    model = None
    out = {}
    for name in MAP_PARAMETERS:
        if name in grid:
            continue
        if name in spec.fixed and not isinstance(spec.fixed[name], str):
            out[name] = float(spec.fixed[name])
            continue
        model = model or load_choice(spec.diagrams[0], dict(spec.fixed))
        out[name] = float(model.params[name])
    return out


def run_capture(study: CaptureStudy, jobs: int = 0, progress: bool = True,
                figures: bool = True, rerun: bool = False, scheduler: str = "local",
                address: str | None = None) -> dict:
    """Run the sweeps of `study` that have no table of theirs in ``study.out`` (all with
    `rerun`), read every table and write the capture's tables and figures into
    ``study.out``.

    Parameters
    ----------
    study : CaptureStudy
        From :func:`load_capture`.
    jobs, scheduler, address
        As :func:`beltsync.sweep.run_sweep` takes them.
    progress : bool
        Show the sweeps' progress bars.
    figures : bool
        Also draw the map figures.
    rerun : bool
        Run every sweep, even those whose table is stored.

    Returns
    -------
    dict
        ``rows`` (the maps'), ``limit_rows``, ``summary``, ``limits``, ``seconds``,
        ``runs``, ``runs_per_s`` (of the sweeps run), ``ran`` (the parts run),
        ``files``, ``text``.
    """
    from beltsync.sweep import run_sweep
    start = time.perf_counter()
    tables = {} if rerun else stored_rows(study)
    ran, runs = [], 0
    for part, spec in study.sweeps.items():
        if part in tables:
            continue
        folder = study.folder(part)
        # resume: the parts an interrupted capture left of this very sweep are kept
        # (run_sweep checks they are of it); a rerun starts afresh
        if rerun:
            import shutil
            shutil.rmtree(folder / "parts", ignore_errors=True)
        run_sweep(spec, folder, scheduler=scheduler, address=address, jobs=jobs,
                  progress=progress, resume=not rerun)
        from beltsync.sweep import read_table
        tables[part] = read_table(folder)
        ran.append(part)
        runs += spec.size
    seconds = time.perf_counter() - start
    rows = [capture_row(r, _fixed(spec)) for part, spec in study.sweeps.items()
            if part != "limits" for r in tables[part]]
    limit_rows = ([capture_row(r, _fixed(study.limits_sweep)) for r in tables["limits"]]
                  if study.limits_sweep is not None else [])
    summary = summarise(rows)
    limits = belt_limits(limit_rows)
    out = study.out
    files = write_rows(rows, out / "capture.csv") + write_rows(limit_rows,
                                                               out / "limits.csv")
    with open(out / "summary.csv", "w", newline="", encoding="utf-8") as stream:
        writer = csv.DictWriter(stream, fieldnames=list(summary[0]))
        writer.writeheader()
        writer.writerows(summary)
    text = summary_text(summary, limits)
    stored = [part for part in study.sweeps if part not in ran]
    text += (f"\n\nthis command ran {', '.join(ran) or 'nothing'}: {runs} runs in "
             f"{seconds:.0f} s, {runs / max(seconds, 1e-9):.1f} runs/s"
             + (f"; read the stored tables of {', '.join(stored)}" if stored else ""))
    (out / "summary.txt").write_text(text + "\n", encoding="utf-8")
    files += [out / "summary.csv", out / "summary.txt"]
    if figures:
        from beltsync_assembly_line.capture.figures import capture_maps
        files += capture_maps(rows, study, out)
    return {"rows": rows, "limit_rows": limit_rows, "summary": summary, "limits": limits,
            "seconds": seconds, "runs": runs, "runs_per_s": runs / max(seconds, 1e-9),
            "ran": ran, "files": files, "text": text}
