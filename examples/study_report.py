"""Run a study from Python and write its PDF report.

    python examples/study_report.py [OUT_FOLDER]

The packaged ``dc_motor`` study (two runs of the DC motor speed loop); the paper's study
is ``beltsync.make_report("paper")`` (several minutes: 105 engagements).
"""

import sys
from pathlib import Path

import beltsync

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/examples")

study = beltsync.load_study("dc_motor")
print(f"{study.title}: runs {', '.join(run.name for run in study.runs)}")
pdf, pages = beltsync.make_report(study, out / "dc_motor.pdf")
print(f"wrote {pdf} ({pages} pages)")
