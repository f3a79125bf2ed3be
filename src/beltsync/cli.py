"""The ``beltsync`` command.

Every error the user can cause ends with one line on stderr naming the file, line and
field, and exit status 2; no traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from beltsync.errors import BeltsyncError

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit status 2."""

    def error(self, message):
        sys.stderr.write(f"beltsync: {message} (see 'beltsync --help')\n")
        raise SystemExit(2)


def _overrides(pairs: list[str]) -> dict:
    out = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise BeltsyncError(f"--set {pair!r}: expected block.param=value")
        out[key.strip()] = value.strip()
    return out


def _cmd_blocks(args) -> int:
    from beltsync.primitives.base import block_types
    described = [kind.describe() for kind in block_types().values()]
    if args.json:
        print(json.dumps(described, indent=2))
        return 0
    for d in described:
        head = f"{d['name']}: {d['summary']}"
        if d["equations"]:
            head += f" [{d['equations']}]"
        print(head)
        for kind in ("inputs", "outputs", "states"):
            for s in d[kind]:
                extra = f" <- {', '.join(s['feedthrough'])}" if s.get("feedthrough") else ""
                print(f"    {kind[:-1]:6s} {s['name']}[{s['size']}] ({s['unit']}){extra}"
                      f"  {s['description']}")
        for p in d["params"]:
            default = p["default"]
            print(f"    param  {p['name']} = {default!r} ({p['unit']}, {p['domain']})"
                  f"  {p['description']}")
        print()
    return 0


def _cmd_check(args) -> int:
    from beltsync.diagram.check import connection_table
    from beltsync.diagram.resolve import load_model
    model = load_model(args.file, _overrides(args.set), args.library)
    print(connection_table(model))
    return 0


def _cmd_draw(args) -> int:
    from beltsync.diagram.draw import draw_model
    from beltsync.diagram.resolve import load_model
    model = load_model(args.file, _overrides(args.set), args.library)
    out = Path(args.output)
    if out.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise BeltsyncError(f"-o {args.output}: expected a .png, .pdf or .svg file")
    draw_model(model, out, expand=args.expand)
    print(f"wrote {out}")
    return 0


