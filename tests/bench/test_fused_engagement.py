"""The hand-fused engagement kernel against the diagram it restates.

The diagram's run (the generic compiled fast path of ``diagrams/engagement.yaml``) is
the independent answer: the fused kernel shares no code with it (no block function, no
generated code, its own root finder), only the parameter values read from the model.
"""

import math
import warnings

import numpy as np
import pytest

pytest.importorskip("numba")

from beltsync.analysis.engagement import engagement_metrics  # noqa: E402
from beltsync_assembly_line.bench.fused_engagement import _uniform_pair, run_fused  # noqa: E402
from beltsync_assembly_line.bench.fused_model import parameters_from_model  # noqa: E402
from beltsync.bench.run import engagement_path  # noqa: E402
from beltsync.diagram.resolve import load_model  # noqa: E402
from beltsync.primitives.sources import uniform_unit  # noqa: E402
from beltsync.sim.run import simulate  # noqa: E402

# Configuration 1 (the paper's Figure 9) and configuration 5 (another start point, the
# belt at 2.5 m/s so that Eq. 26 loses its solution and the clip branch runs), each with
# the torque disturbance and the sensor noise on, seeds as in diagrams/scenarios.yaml.
CASES = {
    "configuration 1": {"seed": "1"},
    "configuration 5, seed 3": {"x_P0": "-1.0", "y_P0": "-0.5", "v_belt": "2.5",
                                "v_Pe": "1.0", "seed": "3"},
}

# The catch time: the brief's bound. Both paths stop within 1e-14 s of the root of the
# same interpolant (scipy's brentq there, bisection here), so 1e-9 relative has five
# orders of magnitude of room.
CATCH_RTOL = 1e-9
# The extremes: at the step starts the two paths do the same arithmetic in the same
# order (they agree bit for bit when measured); the last row, at the located catch, is
# interpolated on the dense output with sums in another order (numpy's matrix product
# there, scalar sums here): round-off of 1e-16 relative in the stages, seen as up to
# 3e-14 relative in the angles. 1e-11 relative bounds that with room, and is still six
# orders below the smallest effect of one noise sample.
EXTREME_RTOL = 1e-11
EXTREMES = ("vP_max_m_s", "theta1_min_deg", "theta1_max_deg", "theta2_min_deg",
            "theta2_max_deg", "dtheta1_min_rad_s", "dtheta1_max_rad_s",
            "dtheta2_min_rad_s", "dtheta2_max_rad_s")


def _both(overrides):
    model = load_model(engagement_path(), overrides)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        generic = simulate(model, engine="compiled")
    return generic, run_fused(parameters_from_model(model))


@pytest.fixture(scope="module", params=list(CASES))
def runs(request):
    return _both(CASES[request.param])


def test_same_catch_time_as_the_diagram(runs):
    generic, fused = runs
    assert generic.stop_reason == "condition" and fused["stop_reason"] == "condition"
    assert fused["stop_time"] == pytest.approx(generic.stop_time, rel=CATCH_RTOL, abs=0)
    assert fused["rows"] == generic.time.size      # the same steps, then the catch


def test_same_extremes_of_the_table_3_signals(runs):
    generic, fused = runs
    metrics = engagement_metrics(generic)
    for name in EXTREMES:
        assert fused[name] == pytest.approx(metrics[name], rel=EXTREME_RTOL, abs=0), name
    # the smallest range is the catch tolerance, reached at the located catch
    assert fused["miss_distance_m"] == pytest.approx(metrics["miss_distance_m"], abs=1e-12)


def test_the_noise_and_disturbance_matter_at_this_tolerance():
    """Another seed moves the catch by far more than CATCH_RTOL: the agreement above
    is evidence that the fused kernel draws the same numbers, not that noise is small."""
    first = run_fused(parameters_from_model(load_model(engagement_path(), {"seed": "1"})))
    other = run_fused(parameters_from_model(load_model(engagement_path(), {"seed": "2"})))
    assert abs(first["stop_time"] - other["stop_time"]) > 1e3 * CATCH_RTOL * first["stop_time"]


@pytest.mark.parametrize("seed, k", [(2, 0), (3, 17), (12345, 10 ** 6)])
def test_the_noise_streams_are_the_simulators(seed, k):
    low, high = -0.25, 0.75
    expected = low + (high - low) * uniform_unit(seed, 2, k)
    assert np.array(_uniform_pair(float(seed), k, low, high)).tolist() == expected.tolist()


def test_a_stop_time_before_the_catch_ends_there():
    model = load_model(engagement_path())
    fused = run_fused(parameters_from_model(model, stop_time=0.05))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        generic = simulate(model, stop_time=0.05, engine="compiled")
    assert fused["stop_reason"] == generic.stop_reason == "stop_time"
    assert fused["rows"] == generic.time.size == 501
    assert fused["theta1_max_deg"] == pytest.approx(
        math.degrees(np.max(generic["theta"][:, 0])), rel=EXTREME_RTOL)


def test_other_structures_are_refused():
    from beltsync.diagram.resolve import load_model as load
    motor = load(engagement_path().parent / "examples" / "dc_motor.yaml")
    with pytest.raises(ValueError, match="engagement.yaml only"):
        parameters_from_model(motor)
    with pytest.raises(ValueError, match="gain_update_period"):
        parameters_from_model(load_model(engagement_path(),
                                         {"controller.gain_update_period": "1e-3"}))
