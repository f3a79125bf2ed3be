"""The ``beltsync`` command.

Exit statuses (README "What is promised", docs/diagrams.md "What is checked, and the
errors"), each failure one line on stderr and never a traceback:

- 0: done (a run ended at its stop time or stop condition; with ``--json`` also a run
  that ended in trouble: the JSON's ``stop_reason`` and ``message`` say so);
- 1: stdout was closed by its reader (``beltsync check FILE | head``);
- 2: bad input (``FILE:LINE: FIELD: what is wrong``, or a bad option);
- 3: a run ended in trouble (``flag``, ``nonfinite``, ``failed``): the line names the
  block, signal and time; ``--out`` files are written all the same;
- 70: an internal error (a bug of beltsync: ``beltsync: internal error: ...; please
  report``);
- 130: interrupted.

Python warnings raised while a command runs (numpy, python-control, numba) never reach
stderr; an internal error's line quotes the first.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import warnings
from pathlib import Path

from beltsync.errors import BeltsyncError, one_line

__all__ = ["main", "EXIT_OK", "EXIT_INPUT", "EXIT_TROUBLE", "EXIT_INTERNAL"]

#: Exit statuses (see the module docstring).
EXIT_OK, EXIT_INPUT, EXIT_TROUBLE, EXIT_INTERNAL = 0, 2, 3, 70


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit status 2."""

    def error(self, message):
        sys.stderr.write(f"beltsync: {message} (see 'beltsync --help')\n")
        raise SystemExit(2)


def _cmd_blocks(args) -> int:
    from beltsync.api import block_types
    if args.markdown:
        from beltsync.api.catalog import block_reference
        print(block_reference())
        return 0
    described = block_types()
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


def _load(args):
    """The diagram named on the command line, with its --set and --library."""
    from beltsync.api import load
    from beltsync.diagram.scopes import parse_set_options
    return load(args.file, set=parse_set_options(args.set), library=args.library,
                allow_python=args.allow_python)


def _cmd_check(args) -> int:
    print(_load(args).connections())
    return 0


def _cmd_draw(args) -> int:
    from beltsync.diagram.draw import run_draw
    model = _load(args)
    try:
        text = run_draw(model.resolved, args)
    except BeltsyncError:
        raise
    except ValueError as exc:   # the drawing's own refusals (an unknown suffix, ...)
        raise BeltsyncError(str(exc)) from None
    print(text)
    return 0


