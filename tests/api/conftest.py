"""Fixtures of the public-API tests."""

import pytest


@pytest.fixture
def lag_diagram():
    """A first-order loop built in Python: y' = k (1 - y / tau), y(0) = 0, so
    y(t) = tau (1 - exp(-k t / tau)) (hand-solved)."""
    import beltsync
    d = beltsync.Diagram("lag_loop", parameters={"k": 2, "tau": 0.5})
    d.add("ref", "step", step_time=0, final=1)
    d.add("err", "sum", signs="+-")
    d.add("ctrl", "gain", K="k")
    d.add("plant", "integrator")
    d.add("fb", "gain", K="1/tau")
    d.connect("ref.y", "err.u1").connect("fb.y", "err.u2").connect("err.y", "ctrl.u")
    d.connect("ctrl.y", "plant.u").connect("plant.y", "fb.u")
    d.solver(method="ode5", step=1e-3, stop_time=2)
    d.log("plant.y", label="y").log("err.y")
    return d
