"""The comparison report of the guidance laws (``beltsync report studies/guidance.yaml``).

A study file's ``guidance:`` section::

    guidance:
      laws: [lhg, pursuit, pn, soft]           # the laws compared
      configurations: ../diagrams/scenarios.yaml  # the paper's five engagements
      capture: capture.yaml                    # a capture study: a study file holding
                                               # one, or the mapping itself
                                               # (beltsync_assembly_line.capture.study)

and its sections ``laws`` (the five configurations under each law), ``capture`` (the
maps and the table of capture fractions and medians) and ``claim`` (up to which belt
speed LHG catches from the paper's start points). :func:`compute_guidance` runs the
configurations through the sweep runner; the capture study's rows are its sweeps'
tables in its output folder where they belong to the sweeps as they are now (the
fingerprint in each table's ``summary.json``), its sweeps are run otherwise (``python -m
beltsync_assembly_line.capture`` or ``beltsync sweep`` write them; minutes, see docs/guidance.md)
into the report's scratch folder.
"""

from __future__ import annotations

import dataclasses
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

from beltsync_assembly_line.capture.laws import LAW_TITLES, LAWS
from beltsync.diagram.yamlio import LineDict
from beltsync.errors import DiagramError
from beltsync_assembly_line.report.outcomes import guidance_run

__all__ = ["GuidanceSpec", "parse_guidance", "compute_guidance", "laws_section",
           "capture_section", "claim_section", "SECTION_WRITERS"]

_KEYS = ("laws", "configurations", "capture")


@dataclass(frozen=True)
class GuidanceSpec:
    """A study's ``guidance:`` section, checked."""

    laws: tuple
    configurations: object     # beltsync_assembly_line.paper.scenarios.Scenarios
    capture: object            # beltsync_assembly_line.capture.study.CaptureStudy


def parse_guidance(spec, base: Path, file: str, study_name: str = "") -> GuidanceSpec:
    """Check a ``guidance:`` section (format in the module docstring) of the study
    `study_name`; paths relative to `base`, errors naming `file`."""
    from beltsync_assembly_line.capture.study import load_capture
    from beltsync_assembly_line.paper.scenarios import load_scenarios
    if not isinstance(spec, LineDict):
        raise DiagramError("expected {laws: [...], configurations: FILE, capture: FILE}",
                           file=file, field="guidance")
    for key in spec:
        if key not in _KEYS:
            raise DiagramError(f"unknown key {key!r} (allowed: {', '.join(_KEYS)})",
                               file=file, line=spec.line_of(key), field=f"guidance.{key}")
    for key in _KEYS:
        if key not in spec:
            raise DiagramError(f"missing '{key}:'", file=file, line=spec.line,
                               field=f"guidance.{key}")
    laws = spec["laws"]
    if not isinstance(laws, list) or not laws or any(law not in LAWS for law in laws):
        raise DiagramError(f"expected a list of laws ({', '.join(LAWS)})", file=file,
                           line=spec.line_of("laws"), field="guidance.laws")
    from beltsync_assembly_line.capture.study import capture_from_mapping
    paths = {}
    for key in ("configurations", "capture"):
        if key == "capture" and isinstance(spec[key], dict):
            continue
        path = (base / str(spec[key])).resolve()
        if not path.is_file():
            raise DiagramError(f"no file {spec[key]!r} (looked for {path})", file=file,
                               line=spec.line_of(key), field=f"guidance.{key}")
        paths[key] = path
    capture = (load_capture(paths["capture"]) if "capture" in paths else
               capture_from_mapping(spec["capture"], study_name, file, base))
    return GuidanceSpec(tuple(laws), load_scenarios(paths["configurations"]), capture)


