"""beltsync.load, Model and Result: sources, signals by label or path, python-control
objects, files, and errors as the command line's one line."""

import json

import control as ct
import numpy as np
import pytest

import beltsync
from beltsync.resources import data_folder

from api_helpers import ROOT, cli

LAG_YAML = """\
diagram: lag_loop
parameters: {k: 2, tau: 0.5}
blocks:
  ref: {type: step, step_time: 0, final: 1}
  err: {type: sum, signs: "+-"}
  ctrl: {type: gain, K: k}
  plant: {type: integrator}
  fb: {type: gain, K: 1/tau}
wires:
  - ref.y -> err.u1
  - fb.y -> err.u2
  - err.y -> ctrl.u
  - ctrl.y -> plant.u
  - plant.y -> fb.u
solver: {method: ode5, step: 1.0e-3, stop_time: 2}
log: {y: plant.y, err.y: err.y}
"""


def test_a_python_diagram_simulates_to_the_hand_solution(lag_diagram):
    result = lag_diagram.load().simulate(engine="python")
    t = result.time
    expected = 0.5 * (1 - np.exp(-4 * t))
    assert result["y"].shape == (t.size, 1)
    # ODE5 at h = 1e-3 on exp(-4 t): global error ~ (4h)^5 ~ 1e-12; 1e-9 leaves margin
    np.testing.assert_allclose(result["y"][:, 0], expected, atol=1e-9)
    assert result.stop_reason == "stop_time" and result.stop_time == pytest.approx(2.0)


def test_a_signal_by_label_or_by_block_path(lag_diagram):
    result = lag_diagram.load().simulate(engine="python")
    assert np.array_equal(result["plant.y"], result["y"])
    assert "plant.y" in result and "nothing.y" not in result
    with pytest.raises(KeyError, match="no logged signal 'nothing.y'"):
        result["nothing.y"]


def test_the_built_diagram_is_the_hand_written_file(lag_diagram, tmp_path):
    """Round trip: to_yaml, a saved file and the same diagram written by hand give the
    same connections, parameters and run."""
    by_hand = tmp_path / "lag_loop.yaml"
    by_hand.write_text(LAG_YAML)
    (tmp_path / "saved").mkdir()
    saved = lag_diagram.save(tmp_path / "saved" / "lag_loop.yaml")
    models = [beltsync.load(lag_diagram.to_yaml()), beltsync.load(saved),
              beltsync.load(by_hand), beltsync.load(lag_diagram.to_dict())]
    tables = {m.connections().split("\n", 1)[1].replace(" (line", "\0").split("\0")[0]
              for m in models}
    assert len(tables) == 1
    assert all(m.parameters == {"k": 2.0, "tau": 0.5} for m in models)
    runs = [m.simulate(engine="python")["y"] for m in models]
    assert all(np.array_equal(runs[0], r) for r in runs[1:])


def test_load_from_text_names_the_string_in_errors():
    with pytest.raises(beltsync.DiagramError) as caught:
        beltsync.load(LAG_YAML.replace("type: integrator", "type: integrater"))
    assert str(caught.value).startswith("<string>:7: blocks.plant.type: unknown block type")
    with pytest.raises(beltsync.DiagramError, match=r"^<dict>"):
        beltsync.load({"diagram": "x", "blocks": {"a": {"type": "nope"}}})


def test_a_packaged_diagram_by_name_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    model = beltsync.load("engagement")
    assert model.file == str(data_folder("diagrams") / "engagement.yaml")
    assert beltsync.load("dc_motor").file.endswith("examples/dc_motor.yaml")
    status, out, err = cli("check", "engagement")
    assert status == 0 and out.startswith("diagram engagement"), err


def test_every_user_error_is_a_diagram_error_with_the_cli_line(tmp_path):
    """A bad override (a ParameterError below) and an unknown name: the API's message is
    the line the command line prints after 'beltsync: '."""
    cases = [(("joint_speed_loop",), {"set": {"arm.a1": -1}},
              ["check", "joint_speed_loop", "--set", "arm.a1=-1"]),
             (("no_such_diagram",), {}, ["check", "no_such_diagram"])]
    for args, kwargs, argv in cases:
        with pytest.raises(beltsync.DiagramError) as caught:
            beltsync.load(*args, **kwargs)
        assert isinstance(caught.value, ValueError)
        status, out, err = cli(*argv)
        assert status == 2 and out == ""
        assert err == f"beltsync: {caught.value}\n"


