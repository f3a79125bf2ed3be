"""beltsync: a block-diagram control-systems toolbox.

Its flagship model is a planar two-link arm guided by the linear homing guidance law
onto a slot on a moving belt, driven by a computed-torque PI controller and simulated
with fixed-step ODE5 (see ``docs/`` and the README).

The public API (``docs/api.md``)::

    import beltsync
    model = beltsync.load("engagement")          # a file, a packaged name, YAML or a dict
    result = model.simulate(seed=7)
    result["tip_speed"], result.stop_reason, result.metrics
    model = beltsync.load("joint_speed_loop", set={"controller.feedforward": False})
    model.linearize()                            # control.StateSpace, names kept

Every bad input raises :class:`DiagramError` (a ``ValueError``) with the one-line
message the command line prints.
"""

from beltsync.version import __version__

# The names below are beltsync.api's, which loads their modules on first use, so that
# ``import beltsync`` (and the command line's start) does not import python-control,
# numba or matplotlib.
_API = ("load", "Model", "ENGINES", "Result", "StepAnalysis", "BodeAnalysis", "Diagram",
        "block_types", "load_study", "make_report", "reproduce", "View", "write_view",
        "serve")

__all__ = ["__version__", "DiagramError", *_API]

from beltsync.errors import DiagramError  # noqa: E402  (light: no third-party imports)


def __getattr__(name):
    if name in _API:
        import importlib
        value = getattr(importlib.import_module("beltsync.api"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'beltsync' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_API))