def _positive(text: str, option: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise BeltsyncError(f"{option} {text!r}: expected a number") from None
    if not value > 0 or value == float("inf"):
        raise BeltsyncError(f"{option} {text!r}: must be a positive number")
    return value


def _tell(text: str) -> None:
    """A progress line for the user, on stderr (stdout may be JSON)."""
    print(f"beltsync: {text}", file=sys.stderr, flush=True)


def _solver(text: str | None) -> str | None:
    """`text` if it names a solver, else a one-line refusal naming ``--solver``."""
    if text is not None:
        from beltsync.numerics import get_solver
        try:
            get_solver(text)
        except BeltsyncError as error:
            raise BeltsyncError(f"--solver: {error.message}") from None
    return text


def _cmd_simulate(args) -> int:
    if args.seed is not None and args.seed < 0:
        raise BeltsyncError(f"--seed {args.seed}: expected a whole number >= 0")
    _solver(args.solver)
    model = _load(args)
    step = _positive(args.step, "--step") if args.step else None
    stop_time = _positive(args.stop_time, "--stop-time") if args.stop_time else None
    result = model.simulate(engine=args.engine, solver=args.solver, step=step,
                            stop_time=stop_time, seed=args.seed, progress=_tell)
    files = result.save(args.out) if args.out else []
    if args.json:
        data = result.summary()
        data["files"] = [str(f) for f in files]
        print(json.dumps(data, indent=2, allow_nan=False))
    else:
        print(result.summary_text())
        for f in files:
            print(f"  wrote {f}")
    if result.ok or args.json:
        return EXIT_OK
    sys.stdout.flush()
    sys.stderr.write(f"beltsync: {one_line(result.model.file)}: the run ended with "
                     f"{result.stop_reason}: {one_line(result.message)}\n")
    return EXIT_TROUBLE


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
    out = _out_dir(args.out) if args.out else None
    model = _load(args)
    stop_time = _positive(args.stop_time, "--stop-time") if args.stop_time else None
    small_step = _positive(args.small_step, "--small-step")
    analysis = model.step(output=args.output, stop_time=stop_time, small_step=small_step,
                          engine=args.engine, nonlinear=not args.no_overlay)
    files = analysis.save(out) if out is not None else []
    if args.json:
        summary = analysis.summary()
        summary["files"] = [str(f) for f in files]
        print(json.dumps(summary, indent=2))
    else:
        print(analysis.summary_text())
        for f in files:
            print(f"  wrote {f}")
    return 0


def _cmd_reproduce(args) -> int:
    from beltsync.api import reproduce
    from beltsync.paper.reproduce import table_text
    if args.seeds < 0:
        raise BeltsyncError(f"--seeds {args.seeds}: expected a whole number >= 0")
    if args.study:
        from beltsync.paper.scenarios import load_scenarios
        from beltsync.paper.studies import run_study
        data, text = run_study(args.study, load_scenarios(args.scenarios), seeds=args.seeds,
                               progress=not args.json,
                               out=_out_dir(args.out) if args.out else None)
        print(json.dumps(data, indent=1) if args.json else text)
        return 0
    out = _out_dir(args.out) if args.out else None
    report = reproduce(args.scenarios, seeds=args.seeds, out=out, progress=not args.json)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(table_text(report))
        for number, file in sorted(report["figures"].items()):
            print(f"  Figure {number}: {file}")
    return 0


def _cmd_report(args) -> int:
    from beltsync.api import make_report
    troubled = []
    path, pages = make_report(args.study, args.output, seeds=args.seeds,
                              progress=not args.quiet,
                              on_trouble=lambda *run: troubled.append(run))
    print(f"wrote {path} ({pages} pages)")
    if not troubled:
        return EXIT_OK
    sys.stdout.flush()
    name, reason, message = troubled[0]
    more = f" (and {len(troubled) - 1} more runs)" if len(troubled) > 1 else ""
    sys.stderr.write(f"beltsync: {one_line(str(path))}: run {one_line(name)!r} ended with "
                     f"{reason}: {one_line(message)}{more}\n")
    return EXIT_TROUBLE


def _cmd_schema(args) -> int:
    from beltsync.schemas import json_schema
    print(json.dumps(json_schema(args.kind), indent=2))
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


#: Modules that add subcommands of their own: each has ``add_command(subparsers)``,
#: which calls ``subparsers.add_parser(...)`` and sets ``run=`` (a function of the parsed
#: arguments returning the exit status) with ``set_defaults``. Errors it raises as
#: :class:`~beltsync.errors.BeltsyncError` end in one line and exit status 2.
COMMAND_MODULES: tuple[str, ...] = ("beltsync.sweep.cli", "beltsync.sim.command")


def _parser() -> argparse.ArgumentParser:
    from beltsync import __version__
    parser = _Parser(prog="beltsync", description="Block-diagram control-systems toolbox.")
    parser.add_argument("--version", action="version", version=f"beltsync {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    blocks = sub.add_parser("blocks", help="list every block type")
    shown = blocks.add_mutually_exclusive_group()
    shown.add_argument("--json", action="store_true", help="print JSON")
    shown.add_argument("--markdown", action="store_true",
                       help="print the block reference as Markdown (docs/blocks.md)")
    blocks.set_defaults(run=_cmd_blocks)

    from beltsync.diagram.scopes import add_model_arguments

    def model_args(p):
        add_model_arguments(p, "engagement, joint_speed_loop, dc_motor, ...")

    check = sub.add_parser("check", help="validate a diagram and print its connections")
    model_args(check)
    check.set_defaults(run=_cmd_check)

    draw = sub.add_parser("draw", help="draw a diagram")
    model_args(draw)
    from beltsync.diagram.draw import add_draw_arguments
    add_draw_arguments(draw)
    draw.set_defaults(run=_cmd_draw)

    simulate = sub.add_parser("simulate", help="run a diagram")
    model_args(simulate)
    simulate.add_argument("--solver", help="ode1..ode5, RK45, DOP853, LSODA")
    simulate.add_argument("--step", help="fixed step (s)")
    simulate.add_argument("--stop-time", help="stop time (s)")
    simulate.add_argument("--seed", type=int, help="the diagram's seed parameter")
    simulate.add_argument("--engine", choices=("auto", "compiled", "python", "reference"),
                          default="auto", help="auto (default: compiled if cached, else the "
                          "quicker of compiling and the python engine), "
                          "compiled, python or reference")
    simulate.add_argument("--out", metavar="DIR", help="write CSV, NPZ, JSON and figures here")
    simulate.add_argument("--json", action="store_true", help="print one JSON object")
    simulate.set_defaults(run=_cmd_simulate)

    step = sub.add_parser("step", help="linearize a loop at rest and show its unit "
                          "step responses (Figures 7-8)")
    model_args(step)
    step.add_argument("--output", help="the output paired with the inputs (default: the "
                      "first with as many elements)")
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
    repro.add_argument("--study",
                       choices=("select", "sensitivity", "elbow", "feedforward"),
                       help="run a study behind Table 2 (docs/reproduction.md; minutes)")
    repro.set_defaults(run=_cmd_reproduce)

    report = sub.add_parser("report", help="run a study and write its PDF report "
                            "(default: the paper's study)")
    report.add_argument("study", nargs="?", help="a study file or a packaged study's name "
                        "(paper, dc_motor; default paper)")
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
    bench.add_argument("--jobs", type=int, default=0,
                       help="worker threads of the Monte Carlo batch (0: one per core)")
    bench.add_argument("--stop-time", help="end every run at this time (s) instead of at "
                       "the catch: a quick check of the command, not the measured case")
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.set_defaults(run=_cmd_bench)

    schema = sub.add_parser("schema", help="print the JSON Schema of a diagram, "
                            "composite-block or study file")
    schema.add_argument("kind", choices=("diagram", "block", "study"))
    schema.set_defaults(run=_cmd_schema)

    for name in COMMAND_MODULES:
        import importlib
        importlib.import_module(name).add_command(sub)
    return parser


class _Warnings:
    """Python warnings of a command: counted, the first kept, none printed (the
    ``showwarning`` of :func:`main`; nothing is stored per warning, so a run warning at
    every step costs no memory)."""

    def __init__(self):
        self.count, self.first = 0, ""

    def show(self, message, category, filename, lineno, file=None, line=None):
        self.count += 1
        if not self.first:
            self.first = f"{category.__name__}: {message}"


def _internal_error(error: BaseException, caught: _Warnings) -> str:
    """The one line of an unexpected exception (a bug): its class and message, cut."""
    def cut(text: str, width: int) -> str:
        text = " ".join(text.split())
        return text if len(text) <= width else text[:width - 3] + "..."
    text = str(error)
    what = type(error).__name__ + (f": {cut(text, 200)}" if text else "")
    if caught.first:
        what += f" (after the warning {cut(caught.first, 120)})"
    return f"beltsync: internal error: {one_line(what)}; please report it\n"


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (see the module docstring)."""
    caught = _Warnings()
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = caught.show
        try:
            parser = _parser()          # imports the commands' modules
        except Exception as error:      # noqa: BLE001 - a bug: one line
            sys.stderr.write(_internal_error(error, caught))
            return EXIT_INTERNAL
        args = parser.parse_args(argv)  # its refusals: one line, SystemExit(2)
        return _run(args, caught)


def _run(args, caught: _Warnings) -> int:
    """`args.run(args)` with every way out turned into an exit status and one line."""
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
        # bad input, or (a user's callable failing in a run) trouble in a run
        return getattr(error, "exit_status", EXIT_INPUT)
    except OSError as error:
        # a file that cannot be written (--out into a file, a full disk): one line
        sys.stderr.write(f"beltsync: {one_line(str(error))}\n")
        return EXIT_INPUT
    except KeyboardInterrupt:
        sys.stderr.write("beltsync: interrupted\n")
        return 130
    except Exception as error:   # noqa: BLE001 - a bug: one line, never a traceback
        sys.stderr.write(_internal_error(error, caught))
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