@pytest.mark.parametrize("kind", ["file", "missing"])
def test_library_must_name_existing_folders(tmp_path, kind):
    bad = tmp_path / "blocks.yaml" if kind == "file" else tmp_path / "nowhere"
    if kind == "file":
        bad.write_text("block: x\n")
    with pytest.raises(beltsync.DiagramError, match="--library"):
        beltsync.load("dc_motor", library=[bad])
    status, out, err = cli("check", "dc_motor", "--library", bad)
    assert status == 2 and err.count("\n") == 1 and "--library" in err
    assert ("a file" in err) == (kind == "file") and ("no such folder" in err) == (
        kind == "missing")


def _gain_block(folder, gain):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "scale.yaml").write_text(
        f"block: scale\nblocks:\n  g: {{type: gain, K: {gain}}}\n"
        "inputs:\n  u: [g.u]\noutputs:\n  y: g.y\n")


def test_library_path_order(tmp_path, monkeypatch):
    """The file's folder, then --library, then BELTSYNC_LIBRARY: each found first when
    the earlier ones lack the block (the gain tells which was used)."""
    diagram = tmp_path / "here" / "d.yaml"
    diagram.parent.mkdir()
    diagram.write_text("diagram: d\nblocks:\n  one: {type: constant, value: 1}\n"
                       "  s: {type: scale}\nwires: [one.y -> s.u]\n"
                       "solver: {method: ode1, step: 0.1, stop_time: 0.1}\nlog: [s.y]\n")
    _gain_block(tmp_path / "env", 3)
    _gain_block(tmp_path / "option", 2)
    monkeypatch.setenv("BELTSYNC_LIBRARY", str(tmp_path / "env"))

    def gain(**kwargs):
        return beltsync.load(diagram, **kwargs).simulate(engine="python")["s.y"][0, 0]
    assert gain() == 3
    assert gain(library=[tmp_path / "option"]) == 2
    _gain_block(diagram.parent, 5)
    assert gain(library=[tmp_path / "option"]) == 5


def test_result_as_python_control_response(lag_diagram):
    result = lag_diagram.load().simulate(engine="python")
    response = result.to_response()
    assert isinstance(response, ct.TimeResponseData)
    assert response.output_labels == ["y", "err.y"]
    assert response.outputs.shape == (2, result.time.size)
    # err = 1 - y / tau (the loop's sum block), by hand from the wiring
    np.testing.assert_allclose(response.outputs[1], 1 - response.outputs[0] / 0.5,
                               atol=1e-12)


def test_plot_draws_each_signal(lag_diagram):
    import matplotlib.pyplot as plt
    result = lag_diagram.load().simulate(engine="python")
    axes = result.plot()
    assert len(axes) == 2
    np.testing.assert_array_equal(axes[0].lines[0].get_ydata(), result["y"][:, 0])
    plt.close("all")


def test_save_writes_what_simulate_out_writes(lag_diagram, tmp_path):
    model = beltsync.load(lag_diagram.to_yaml())
    result = model.simulate(engine="python")
    files = result.save(tmp_path / "out")
    assert sorted(f.name for f in files) == ["err_y.png", "lag_loop.csv", "lag_loop.json",
                                             "lag_loop.npz", "y.png"]
    data = json.loads((tmp_path / "out" / "lag_loop.json").read_text())
    assert data["stop_reason"] == "stop_time"
    assert np.allclose(np.asarray(data["signals"]["y"]), result["y"][:, 0])


def test_labels_that_share_a_file_name_are_refused_before_writing(tmp_path):
    text = LAG_YAML.replace("log: {y: plant.y, err.y: err.y}",
                            "log: {a.b: plant.y, a_b: err.y}")
    result = beltsync.load(text).simulate(engine="python")
    with pytest.raises(beltsync.DiagramError, match="'a.b' and 'a_b' would both"):
        result.save(tmp_path / "out")
    assert not (tmp_path / "out").exists()          # nothing half-written
    path = tmp_path / "clash.yaml"
    path.write_text(text)
    status, out, err = cli("simulate", path, "--engine", "python", "--out", tmp_path / "o")
    assert status == 2 and err.count("\n") == 1 and "a_b" in err
    assert not (tmp_path / "o").exists()


