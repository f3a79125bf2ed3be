"""The shipped diagrams, built as python-control systems, against independent answers.

Each example in ``diagrams/examples/`` is resolved from its YAML, interconnected by
:func:`beltsync.diagram.build.build_system`, simulated with python-control's
``input_output_response`` (DOP853, rtol 1e-10, atol 1e-12) and compared with the same
system written out in this file from its textbook equations: python-control's exact
(matrix-exponential) step responses for the linear loops, a piecewise-smooth
``scipy.integrate.solve_ivp`` solution for the saturating DC-motor loop. The paper's
diagrams (``engagement``, ``joint_speed_loop``) are checked to load, flatten and build in
both shapes, and the joint-speed loop's linearization against Eq. 18.
"""

from pathlib import Path

import control as ct
import numpy as np
import pytest

from beltsync.diagram.spec import file_kind
from scipy.integrate import solve_ivp

from beltsync.diagram.build import build_flat_system, build_system
from beltsync.diagram.flatten import flatten
from beltsync.diagram.resolve import load_model

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "diagrams" / "examples"
DIAGRAMS = ROOT / "diagrams"
ALL_DIAGRAMS = [p for p in sorted(DIAGRAMS.glob("*.yaml")) + sorted(EXAMPLES.glob("*.yaml"))
                if file_kind(p) == "diagram"]

# Tight integration: DOP853 (order 8) with rtol 1e-10, atol 1e-12. For these smooth,
# stable, O(1) responses over a few seconds the global error is a few 1e-10 (local
# errors ~1e-10 per step, damped by the stable dynamics rather than accumulated).
IVP = dict(rtol=1e-10, atol=1e-12, method="DOP853")
# Linear loops against ct.step_response (exact discretisation by the matrix exponential
# for a constant input, round-off ~1e-13): the difference is the DOP853 error above,
# ~1e-10 absolute on outputs of size ~1; 1e-8 leaves a factor 50-100 for solver-dependent
# variation while staying 7 orders of magnitude below any modelling error (a wrong gain
# or sign changes these responses by O(0.1)).
LINEAR_ATOL = 1e-8


def initial_state(model, system):
    """Each primitive's ``initial_state()``, placed by label in `system`'s state order.

    python-control names a nested state ``<block>_<state>`` at each level, so a
    primitive at ``path`` with state label ``s`` becomes ``"_".join(path + (s,))``.
    """
    values = {}
    for path, block in model.leaves():
        for label, value in zip(block.labels("states"), block.initial_state()):
            values["_".join(path + (label,))] = value
    assert sorted(values) == sorted(system.state_labels)
    return np.array([values[label] for label in system.state_labels])


def simulate(model, timepts):
    """Outputs of the nested system from the blocks' initial states, no input."""
    system = build_system(model)
    response = ct.input_output_response(system, timepts, 0,
                                        initial_state=initial_state(model, system),
                                        solve_ivp_kwargs=IVP)
    return np.atleast_2d(response.outputs)[0]


# -- DC motor -------------------------------------------------------------------------
# The classic textbook motor (University of Michigan CTMS "DC motor speed"), written here
# and not read from the YAML: J w' = K i - b w, L i' = V - R i - K w.
J, B_FRICTION, K_MOTOR, R, L = 0.01, 0.1, 0.01, 1.0, 0.5
KP_MOTOR, KI_MOTOR, V_MAX = 100.0, 200.0, 24.0


def test_dc_motor_values_are_the_textbook_ones():
    # The references below use the constants of this file; make sure the diagram does.
    params = load_model(EXAMPLES / "dc_motor.yaml").params
    assert {k: params[k] for k in ("J", "b", "K", "R", "L", "kp", "ki", "v_max")} == {
        "J": J, "b": B_FRICTION, "K": K_MOTOR, "R": R, "L": L, "kp": KP_MOTOR,
        "ki": KI_MOTOR, "v_max": V_MAX}


def test_dc_motor_unsaturated_equals_closed_loop_transfer_function():
    model = load_model(EXAMPLES / "dc_motor.yaml", {"v_max": "1e6"})
    timepts = np.linspace(0.0, 3.0, 301)
    speed = simulate(model, timepts)
    # Speed / voltage from the two equations: K / ((J s + b)(L s + R) + K^2).
    G = ct.tf([K_MOTOR], [J * L, J * R + B_FRICTION * L, B_FRICTION * R + K_MOTOR ** 2])
    C = ct.tf([KP_MOTOR, KI_MOTOR], [1.0, 0.0])            # kp + ki / s
    reference = ct.step_response(ct.feedback(C * G, 1), timepts).outputs
    # Sanity of the reference itself: PI control removes the steady-state error.
    assert reference[-1] == pytest.approx(1.0, abs=1e-3)   # integral action, 3 s >> 1/ki
    np.testing.assert_allclose(speed, reference, rtol=0, atol=LINEAR_ATOL)


