"""The fold argument (beltsync_assembly_line.paper.fold, docs/reproduction.md "Why the elbow is slow"):
the elbow speed is the tip's radial speed over a lever, checked on closed forms and on
a simulated engagement."""

import math

import numpy as np
import pytest

from beltsync.diagram.resolve import load_model
from beltsync_assembly_line.paper.fold import (filtered_derivative, fold_point, fold_profile, lever,
                                 radial_speed, radius)
from beltsync_assembly_line.paper.scenarios import load_scenarios
from beltsync.sim.run import simulate

A = 1.25                       # m, Table 1's equal links


def test_equal_links_closed_forms():
    theta2 = np.radians(np.linspace(-179.0, -1.0, 179))
    # r = 2 a cos(theta2/2) and lever = a |sin(theta2/2)| for a1 = a2 = a (half-angle
    # identities): equal to round-off
    np.testing.assert_allclose(radius(theta2, A, A), 2 * A * np.cos(theta2 / 2), rtol=1e-12)
    np.testing.assert_allclose(lever(theta2, A, A), A * np.abs(np.sin(theta2 / 2)),
                               rtol=1e-12)


def test_identity_on_an_analytic_motion_with_unequal_links():
    # theta2(t) = -2 + 0.5 sin(3 t): dtheta2/dt against dr/dt of the law of cosines,
    # differentiated by central differences at 1e-5 s (error ~ h^2 r''' / 6, below 1e-8)
    a1, a2 = 0.7, 1.3
    t = np.linspace(0.0, 2.0, 200001)
    theta2 = -2.0 + 0.5 * np.sin(3.0 * t)
    r = radius(theta2, a1, a2)
    p = np.column_stack([r, np.zeros_like(r)])        # any direction: only |p| counts
    speed = radial_speed(t, p)
    inner = slice(1, -1)
    np.testing.assert_allclose(speed[inner] / lever(theta2, a1, a2)[inner],
                               (1.5 * np.cos(3.0 * t))[inner], atol=1e-8)


def test_filtered_derivative_of_a_sampled_ramp():
    # u = c t sampled every h and held: the error e_k = u_k - x_k obeys
    # e_k = c h + (1 - alpha) e_(k-1), alpha = 1 - exp(-h / tau), so the estimate is
    # c h (1 - (1 - alpha)^k) / (alpha tau), exactly (round-off only)
    c, h, tau = 3.0, 1e-4, 1e-3
    k = np.arange(400)
    alpha = 1.0 - math.exp(-h / tau)
    expected = c * h * (1.0 - (1.0 - alpha) ** k) / (alpha * tau)
    np.testing.assert_allclose(filtered_derivative(k * h, c * k * h, tau), expected,
                               rtol=1e-10, atol=1e-12)


@pytest.fixture(scope="module")
def fold_run():
    """Configuration 1 (seed 1) to 0.17 s: the fold ends at 0.159 s (docs/reproduction.md),
    so this is the shortest run that holds it whole; the engagement's compiled kernel
    is the one every engagement test shares."""
    scenarios = load_scenarios()
    model = load_model(scenarios.diagram, scenarios.get(1).overrides(scenarios.seed))
    return simulate(model, stop_time=0.17)


def test_identity_on_a_simulated_engagement(fold_run):
    profile = fold_profile(fold_run, A, A)
    point = fold_point(profile)
    # the run shows the fold: theta2's minimum is inside it, not at its end, and the
    # elbow folds at more than 2 rad/s (the model's -2.21 rad/s at 0.102 s)
    assert point["fold_end"] < 0.165 and point["theta2_dot"] < -2.0
    inner = slice(2, -2)       # central differences inside; one-sided at the two ends
    predicted = profile["r_dot"][inner] / profile["lever"][inner]
    # dr/dt from central differences of the logged tip position at h = 1e-4 s: their
    # error is about h |jump of r''| / 4 where the torque disturbance's 1 ms steps make
    # the tip's radial acceleration jump (up to ~5 m/s^2 here), ~1.2e-4 m/s, over a
    # lever of 1.2 m ~1e-4 rad/s (1.5e-4 observed); 1e-3 rad/s is 0.05 % of the fold's
    # speed, and a lever off by 2 % (a instead of a |sin(theta2/2)|) errs by 4e-2
    np.testing.assert_allclose(profile["theta2_dot"][inner], predicted, rtol=0, atol=1e-3)
    # with the tip block's own velocity the identity holds to round-off
    p = np.asarray(fold_run["tip_position"])
    v = np.asarray(fold_run["tip_velocity"])
    exact = np.sum(p * v, axis=1) / np.hypot(p[:, 0], p[:, 1]) / profile["lever"]
    np.testing.assert_allclose(profile["theta2_dot"], exact, rtol=1e-10, atol=1e-12)
    # the lever over the fold is the "about 1.2 m" of the argument
    mask = profile["time"] <= point["fold_end"]
    assert 1.19 < profile["lever"][mask].min() < profile["lever"][mask].max() < 1.24


def test_reproduce_study_fold_prints_each_point():
    # `beltsync reproduce --study fold` without the seed mean: every point of the
    # argument is printed for configurations 1-4, and the data is JSON-ready
    import json

    from beltsync_assembly_line.paper.studies import run_study
    data, text = run_study("fold", load_scenarios(), seeds=0, progress=False)
    json.dumps(data)
    assert [r["conf"] for r in data["configurations"]] == [1, 2, 3, 4]
    for needle in ("identity on the logged run", "filtered derivative", "start-up step",
                   "initial engagement speed above", "running past the catch",
                   "loop lag"):
        assert needle in text, needle
    for r in data["configurations"]:
        # the paper's minimum needs a faster tip than the model's: the argument itself
        assert -r["implied_r_dot"][0] > 2 * -r["r_dot"] > 0