def compute_guidance(spec: GuidanceSpec, scratch: Path, progress: bool = True,
                     jobs: int = 0, configurations: bool = True) -> dict:
    """Run the five configurations under every law (unless `configurations` is false),
    through the sweep runner with the diagrams and metrics of the capture study's first
    map; get the capture study's rows (its stored sweep tables, or its sweeps run into
    `scratch`); draw the maps into `scratch`.

    Returns
    -------
    dict
        ``configurations`` (rows, conf added), ``rows``, ``limit_rows``, ``summary``,
        ``limits``, ``maps`` (figure files), ``capture_source`` and ``limits_source``
        (texts saying where the rows came from).
    """
    from beltsync_assembly_line.capture.figures import capture_maps
    from beltsync_assembly_line.capture.runs import configuration_rows
    from beltsync_assembly_line.capture.study import run_capture, stored_rows
    capture = spec.capture
    rows = []
    if configurations:
        if progress:
            sys.stderr.write(f"  report: the five configurations under {len(spec.laws)} "
                             f"laws ({len(spec.laws) * len(spec.configurations.configurations)}"
                             " runs)\n")
        rows = configuration_rows(capture.map_sweeps[0], spec.configurations, spec.laws)
    stored = stored_rows(capture)
    missing = [part for part in capture.sweeps if part not in stored]
    study = capture
    if missing:
        if progress:
            sys.stderr.write(f"  report: running the sweeps {', '.join(missing)} of "
                             f"{capture.file} (no stored tables of them in "
                             f"{capture.out})\n")
        # into the scratch folder (the stored tables copied there): a report writes
        # nothing but its PDF
        study = dataclasses.replace(capture, out=Path(scratch) / "capture")
        for part in stored:
            shutil.copytree(capture.folder(part), study.folder(part), dirs_exist_ok=True)
    ran = run_capture(study, jobs=jobs, progress=progress, figures=False)

    def source(parts):
        if any(part in missing for part in parts):
            return "run for this report"
        return (f"read from {_relative(capture.out)} (the tables of beltsync sweep, "
                "written by python -m beltsync_assembly_line.capture)")
    maps = capture_maps(ran["rows"], capture, Path(scratch))
    return {"configurations": rows, "rows": ran["rows"], "limit_rows": ran["limit_rows"],
            "summary": ran["summary"], "limits": ran["limits"], "maps": maps,
            "capture_source": source([p for p in capture.sweeps if p != "limits"]),
            "limits_source": source(["limits"]), "laws": spec.laws, "capture": capture}


def _number(value, digits=3):
    """`value` with `digits` significant digits; ``-`` for None or NaN (as the
    report's other tables print numbers)."""
    if value is None or (isinstance(value, float) and value != value):
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    return f"{float(value):.{digits}g}"