def _saturated_motor_reference(timepts):
    """Speed of the PI + 24 V saturation + motor loop, integrated piece by piece.

    States: z = integral of the error, w, i. The amplifier's output
    V = clip(kp e + ki z, -V_MAX, V_MAX) has a kink where the command crosses a limit;
    each piece is integrated with V in one fixed regime (smooth right-hand side) up to
    the event where the command reaches the limit, and restarted there. So the reference
    does not step across the kink and keeps DOP853's ~1e-10 accuracy.
    """
    def command(x):
        return KP_MOTOR * (1.0 - x[1]) + KI_MOTOR * x[0]

    def rhs(t, x, regime):
        z, w, i = x
        error = 1.0 - w
        voltage = regime * V_MAX if regime else KP_MOTOR * error + KI_MOTOR * z
        return [error, (K_MOTOR * i - B_FRICTION * w) / J,
                (voltage - R * i - K_MOTOR * w) / L]

    t0, x = 0.0, np.zeros(3)
    c = command(x)
    regime = 1 if c >= V_MAX else (-1 if c <= -V_MAX else 0)
    times, speeds, switches = [], [], []
    while True:
        if regime:
            def event(t, x, regime):
                return command(x) - regime * V_MAX
            event.direction = -regime          # leaving the limit
        else:
            def event(t, x, regime):
                return abs(command(x)) - V_MAX
            event.direction = 1                # reaching a limit
        event.terminal = True
        inside = timepts[timepts >= t0]
        result = solve_ivp(rhs, (t0, timepts[-1]), x, t_eval=inside, events=event,
                           args=(regime,), **IVP)
        times.append(result.t)
        speeds.append(result.y[1])
        if result.status != 1:
            break
        t0, x = result.t_events[0][0], result.y_events[0][0]
        switches.append(t0)
        regime = 0 if regime else (1 if command(x) > 0 else -1)
    t = np.concatenate(times)
    t, first = np.unique(t, return_index=True)
    return t, np.concatenate(speeds)[first], switches


def test_dc_motor_saturated_equals_hand_written_ode():
    model = load_model(EXAMPLES / "dc_motor.yaml")
    timepts = np.linspace(0.0, 3.0, 301)
    speed = simulate(model, timepts)
    t, reference, switches = _saturated_motor_reference(timepts)
    np.testing.assert_array_equal(t, timepts)
    # The test means something only if the limit acts: kp * 1 = 100 V > 24 V at t = 0,
    # and the loop leaves the limit once (the integral then takes over).
    assert len(switches) >= 1 and 0.05 < switches[0] < 2.5
    linear = load_model(EXAMPLES / "dc_motor.yaml", {"v_max": "1e6"})
    assert np.max(np.abs(simulate(linear, timepts) - reference)) > 0.1
    # Bound. The reference does not cross the kink (see above): error ~1e-10. The
    # python-control run steps across it blindly: there V' jumps, so i'' jumps and a
    # step h over the kink has a local error ~|jump| h^2 instead of ~h^9. DOP853's error
    # estimate sees this O(h^2) defect too, so the step controller shrinks h until the
    # estimate meets atol + rtol |x| ~ 1e-10: the crossing costs O(1e-10) per kink (a few
    # times that if the estimate underrates the defect). One kink here (a few if the
    # loop re-saturated), then carried by the stable closed loop (overshoot factor < 2):
    # total ~1e-9 (observed ~7e-10). 1e-7 allows a factor 100 on that and is still
    # 6 orders below the 0.1 difference the limit makes.
    np.testing.assert_allclose(speed, reference, rtol=0, atol=1e-7)


# -- mass-spring-damper ----------------------------------------------------------------
def test_mass_spring_damper_without_noise_equals_closed_loop_transfer_function():
    model = load_model(EXAMPLES / "mass_spring_damper.yaml", {"noise": "0"})
    timepts = np.linspace(0.0, 2.0, 401)
    position = simulate(model, timepts)
    m, c, k = 1.0, 10.0, 20.0                       # m x'' + c x' + k x = F
    kp, ki, kd, tf = 350.0, 300.0, 50.0, 0.01
    assert [model.params[n] for n in ("m", "c", "k", "kp", "ki", "kd", "tf")] == \
        [m, c, k, kp, ki, kd, tf]
    # PID with filtered derivative, C(s) = kp + ki/s + kd s/(tf s + 1), on the error.
    C = ct.tf([kp], [1.0]) + ct.tf([ki], [1.0, 0.0]) + ct.tf([kd, 0.0], [tf, 1.0])
    P = ct.tf([1.0], [m, c, k])
    reference = ct.step_response(ct.feedback(C * P, 1), timepts).outputs
    np.testing.assert_allclose(position, reference, rtol=0, atol=LINEAR_ATOL)