def _positive(text: str, option: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise BeltsyncError(f"{option} {text!r}: expected a number") from None
    if not value > 0 or value == float("inf"):
        raise BeltsyncError(f"{option} {text!r}: must be a positive number")
    return value


def _load_for_run(args):
    from beltsync.diagram.resolve import load_model
    overrides = _overrides(args.set)
    if args.seed is not None:
        if args.seed < 0:
            raise BeltsyncError(f"--seed {args.seed}: expected a whole number >= 0")
        overrides["seed"] = str(args.seed)
    return load_model(args.file, overrides, args.library)


def _tell(text: str) -> None:
    """A progress line for the user, on stderr (stdout may be JSON)."""
    print(f"beltsync: {text}", file=sys.stderr, flush=True)


def _cmd_simulate(args) -> int:
    from beltsync.analysis.engagement import is_engagement
    from beltsync.analysis.summary import run_metrics, summary_text
    from beltsync.sim.run import simulate
    from beltsync.sim.solvers import get_solver
    model = _load_for_run(args)
    if args.solver:
        get_solver(args.solver)
    step = _positive(args.step, "--step") if args.step else None
    stop_time = _positive(args.stop_time, "--stop-time") if args.stop_time else None
    result = simulate(model, engine=args.engine, solver=args.solver, step=step,
                      stop_time=stop_time, progress=_tell)
    files = []
    if args.out:
        from beltsync.analysis.figures import engagement_figures, signal_figures
        out = Path(args.out)
        files += [result.to_csv(out / f"{model.name}.csv"), result.to_npz(out / f"{model.name}.npz"),
                  result.to_json(out / f"{model.name}.json")]
        if is_engagement(result):
            belt = _belt_geometry(model)
            files += engagement_figures(result, out, prefix=f"{model.name}_", belt=belt)
        else:
            files += signal_figures(result, out)
    if args.json:
        data = dict(result.summary())
        data["diagram"] = model.name
        data["metrics"] = run_metrics(result)
        data["files"] = [str(f) for f in files]
        from beltsync.sim.results import json_ready   # NaN metrics of a failed run: null
        print(json.dumps(json_ready(data), indent=2, allow_nan=False))
    else:
        print(summary_text(result, model.name))
        for f in files:
            print(f"  wrote {f}")
    return 0


def _belt_geometry(model) -> dict | None:
    """L, rho and d of the first belt block in the model, for drawing the belt."""
    for path, block in model.leaves():
        if block.type.type_name == "belt":
            p = block.params
            return {"L": p.L, "rho": p.rho, "d": p.d}
    return None


def _out_dir(text: str) -> Path:
    """`text` as a folder to write into: an existing folder or one that can be made."""
    out = Path(text)
    probe = out
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise BeltsyncError(f"--out {text}: {probe} is a file, not a folder")
    return out


def _cmd_step(args) -> int:
    from beltsync.analysis.linear import json_summary, step_analysis, summary_text
    from beltsync.diagram.resolve import load_model
    out = _out_dir(args.out) if args.out else None
    overrides = _overrides(args.set)
    if args.feedforward is not None:
        overrides["controller.feedforward"] = args.feedforward
    model = load_model(args.file, overrides, args.library)
    stop_time = _positive(args.stop_time, "--stop-time") if args.stop_time else None
    small_step = _positive(args.small_step, "--small-step")
    report = step_analysis(model, output=args.output, stop_time=stop_time,
                           small_step=small_step, engine=args.engine,
                           nonlinear=not args.no_overlay)
    summary = json_summary(report)
    files = []
    if out is not None:
        import numpy as np
        from beltsync.analysis.step_figures import step_figures
        from beltsync.sim.results import write_atomic
        files += step_figures(report, out, prefix=f"{model.name}_")
        files.append(write_atomic(out / f"{model.name}_step.json",
                                  lambda handle: json.dump(summary, handle, indent=2),
                                  text=True))
        arrays = {k: np.asarray(v) for k, v in report["series"].items()}
        files.append(write_atomic(out / f"{model.name}_step.npz",
                                  lambda handle: np.savez(handle, **arrays)))
    if args.json:
        summary["files"] = [str(f) for f in files]
        print(json.dumps(summary, indent=2))
    else:
        print(summary_text(report))
        for f in files:
            print(f"  wrote {f}")
    return 0


def _cmd_reproduce(args) -> int:
    from beltsync.paper.reproduce import reproduce, table_text
    from beltsync.paper.scenarios import load_scenarios
    if args.seeds < 0:
        raise BeltsyncError(f"--seeds {args.seeds}: expected a whole number >= 0")
    scenarios = load_scenarios(args.scenarios)
    out = _out_dir(args.out) if args.out else None
    report = reproduce(scenarios, seeds=args.seeds, out=out, progress=not args.json)
    if out is not None:
        from beltsync.sim.results import write_atomic
        write_atomic(out / "reproduce.json",
                     lambda handle: json.dump(report, handle, indent=2), text=True)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(table_text(report))
        for number, file in sorted(report["figures"].items()):
            print(f"  Figure {number}: {file}")
    return 0


def _cmd_report(args) -> int:
    from beltsync.report.build import make_report
    if args.seeds is not None and args.seeds < 0:
        raise BeltsyncError(f"--seeds {args.seeds}: expected a whole number >= 0")
    if args.output is not None and Path(args.output).suffix.lower() != ".pdf":
        raise BeltsyncError(f"-o {args.output}: expected a .pdf file")
    path, pages = make_report(args.study, args.output, seeds=args.seeds,
                              progress=not args.quiet)
    print(f"wrote {path} ({pages} pages)")
    return 0


def _cmd_bench(args) -> int:
    from beltsync.bench import run_bench
    for option, value, least in (("--runs", args.runs, 0), ("--warm", args.warm, 1),
                                 ("--jobs", args.jobs, 0)):
        if value < least:
            raise BeltsyncError(f"{option} {value}: must be at least {least}")
    stop_time = _positive(args.stop_time, "--stop-time") if args.stop_time else None
    report = run_bench(runs=args.runs, warm=args.warm, progress=not args.json,
                       jobs=args.jobs, stop_time=stop_time)
    if args.json:
        print(json.dumps(report, indent=2))
    return 0


def _parser() -> argparse.ArgumentParser:
    from beltsync import __version__
    parser = _Parser(prog="beltsync", description="Block-diagram control-systems toolbox.")
    parser.add_argument("--version", action="version", version=f"beltsync {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    blocks = sub.add_parser("blocks", help="list every block type")
    blocks.add_argument("--json", action="store_true", help="print JSON")
    blocks.set_defaults(run=_cmd_blocks)

    def model_args(p):
        p.add_argument("file", help="a diagram YAML file")
        p.add_argument("--set", action="append", metavar="BLOCK.PARAM=VALUE",
                       help="override a parameter (repeatable)")
        p.add_argument("--library", action="append", default=[], metavar="DIR",
                       help="another folder of composite blocks (repeatable)")

    check = sub.add_parser("check", help="validate a diagram and print its connections")
    model_args(check)
    check.set_defaults(run=_cmd_check)

    draw = sub.add_parser("draw", help="draw a diagram")
    model_args(draw)
    draw.add_argument("-o", "--output", required=True, help="FILE.png, .pdf or .svg")
    draw.add_argument("--expand", action="store_true", help="draw composites' insides")
    draw.set_defaults(run=_cmd_draw)

    simulate = sub.add_parser("simulate", help="run a diagram")
    model_args(simulate)
    simulate.add_argument("--solver", help="ode1..ode5, RK45, DOP853, LSODA")
    simulate.add_argument("--step", help="fixed step (s)")
    simulate.add_argument("--stop-time", help="stop time (s)")
    simulate.add_argument("--seed", type=int, help="the diagram's seed parameter")
    simulate.add_argument("--engine", choices=("compiled", "python", "reference"),
                          default="compiled", help="compiled (default), python or reference")
    simulate.add_argument("--out", metavar="DIR", help="write CSV, NPZ, JSON and figures here")
    simulate.add_argument("--json", action="store_true", help="print one JSON object")
    simulate.set_defaults(run=_cmd_simulate)

    step = sub.add_parser("step", help="linearize a loop at rest and show its unit "
                          "step responses (Figures 7-8)")
    model_args(step)
    step.add_argument("--output", help="the output paired with the inputs (default: the "
                      "first with as many elements)")
    step.add_argument("--feedforward", action=argparse.BooleanOptionalAction, default=None,
                      help="set controller.feedforward (default: as the diagram says)")
    step.add_argument("--stop-time", help="length of the responses (s)")
    step.add_argument("--small-step", default="0.01",
                      help="step of the nonlinear overlay, input units (0.01)")
    step.add_argument("--engine", choices=("compiled", "python", "reference"),
                      default="python", help="engine of the nonlinear overlay (python: no "
                      "compile time for a short run)")
    step.add_argument("--no-overlay", action="store_true",
                      help="skip the nonlinear simulation")
    step.add_argument("--out", metavar="DIR", help="write figures, JSON and NPZ here")
    step.add_argument("--json", action="store_true", help="print one JSON object")
    step.set_defaults(run=_cmd_step)

    from beltsync.analysis import bode_cli
    bode_cli.add_parser(sub)

    repro = sub.add_parser("reproduce", help="the paper's Table 3 and Figures 9-15")
    repro.add_argument("--scenarios", help="scenario file (default diagrams/scenarios.yaml)")
    repro.add_argument("--seeds", type=int, default=20,
                       help="other noise realisations per configuration (20)")
    repro.add_argument("--out", metavar="DIR", help="write figures and reproduce.json here")
    repro.add_argument("--json", action="store_true", help="print one JSON object")
    repro.set_defaults(run=_cmd_reproduce)

    report = sub.add_parser("report", help="run a study and write its PDF report "
                            "(default: the paper's study)")
    report.add_argument("study", nargs="?", help="a study file (default studies/paper.yaml)")
    report.add_argument("-o", "--output", metavar="FILE.pdf",
                        help="the PDF (default reports/beltsync-report.pdf for the paper's "
                        "study, reports/STUDY.pdf otherwise)")
    report.add_argument("--seeds", type=int, help="noise realisations per paper "
                        "configuration (default: the study's)")
    report.add_argument("--quiet", action="store_true", help="no progress on stderr")
    report.set_defaults(run=_cmd_report)

    bench = sub.add_parser("bench", help="measure the reference and fast paths")
    bench.add_argument("--runs", type=int, default=1000, help="Monte Carlo runs (1000)")
    bench.add_argument("--warm", type=int, default=5, help="warm fast-path runs (5)")
    bench.add_argument("--jobs", type=int, default=0, help="processes (0: all cores)")
    bench.add_argument("--stop-time", help="end every run at this time (s) instead of at "
                       "the catch: a quick check of the command, not the measured case")
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.set_defaults(run=_cmd_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        status = args.run(args)
        sys.stdout.flush()   # inside the try: a closed pipe shows up here
        return status
    except BrokenPipeError:
        # the reader went away (beltsync check FILE | head): stop quietly, and keep
        # Python from complaining again when it flushes stdout at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except BeltsyncError as error:
        sys.stderr.write(f"beltsync: {error}\n")
        return 2
    except OSError as error:
        # a file that cannot be written (--out into a file, a full disk): one line
        sys.stderr.write(f"beltsync: {error}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("beltsync: interrupted\n")
        return 130


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
