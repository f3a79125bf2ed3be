"""The application's study keys, added to ``beltsync report`` through the extension
point ``beltsync.studies`` (:mod:`beltsync.report.extensions`):

- ``paper:`` (:data:`PAPER`): the paper's engagements, a scenario file and the number of
  noise seeds::

      paper:
        scenarios: ../diagrams/scenarios.yaml
        seeds: 20                       # noise realisations per configuration

  its sections ``table1``, ``table2``, ``table3``, ``figures`` and ``choices``
  (:mod:`.paper_report`); it also gives the 'diagram' section the engagement diagram
  (Figure 6) and the study's ``choices:`` their default diagram;
- ``guidance:`` (:data:`GUIDANCE`): the guidance laws compared, sections ``laws``,
  ``capture``, ``claim`` (:mod:`beltsync_assembly_line.capture.report`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from beltsync.diagram.spec import check_keys
from beltsync.diagram.yamlio import LineDict
from beltsync.errors import DiagramError
from beltsync.report.compute import say
from beltsync.report.extensions import Section, StudyExtension
from beltsync.report.loops import hz
from beltsync.report.sections import number, relative
from beltsync_assembly_line.capture import report as guidance_report
from beltsync_assembly_line.capture.laws import LAWS
from beltsync_assembly_line.report import paper_report
from beltsync_assembly_line.report.outcomes import paper_run

__all__ = ["PaperSpec", "parse_paper", "PAPER", "GUIDANCE", "PAPER_KEYS"]

#: The keys of ``paper:``.
PAPER_KEYS = ("scenarios", "seeds")


@dataclass(frozen=True)
class PaperSpec:
    """The paper's engagements: a scenario file and the number of noise seeds."""

    scenarios: object          # beltsync_assembly_line.paper.scenarios.Scenarios
    seeds: int = 20


def _fail(message: str, file: str, line, field_name: str):
    raise DiagramError(message, file=file, line=line, field=field_name)


def parse_paper(spec, base: Path, file: str, study_name: str = "") -> PaperSpec:
    """A study's ``paper:`` checked (paths relative to `base`, errors naming `file`)."""
    from beltsync_assembly_line.paper.scenarios import load_scenarios
    if not isinstance(spec, LineDict):
        _fail("expected a mapping with 'scenarios:' (and 'seeds:')", file,
              getattr(spec, "line", None), "paper")
    check_keys(spec, PAPER_KEYS, file, "paper.")
    if "scenarios" not in spec:
        _fail("missing 'scenarios:'", file, spec.line, "paper.scenarios")
    raw = spec["scenarios"]
    if not isinstance(raw, str):
        _fail("expected the scenario file's name", file, spec.line_of("scenarios"),
              "paper.scenarios")
    path = (base / raw).resolve()
    if not path.is_file():
        _fail(f"no scenario file {raw!r} (looked for {path})", file,
              spec.line_of("scenarios"), "paper.scenarios")
    seeds = spec.get("seeds", 20)
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 0:
        _fail(f"expected a whole number >= 0, got {seeds!r}", file, spec.line_of("seeds"),
              "paper.seeds")
    return PaperSpec(load_scenarios(path), int(seeds))


def _paper_schema() -> dict:
    return {"type": "object", "required": ["scenarios"],
            "properties": {"scenarios": {"type": "string"},
                           "seeds": {"type": "integer", "minimum": 0}},
            "additionalProperties": False}


def _paper_compute(spec: PaperSpec, outcome, seeds, progress: bool, jobs: int) -> None:
    """The paper's engagements (for 'table3' and 'figures') and, for 'table3', the
    elbow's fold, into ``outcome.extras["paper"]``."""
    study = outcome.study
    if not any(study.includes(s) for s in ("table3", "figures")):
        return
    from beltsync_assembly_line.paper.reproduce import reproduce
    n = spec.seeds if seeds is None else seeds
    confs = len(spec.scenarios.configurations)
    say(progress, f"the paper's engagements: {confs} configurations x "
                  f"(1 + {n} noise seeds) = {confs * (1 + n)} runs")
    extras = outcome.extras["paper"] = {"seeds": n}
    extras["report"] = reproduce(spec.scenarios, seeds=n, out=outcome.scratch / "paper",
                                 progress=progress, jobs=jobs)
    if study.includes("table3"):
        from beltsync_assembly_line.paper.fold import FOLD_CONFIGURATIONS, fold_study
        if any(c.conf in FOLD_CONFIGURATIONS for c in spec.scenarios.configurations):
            say(progress, "the elbow's fold (beltsync reproduce --study fold, "
                          "no extra seeds)")
            extras["fold"] = fold_study(spec.scenarios, seeds=0, progress=False,
                                        profiles=True)


def _paper_diagrams(spec: PaperSpec) -> list:
    return [(spec.scenarios.diagram, "the paper's block diagram, ", "Figure 6")]


def _paper_default_model(spec: PaperSpec):
    from beltsync.diagram.resolve import load_model
    return load_model(spec.scenarios.diagram)