def test_mass_spring_damper_sensor_noise_is_wired_in():
    # The noise-free comparison above would also pass if the noise block were left
    # out; show that its held sample reaches the plant. A sample n adds n to the
    # measurement, so the error changes by -n and the PID's output (kp u + ki integral
    # + kd (u - filter) / tf) by -(kp + kd / tf) n; the plant's first canonical state
    # has derivative F / m + (terms in x), so it changes by that over m = 1 kg.
    model = load_model(EXAMPLES / "mass_spring_damper.yaml")
    system = build_system(model)
    index = system.state_labels.index("sensor_noise_value")
    quiet = initial_state(model, system)
    quiet[index] = 0.0
    noisy = quiet.copy()
    noisy[index] = 1e-3
    change = system.dynamics(0.0, noisy, np.zeros(0)) - system.dynamics(0.0, quiet, np.zeros(0))
    plant = system.state_labels.index("plant_x[0]")
    # linear in the sample: exact up to round-off of ~1e-16 * |F| / n ~ 1e-11 relative
    assert change[plant] == pytest.approx(-(350.0 + 50.0 / 0.01) * 1e-3, rel=1e-9)


# -- parallel paths -----------------------------------------------------------------
def test_parallel_paths_equals_parallel_of_series():
    model = load_model(EXAMPLES / "parallel_paths.yaml")
    timepts = np.linspace(0.0, 5.0, 501)
    y = simulate(model, timepts)
    wn, zeta = 3.0, 0.2
    G1 = ct.tf([2.0], [1.0, 2.0])
    G2 = ct.tf([wn ** 2], [1.0, 2 * zeta * wn, wn ** 2])   # x1' = x2, x2' = wn^2 (u - x1) - 2 zeta wn x2
    G3 = ct.tf([1.0, 1.0], [1.0, 2.0, 5.0])
    reference = ct.step_response(ct.parallel(ct.series(G1, G2), G3), timepts).outputs
    np.testing.assert_allclose(y, reference, rtol=0, atol=LINEAR_ATOL)


# -- names ------------------------------------------------------------------------------
@pytest.mark.parametrize("path, inputs, outputs", [
    (EXAMPLES / "dc_motor.yaml", [], ["speed"]),
    (EXAMPLES / "mass_spring_damper.yaml", [], ["position"]),
    (EXAMPLES / "parallel_paths.yaml", [], ["y"]),
    (DIAGRAMS / "joint_speed_loop.yaml", ["theta_dot_cmd[0]", "theta_dot_cmd[1]"],
     ["theta_dot[0]", "theta_dot[1]", "tau[0]", "tau[1]"]),
    (DIAGRAMS / "engagement.yaml", [], []),
])
def test_nested_system_uses_the_diagrams_names(path, inputs, outputs):
    model = load_model(path)
    system = build_system(model)
    assert system.name == model.name
    assert system.input_labels == inputs
    assert system.output_labels == outputs
    # the subsystems are the diagram's blocks, by name
    assert [s.name for s in system.syslist] == list(model.nodes)
    # states: <block>_<state> at each level of nesting, every primitive's states once
    expected = ["_".join(path + (label,)) for path, block in model.leaves()
                for label in block.labels("states")]
    assert sorted(system.state_labels) == sorted(expected)
    assert len(system.state_labels) == len(expected)


# -- nested and flat shapes of the same model -----------------------------------------
def _flat_output_labels(model, flat_system):
    """Labels, in the flat system, of the nested system's outputs (traced to the
    primitive outputs behind the diagram's ``outputs:``)."""
    labels = []
    for name, exposed in model.outputs.items():
        signal = model.signal((exposed.node,), exposed.node_port, exposed.start,
                              exposed.stop)
        leaf = model.find(tuple(signal.leaf.split(".")))
        size = leaf.outputs[signal.port].size
        for k in range(signal.start, signal.stop):
            labels.append(signal.leaf.replace(".", "/") + "/"
                          + (signal.port if size == 1 else f"{signal.port}[{k}]"))
    assert all(label in flat_system.output_labels for label in labels)
    return labels


# python-control cannot evaluate a diagram whose algebraic loops are solved by
# beltsync (tests/sim/test_algebraic_loops.py checks that one against its closed form)
PYTHON_CONTROL_DIAGRAMS = [p for p in ALL_DIAGRAMS if p.stem != "algebraic_loop"]