def test_seed_reloads_the_diagram():
    """The engagement's sensor noise depends on the seed: two seeds, two runs; the same
    seed twice, the same run."""
    model = beltsync.load("engagement")
    runs = [model.simulate(engine="python", stop_time=0.01, seed=s)["theta"]
            for s in (1, 2, 1)]
    assert not np.array_equal(runs[0], runs[1]) and np.array_equal(runs[0], runs[2])
    with pytest.raises(beltsync.DiagramError, match="seed -1"):
        model.simulate(seed=-1)


def test_linearize_names_and_poles():
    """u -> 1/(0.5 s + 1) -> y: one pole at -2 rad/s, DC gain 1 (by hand)."""
    d = beltsync.Diagram("tf")
    d.add("plant", "transfer_function", num=[1], den=[0.5, 1])
    d.input("u", "plant.u").output("y", "plant.y").solver(stop_time=1)
    model = d.load()
    system = model.system()
    assert isinstance(system, ct.InterconnectedSystem)
    assert system.input_labels == ["u"] and system.output_labels == ["y"]
    linear = model.linearize()
    assert isinstance(linear, ct.StateSpace)
    assert linear.input_labels == ["u"] and linear.output_labels == ["y"]
    np.testing.assert_allclose(linear.poles(), [-2.0], atol=1e-9)   # exact: 1/0.5
    assert ct.dcgain(linear) == pytest.approx(1.0, abs=1e-9)      # as the pole: 1e-9
    point = model.operating_point()
    assert point["states"] == [0.0] and point["residual"] == 0.0


def test_step_is_the_step_command(tmp_path):
    """beltsync step --json is Model.step's summary (the CLI adds only the files)."""
    model = beltsync.load("joint_speed_loop", set={"controller.feedforward": False})
    analysis = model.step(nonlinear=False)
    status, out, err = cli("step", "joint_speed_loop", "--set",
                           "controller.feedforward=false", "--no-overlay", "--json")
    assert status == 0, err
    printed = json.loads(out)
    assert printed.pop("files") == []
    assert printed == json.loads(json.dumps(analysis.summary()))
    assert printed["settings"][0]["feedforward"] is False      # the --set took
    assert analysis.inputs == ["theta_dot_cmd[0]", "theta_dot_cmd[1]"]
    files = analysis.save(tmp_path)
    assert {f.name for f in files} >= {"joint_speed_loop_figure7_step.png",
                                       "joint_speed_loop_step.json"}


def test_block_types_lists_the_primitives():
    names = [d["name"] for d in beltsync.block_types()]
    assert {"two_link_arm", "gain", "transfer_function", "integrator"} <= set(names)
    status, out, _ = cli("blocks", "--json")
    assert [d["name"] for d in json.loads(out)] == names


def test_the_cli_names_no_paper_block():
    import re
    for path in sorted((ROOT / "src" / "beltsync" / "cli").glob("*.py")):
        text = path.read_text()
        assert not re.search(r"controller|\bbelt\b|_belt|computed_torque_pi", text), path


@pytest.mark.parametrize("options, bands", [({"bands": 1}, {}), ({"bands": 2}, {"": 2}),
                                            ({"max_aspect": 1.0}, {"": 3}),
                                            ({"page": "a4"}, {"": 3})])
def test_draw_passes_the_band_options_to_the_layout(options, bands):
    """Model.draw's page, max_aspect and bands reach the layout: the figure is the size
    of layout_data's drawing with the same options (1 pt of layout = 1 pt of figure),
    and the expanded engagement is cut into the bands asked for (its natural drawing is
    1177 x 495 pt: 3 bands bring it under 1:1 and onto a portrait A4 page)."""
    import matplotlib.pyplot as plt
    from beltsync.diagram.draw import layout_data
    model = beltsync.load("engagement")
    data = layout_data(model.resolved, True, **options)
    assert data["bands"] == bands
    fig = model.draw(expand=True, **options)
    # figure size in inches x 72 pt; 1e-6 pt: float round-off of the inch conversion
    np.testing.assert_allclose(fig.get_size_inches() * 72, [data["width"], data["height"]],
                               atol=1e-6)
    plt.close(fig)


def test_draw_refuses_bad_band_options(tmp_path):
    model = beltsync.load("engagement")
    for options in ({"bands": 0}, {"max_aspect": -1.0}, {"page": "a9"}):
        with pytest.raises(ValueError):
            model.draw(tmp_path / "x.png", **options)
    assert list(tmp_path.iterdir()) == []            # nothing half-written