def _relative(path) -> str:
    """`path` relative to the working folder when it is inside it."""
    path = Path(path).resolve()
    try:
        return str(path.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def laws_section(doc, outcome) -> None:
    """The paper's five configurations under each law."""
    g = guidance_run(outcome)
    doc.heading("The five configurations under each guidance law", 1)
    doc.paragraph(
        "Each of the paper's five engagements (the reconstructed Table 2: start point, "
        "belt speed, v_Pe, noise seed) is run under every law, the rest of the loop "
        "unchanged. LHG is the paper's law (Eqs. 26-28); pure pursuit heads along the "
        "line of sight; proportional navigation (PN) turns the heading N = 3 times as "
        "fast as the line of sight, starting along it; the soft catch flies LHG's "
        "collision course at v_Pe and brakes near the slot to meet it with the slot's "
        "velocity (docs/guidance.md gives the equations).")
    rows = [["conf", "law", "outcome", "T (s)", "|v_P - v_S| (m/s)", "peak tau1 (N m)",
             "peak tau2 (N m)", "energy (J)", "max |dtheta| (rad/s)", "at limit (s)"]]
    lines = []
    last = None
    for r in g["configurations"]:
        if r["conf"] != last:
            lines.append(len(rows))
            last = r["conf"]
        rows.append([str(r["conf"]), LAW_TITLES.get(r["law"], r["law"]), r["outcome"],
                     _number(r["engagement_time_s"], 4), _number(r["impact_speed_m_s"], 3),
                     _number(r["peak_torque1_N_m"], 4), _number(r["peak_torque2_N_m"], 4),
                     _number(r["energy_J"], 4), _number(r["max_joint_speed_rad_s"], 4),
                     _number(r["joint_limit_time_s"], 3)])
    doc.table(rows, "The five configurations under each law: how the run ended, the "
                    "engagement time T (s), the tip's speed relative to the slot at the "
                    "catch (m/s), the peak actuator torque of each joint (N m), the "
                    "actuator energy int |tau . theta_dot| dt (J), the largest joint "
                    "speed (rad/s; the motors' limit is 20) and the time a commanded "
                    "joint speed sat at the 20 rad/s limit (s).",
              col_widths=[0.05, 0.17, 0.08, 0.08, 0.1, 0.11, 0.11, 0.1, 0.1, 0.1],
              align=["left", "left", "left"] + ["right"] * 7, row_lines=lines[1:],
              font_size=6.5)
    doc.paragraph(_reading_configurations(g["configurations"]))


def _by(rows, key):
    out = {}
    for r in rows:
        out.setdefault(key(r), []).append(r)
    return out


def _reading_configurations(rows) -> str:
    """A short text reading the table of the five configurations, from its numbers."""
    import numpy as np
    laws = _by(rows, lambda r: r["law"])
    parts = []
    for law, group in laws.items():
        catches = [r for r in group if r["outcome"] == "catch"]
        impact = [r["impact_speed_m_s"] for r in catches]
        torque = [max(r["peak_torque1_N_m"], r["peak_torque2_N_m"]) for r in catches]
        energy = [r["energy_J"] for r in catches]
        text = f"{LAW_TITLES.get(law, law)} catches in {len(catches)} of {len(group)}"
        if catches:
            text += (f", hitting the slot at {min(impact):.3g} to {max(impact):.3g} m/s "
                     f"relative speed, with peak torques up to {max(torque):.3g} N m and "
                     f"a median energy of {float(np.median(energy)):.3g} J")
        over = sum(not r["within_joint_speed_limit"] for r in group
                   if r["within_joint_speed_limit"] is not None)
        text += f"; {over} of its runs exceed 20 rad/s at a joint"
        parts.append(text)
    return "Reading the table: " + "; ".join(parts) + "."


def capture_section(doc, outcome) -> None:
    """The capture maps and the table of capture fractions and medians."""
    g = guidance_run(outcome)
    study = g["capture"]
    doc.heading("Where each law catches: capture-region maps", 1)
    x0, x1, y0, y1, nx, ny = study.grid
    doc.paragraph(
        f"The tip's start point is swept over a {nx} x {ny} grid of cell centres on "
        f"[{x0:g}, {x1:g}] x [{y0:g}, {y1:g}] m; the points within the arm's reach "
        f"(radius a1 + a2 = 2.5 m) are run, with the belt speeds and v_Pe of the sweeps "
        f"{', '.join(Path(m.file).name for m in study.map_sweeps)} and noise seed "
        f"{study.seed}, 2 s to catch. A miss is "
        "classed by what held most of the time after the start-up ramp: the law's "
        "no-solution flag (no solution), a commanded joint speed at the 20 rad/s limit "
        "(joint limit), or neither (time out). The rows were "
        f"{g['capture_source']}.")
    for path in g["maps"]:
        name = Path(path).stem
        doc.figure(path, f"Capture regions ({name}): outcome of the engagement from "
                         "each start point (cells), contours of the engagement time "
                         "(s, solid) and of the impact speed |v_P - v_S| (m/s, dashed) "
                         "over the catches; the belt (purple) with the slot's start S0 "
                         "(square), the arm's base (dot), the reach (grey circle) and the "
                         "paper's start points (stars: configurations 1-3 and 4-5).")
    rows = [["law", "v_belt (m/s)", "v_Pe (m/s)", "points", "capture", "median T (s)",
             "median |v_P - v_S| (m/s)", "median peak tau (N m)", "within 20 rad/s",
             "no sol.", "joint lim.", "time out", "failed"]]
    for e in g["summary"]:
        rows.append([LAW_TITLES.get(e["law"], e["law"]), _number(e["v_belt"]),
                     _number(e["v_Pe"]), str(e["points"]), _number(e["capture_fraction"]),
                     _number(e["median_time_s"]), _number(e["median_impact_speed_m_s"]),
                     _number(e["median_peak_torque_N_m"]),
                     _number(e["within_limit_fraction"]), str(e["no_solution"]),
                     str(e["joint_limit"]), str(e["time_out"]), str(e["error"])])
    doc.table(rows, "Capture fraction (share of the reachable start points that catch) "
                    "per law, belt speed and v_Pe; medians over the catches of the "
                    "engagement time (s), the impact speed (m/s) and the larger joint's "
                    "peak torque (N m); the share of catches whose joints stayed within "
                    "20 rad/s; and the number of misses by reason.",
              col_widths=[0.14, 0.07, 0.07, 0.06, 0.07, 0.08, 0.1, 0.1, 0.08, 0.06, 0.06,
                          0.06, 0.05],
              align=["left"] + ["right"] * 12, font_size=6)
    doc.paragraph(_reading_capture(g["summary"]))


def _reading_capture(summary) -> str:
    """A short text reading the capture table, from its numbers."""
    parts = []
    for law, group in _by(summary, lambda e: e["law"]).items():
        pieces = ", ".join(
            f"{100 * e['capture_fraction']:.1f} % at {e['v_belt']:g} m/s (v_Pe "
            f"{e['v_Pe']:g})" for e in group if e["capture_fraction"] is not None)
        parts.append(f"{LAW_TITLES.get(law, law)}: {pieces}")
    soft = [e for e in summary if e["law"] == "soft" and e["median_impact_speed_m_s"]]
    lhg = [e for e in summary if e["law"] == "lhg" and e["median_impact_speed_m_s"]]
    text = "Capture fractions: " + "; ".join(parts) + "."
    if soft and lhg:
        text += (f" The soft catch's median impact speed is "
                 f"{min(e['median_impact_speed_m_s'] for e in soft):.3g} to "
                 f"{max(e['median_impact_speed_m_s'] for e in soft):.3g} m/s against "
                 f"LHG's {min(e['median_impact_speed_m_s'] for e in lhg):.3g} to "
                 f"{max(e['median_impact_speed_m_s'] for e in lhg):.3g} m/s, at median "
                 f"peak torques of {min(e['median_peak_torque_N_m'] for e in soft):.3g} "
                 f"to {max(e['median_peak_torque_N_m'] for e in soft):.3g} N m against "
                 f"{min(e['median_peak_torque_N_m'] for e in lhg):.3g} to "
                 f"{max(e['median_peak_torque_N_m'] for e in lhg):.3g} N m, and a median "
                 f"engagement time of {min(e['median_time_s'] for e in soft):.3g} to "
                 f"{max(e['median_time_s'] for e in soft):.3g} s against "
                 f"{min(e['median_time_s'] for e in lhg):.3g} to "
                 f"{max(e['median_time_s'] for e in lhg):.3g} s.")
    return text


def claim_section(doc, outcome) -> None:
    """Up to which belt speed LHG catches from the paper's start points."""
    g = guidance_run(outcome)
    doc.heading("Does the paper's claim hold?", 1)
    doc.paragraph(
        "The paper concludes that the arm catches slots on belts up to 2.5 m/s. From each "
        "of its two start points and each v_Pe of the reconstructed Table 2, the study "
        "runs the paper's law on a ladder of belt speeds; the table gives the largest "
        "speed up to which every rung caught, the first miss and its reason, and any "
        f"faster rung that caught again. The rows were {g['limits_source']}.")
    rows = [["law", "start (m)", "v_Pe (m/s)", "catches up to (m/s)", "first miss (m/s)",
             "why", "catches again at (m/s)"]]
    for e in g["limits"]:
        rows.append([LAW_TITLES.get(e["law"], e["law"]), f"({e['x_P0']:g}, {e['y_P0']:g})",
                     _number(e["v_Pe"]), _number(e["catches_up_to_m_s"]),
                     _number(e["first_miss_m_s"]), e["first_miss_outcome"] or "-",
                     ", ".join(f"{v:g}" for v in e["also_catches_at"]) or "-"])
    ladder = g["limits"][0]["ladder"] if g["limits"] else []
    doc.table(rows, f"Belt speeds (m/s) up to which the law catches from each start "
                    f"point, on the ladder {ladder[0]:g} to {ladder[-1]:g} m/s in steps of "
                    f"{ladder[1] - ladder[0]:g} m/s." if len(ladder) > 1 else
                    "Belt speeds up to which the law catches from each start point.",
              col_widths=[0.14, 0.13, 0.1, 0.15, 0.13, 0.12, 0.23],
              align=["left", "left"] + ["right"] * 3 + ["left", "left"])
    doc.paragraph(_reading_claim(g["limits"]))


def _reading_claim(limits) -> str:
    holds, fails, untested = [], [], []
    for e in limits:
        where = f"({e['x_P0']:g}, {e['y_P0']:g}) m with v_Pe {e['v_Pe']:g} m/s"
        limit = e["catches_up_to_m_s"]
        if limit is not None and limit >= 2.5:
            holds.append(f"{where} (up to {limit:g} m/s)")
        elif e["first_miss_m_s"] is None:
            untested.append(f"{where} (every rung caught, up to {limit:g} m/s)")
        else:
            fails.append(f"{where} (up to {'-' if limit is None else f'{limit:g}'} m/s, "
                         f"first miss {e['first_miss_outcome']} at {e['first_miss_m_s']:g} "
                         "m/s)")
    text = ("The claim of catches up to 2.5 m/s holds from "
            + ("; ".join(holds) if holds else "none of the start points and v_Pe") + ".")
    if fails:
        text += " It does not hold from " + "; ".join(fails) + "."
    if untested:
        text += (" The ladder stops below 2.5 m/s for " + "; ".join(untested)
                 + ", so the claim is not tested there.")
    return text


#: section name -> writer, for beltsync.report.build
SECTION_WRITERS = {"laws": laws_section, "capture": capture_section,
                   "claim": claim_section}