def _paper_setup_rows(spec: PaperSpec, outcome) -> list:
    p = paper_run(outcome)
    if p is None:
        return []
    seeds = p["seeds"]
    return [["paper engagements",
             f"{relative(p['diagram'])} with {relative(spec.scenarios.file)}; "
             f"solver {p['solver']}, step {number(p['step'])} s; seed {p['seed']} "
             "for Table 3, noise seeds "
             + (f"{seeds[0]}..{seeds[-1]} ({len(seeds)})" if seeds else "none")],
            ["the same Table 3 from",
             f"beltsync reproduce --scenarios {relative(spec.scenarios.file)} "
             f"--seeds {len(seeds)} --json"]]


def _paper_rerun(spec: PaperSpec, seeds) -> str:
    return f" --seeds {spec.seeds if seeds is None else seeds}"


def paper_claim() -> tuple[float, float]:
    """``(omega_c (rad/s), zeta_c)`` of joint 1 as the paper's Table 1 prints them."""
    rows = {row["symbol"]: float(row["value"]) for row in paper_report.paper_table1()}
    return rows["wc1"], rows["zc1"]


def _claim_paragraph(doc, loop) -> None:
    """The loop's margins beside the paper's claim of its bandwidth (Section 5)."""
    m = loop.analysis["margins"]
    omega_c, zeta_c = paper_claim()
    text = (f"Section 5 gives each joint-speed loop the bandwidth omega_c = "
            f"{number(omega_c, 5)} rad/s ({number(omega_c / (2 * math.pi), 3)} Hz) and "
            f"damping zeta_c = {number(zeta_c, 3)} (Table 1; Eq. 18 places the error's "
            f"poles at omega_c (-zeta_c +- j sqrt(1 - zeta_c^2))). Broken at "
            f"{loop.entry.break_at} and linearized at configuration 1's start posture at "
            f"rest, the loop is L = (2 zeta_c omega_c s + omega_c^2) / s^2: ")
    if m["gain_crossover"] is not None:
        text += (f"its gain crosses 0 dB at {hz(m['gain_crossover'])} with a phase "
                 f"margin of {number(m['phase_margin'], 4)} deg")
    if m["phase_crossover"] is None:
        text += "; its phase never reaches -180 deg (the gain margin is infinite)"
    else:
        text += (f"; its gain margin is {number(m['gain_margin_db'], 4)} dB at "
                 f"{hz(m['phase_crossover'])}")
    bandwidth = m["closed_loop_bandwidth"]
    if bandwidth is not None:
        text += (f". Closed at the break point, T = L / (1 + L) falls 3 dB below its DC "
                 f"gain at {hz(bandwidth)}, {number(bandwidth / omega_c, 3)} times "
                 "omega_c: the paper's bandwidth is the natural frequency of the error "
                 "dynamics of Eq. 18, which the loop's gain crossover and -3 dB "
                 "bandwidth both exceed, as a PI loop with zeta_c near 0.7 does.")
    else:
        text += "."
    doc.paragraph(text)


def _paper_notes(place: str, spec: PaperSpec, doc, outcome, item) -> None:
    if place == "step":
        doc.paragraph("The joint-speed loop (commanded to actual joint speeds) is "
                      "linearized at configuration 1's start posture at rest; its unit step "
                      "responses are the paper's Figures 7 and 8. The paper's figures show "
                      "the loop without the feedforward of Eq. 15 (docs/reproduction.md "
                      "gives the reasons); the engagement runs it with the feedforward on. "
                      "Both are analysed.")
    elif place == "bode":
        _claim_paragraph(doc, item)


#: ``paper:``: the paper's engagements and the sections that show them.
PAPER = StudyExtension(
    key="paper", parse=parse_paper, schema=_paper_schema,
    sections=(Section("table1", paper_report.table1, 30),
              Section("table2", paper_report.table2, 35),
              Section("table3", paper_report.table3, 90),
              Section("figures", paper_report.figures, 100),
              Section("choices", paper_report.choices, 140, needs=("choices", "paper"))),
    compute=_paper_compute, diagrams=_paper_diagrams, default_model=_paper_default_model,
    setup_rows=_paper_setup_rows, rerun_options=_paper_rerun, notes=_paper_notes,
    numbers_own=True)


def _guidance_schema() -> dict:
    return {"type": "object", "required": ["laws", "configurations", "capture"],
            "description": "the guidance laws compared (docs/guidance.md)",
            "properties": {"laws": {"type": "array", "minItems": 1,
                                    "items": {"enum": list(LAWS)}},
                           "configurations": {"type": "string"},
                           "capture": {"type": ["string", "object"]}},
            "additionalProperties": False}


def _guidance_compute(spec, outcome, seeds, progress: bool, jobs: int) -> None:
    """The laws' runs (for 'laws', 'capture', 'claim') into ``outcome.extras``."""
    study = outcome.study
    if any(study.includes(s) for s in ("laws", "capture", "claim")):
        outcome.extras["guidance"] = guidance_report.compute_guidance(
            spec, outcome.scratch / "guidance", progress=progress, jobs=jobs,
            configurations=study.includes("laws"))


#: ``guidance:``: the guidance laws compared.
GUIDANCE = StudyExtension(
    key="guidance", parse=guidance_report.parse_guidance, schema=_guidance_schema,
    sections=tuple(Section(name, writer, order) for (name, writer), order in
                   zip(guidance_report.SECTION_WRITERS.items(), (110, 120, 130))),
    compute=_guidance_compute)
