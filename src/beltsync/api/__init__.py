"""The public Python API of beltsync (re-exported by :mod:`beltsync`).

The layers below it (diagram, sim, analysis, paper, report) are the implementation; this
package is the surface a user imports and the command line calls.
"""

from beltsync.api.bode import BodeAnalysis
from beltsync.api.builder import Diagram
from beltsync.api.catalog import block_types
from beltsync.api.model import ENGINES, Model, load
from beltsync.api.result import Result
from beltsync.api.serving import serve, write_view
from beltsync.api.step import StepAnalysis
from beltsync.api.studies import load_study, make_report, reproduce
from beltsync.api.view import View

__all__ = ["load", "Model", "Result", "StepAnalysis", "BodeAnalysis", "Diagram",
           "block_types",
           "load_study", "make_report", "reproduce", "ENGINES", "View", "write_view",
           "serve"]
