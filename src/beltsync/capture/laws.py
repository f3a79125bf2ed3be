"""The paper's engagement under each guidance law.

:data:`LAWS` names the laws and the guidance composite that holds each; the paper's LHG
(``blocks/guidance.yaml``) is the default. :func:`engagement_model` loads
``diagrams/engagement.yaml`` with its ``guidance`` block swapped for the law's composite
(same ports) and any overrides, one model per call.
"""

from __future__ import annotations

import atexit
import copy
import shutil
import tempfile
from functools import lru_cache
from pathlib import Path

import yaml

from beltsync.errors import DiagramError
from beltsync.resources import find_diagram

__all__ = ["LAWS", "LAW_TITLES", "engagement_spec", "engagement_file", "engagement_model"]

#: law name -> guidance composite type
LAWS = {"lhg": "guidance", "pursuit": "guidance_pursuit", "pn": "guidance_pn",
        "soft": "guidance_soft"}

#: law name -> how tables and figures call it
LAW_TITLES = {"lhg": "LHG (paper)", "pursuit": "pure pursuit",
              "pn": "proportional navigation", "soft": "soft catch"}

#: parameters the engagement passes to the composite of a law, beyond a1, a2, v_Pe
_LAW_WIRING = {"soft": {"catch_range": "catch_tolerance"}}


@lru_cache(maxsize=None)
def _base_spec() -> dict:
    with open(find_diagram("engagement"), encoding="utf-8") as stream:
        return yaml.safe_load(stream)


def engagement_spec(law: str = "lhg") -> dict:
    """The engagement diagram as a dict, with the guidance of `law` (a key of
    :data:`LAWS`)."""
    if law not in LAWS:
        raise DiagramError(f"unknown guidance law {law!r} (one of {', '.join(LAWS)})",
                           field="law")
    spec = copy.deepcopy(_base_spec())
    guidance = spec["blocks"]["guidance"]
    guidance["type"] = LAWS[law]
    guidance.update(_LAW_WIRING.get(law, {}))
    if law != "lhg":
        spec["diagram"] = f"engagement_{law}"
    return spec


@lru_cache(maxsize=None)
def engagement_file(law: str = "lhg") -> Path:
    """A diagram file of the engagement under `law`: ``diagrams/engagement.yaml`` for
    LHG, else a copy with the law's guidance written once per process into a scratch
    folder (loading a file is ten times faster than loading a dict, whose YAML is
    written and read again at every load)."""
    if law == "lhg":
        return Path(find_diagram("engagement"))
    folder = Path(tempfile.mkdtemp(prefix="beltsync-laws-"))
    atexit.register(shutil.rmtree, folder, True)
    path = folder / f"engagement_{law}.yaml"
    path.write_text(yaml.safe_dump(engagement_spec(law), sort_keys=False), encoding="utf-8")
    return path


def engagement_model(law: str = "lhg", set: dict | None = None):
    """The engagement under `law` with overrides `set` (as :func:`beltsync.load`)."""
    import beltsync       # the public API, imported late: it imports this package
    return beltsync.load(engagement_file(law), set=set)
