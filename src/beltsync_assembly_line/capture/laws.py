"""The paper's engagement under each guidance law.

:data:`LAWS` names the laws and the guidance composite that holds each; the paper's LHG
(``blocks/guidance.yaml``) is the default. :func:`engagement_model` loads
``diagrams/engagement.yaml`` with its ``guidance`` block swapped for the law's composite
(same ports), an optional actuator torque limit, and any overrides, one model per call.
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


#: Default actuator torque limit (N m): never reached, so the limit is off.
TORQUE_LIMIT_OFF = 1.0e12


def engagement_spec(law: str = "lhg") -> dict:
    """The engagement diagram as a dict, with the guidance of `law` (a key of
    :data:`LAWS`) and an actuator torque limit between the controller and the arm: a
    ``saturation`` block ``actuator`` at +-``torque_limit`` (a diagram parameter, N m,
    a number or ``[joint 1, joint 2]``; default :data:`TORQUE_LIMIT_OFF`, never
    reached), whose output is logged as ``tau_applied``."""
    if law not in LAWS:
        raise DiagramError(f"unknown guidance law {law!r} (one of {', '.join(LAWS)})",
                           field="law")
    spec = copy.deepcopy(_base_spec())
    guidance = spec["blocks"]["guidance"]
    guidance["type"] = LAWS[law]
    guidance.update(_LAW_WIRING.get(law, {}))
    spec["diagram"] = f"engagement_{law}"
    spec["parameters"]["torque_limit"] = TORQUE_LIMIT_OFF
    spec["blocks"]["actuator"] = {"type": "saturation", "lower": "-torque_limit",
                                  "upper": "torque_limit", "size": 2}
    spec["wires"] = [w for w in spec["wires"] if w != "controller.tau -> manipulator.tau"]
    spec["wires"] += ["controller.tau -> actuator.u", "actuator.y -> manipulator.tau"]
    spec["log"]["tau_applied"] = "actuator.y"
    return spec


@lru_cache(maxsize=None)
def engagement_file(law: str = "lhg") -> Path:
    """A diagram file of :func:`engagement_spec`, written once per process into a
    scratch folder (loading a file is ten times faster than loading a dict, whose YAML
    is written and read again at every load)."""
    folder = Path(tempfile.mkdtemp(prefix="beltsync-laws-"))
    atexit.register(shutil.rmtree, folder, True)
    path = folder / f"engagement_{law}.yaml"
    path.write_text(yaml.safe_dump(engagement_spec(law), sort_keys=False), encoding="utf-8")
    return path


def engagement_model(law: str = "lhg", set: dict | None = None):
    """The engagement under `law` with overrides `set` (``{"v_belt": 1.0,
    "torque_limit": [400, 150]}``, as ``--set`` takes them): a resolved model for
    :func:`beltsync.sim.run.simulate`."""
    from beltsync.diagram.resolve import load_model
    overrides = {str(k): (v if isinstance(v, str) else repr(v)) for k, v in
                 (set or {}).items()}
    return load_model(engagement_file(law), overrides)