@pytest.mark.parametrize("path", PYTHON_CONTROL_DIAGRAMS, ids=lambda p: p.stem)
def test_flat_and_nested_systems_agree(path):
    model = load_model(path)
    nested, flat = build_system(model), build_flat_system(model)
    assert flat.input_labels == nested.input_labels
    # same states under two namings: nested "a_b_x", flat "a/b_x"
    nested_label = {}
    for leaf_path, block in model.leaves():
        for label in block.labels("states"):
            nested_label["/".join(leaf_path) + "_" + label] = "_".join(leaf_path + (label,))
    assert sorted(nested_label) == sorted(flat.state_labels)
    order = [nested.state_labels.index(nested_label[label]) for label in flat.state_labels]
    output_rows = [flat.output_labels.index(label)
                   for label in _flat_output_labels(model, flat)]
    rng = np.random.default_rng(20240611)
    for _ in range(5):
        # near the start state (the paper's kinematics stay regular there), random t
        x = initial_state(model, nested) + 0.05 * rng.standard_normal(nested.nstates)
        u = rng.standard_normal(nested.ninputs)
        t = float(rng.uniform(0.0, 1.0))
        dx_nested = nested.dynamics(t, x, u)
        dx_flat = flat.dynamics(t, x[order], u)
        y_nested = nested.output(t, x, u)
        y_flat = flat.output(t, x[order], u)[output_rows]
        assert np.all(np.isfinite(dx_nested))
        # The same kernels on the same numbers; only the interconnection's bookkeeping
        # differs (linear loops are combined by matrix algebra), so the results agree
        # to round-off: 1e-12 relative to the size of the derivatives.
        scale = max(1.0, np.max(np.abs(dx_nested)))
        np.testing.assert_allclose(dx_flat, dx_nested[order], rtol=1e-12, atol=1e-12 * scale)
        np.testing.assert_allclose(y_flat, y_nested, rtol=1e-12, atol=1e-12 * max(
            1.0, np.max(np.abs(y_nested), initial=0.0)))


# -- the paper's diagrams ------------------------------------------------------------
@pytest.mark.parametrize("name", ["engagement", "joint_speed_loop"])
def test_paper_diagrams_load_flatten_and_build(name):
    model = load_model(DIAGRAMS / f"{name}.yaml")
    flat = flatten(model)
    n_states = sum(leaf.block.n_states for leaf in flat.leaves)
    assert n_states > 0
    nested = build_system(model)
    flat_system = build_flat_system(model, flat=flat)
    assert nested.nstates == flat_system.nstates == n_states
    # every primitive output is an output of the flat system
    assert flat_system.noutputs == sum(leaf.block.n_outputs for leaf in flat.leaves)


def test_joint_speed_loop_linearization_has_the_design_poles():
    model = load_model(DIAGRAMS / "joint_speed_loop.yaml")
    system = build_system(model)
    x0 = initial_state(model, system)                  # start posture, at rest
    linear = ct.linearize(system, x0, np.zeros(system.ninputs))
    poles = np.linalg.eigvals(linear.A)
    # Eq. 18: e'' + D e' + W e = 0 per joint at rest (M_dot = 0), D = 2 zeta_c omega_c,
    # W = omega_c^2, with Table 1's omega_c = 2 pi 10 rad/s and zeta_c = 0.707.
    omega_c, zeta_c = 2 * np.pi * 10, 0.707
    design = omega_c * (-zeta_c + 1j * np.sqrt(1 - zeta_c ** 2))
    # linearize takes forward differences with eps = 1e-6: each entry of A is off by
    # ~eps |d2f/dx2| / 2 relative to entries of size omega_c^2 ~ 4e3, i.e. ~1e-9
    # relative; the design poles are simple per joint (the linearized error dynamics are
    # decoupled), so they move by the same relative amount. 0.1 % is far looser than that
    # and still tells zeta_c = 0.707 from 0.7 (1 %) or a 1 % error in omega_c.
    for target in (design, design.conjugate()):
        close = np.abs(poles - target) <= 1e-3 * abs(design)
        assert np.count_nonzero(close) == 2, (target, poles)
    # The rest: the joint angles (integrators of theta_dot, nothing pulls them back:
    # poles at 0, to ~eps) and the command filter at -1/tau_f = -1/3 ms = -333.3 1/s (the filter
    # is driven by the command only).
    others = poles[np.abs(poles - design) > 1e-3 * abs(design)]
    others = others[np.abs(others - design.conjugate()) > 1e-3 * abs(design)]
    assert np.sort(others.real) == pytest.approx([-1 / 3e-3, -1 / 3e-3, 0.0, 0.0], abs=1e-3)
