"""The compile cache heals (issue 25, items 4 and 9): a damaged numba cache entry is
discarded, compiled again and said in one line, by two processes at once as well; a
BELTSYNC_CACHE that is a file is one line naming the variable."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from cli_run import run_cli

import beltsync
from beltsync.diagram.resolve import load_model
from beltsync.sim.cache import generated_source, is_compiled
from beltsync.sim.layout import make_layout

#: A structure of its own (a gain feeding a lag feeding an integrator): no other test
#: compiles it
DIAGRAM = """diagram: heal_me
blocks:
  k: {type: gain, K: -0.5}
  lag: {type: transfer_function, num: [1], den: [0.2, 1]}
  x: {type: integrator, initial: 1}
wires: [x.y -> k.u, k.y -> lag.u, lag.y -> x.u]
solver: {method: ode2, step: 0.05, stop_time: 0.5}
log: [x.y]
"""


def test_a_cache_that_is_a_file_names_the_variable(tmp_path, monkeypatch):
    """issue 25, item 9: '[Errno 17] File exists', naming nothing."""
    afile = tmp_path / "cache"
    afile.write_text("not a folder")
    monkeypatch.setenv("BELTSYNC_CACHE", str(afile))
    monkeypatch.setattr("beltsync.sim.compiled.MODULES", {})
    path = tmp_path / "d.yaml"
    path.write_text(DIAGRAM)
    status, out, err = run_cli("simulate", path, "--engine", "compiled")
    assert status == 2 and out == ""
    assert err == (f"beltsync: BELTSYNC_CACHE={afile}: is a file, not a folder (the "
                   "compile cache is a folder; point BELTSYNC_CACHE at one)\n")
    with pytest.raises(beltsync.DiagramError, match="BELTSYNC_CACHE="):
        beltsync.load(path).simulate(engine="compiled")


def _damage(cache, path) -> int:
    """Write the generated module of `path` into `cache` and a damaged numba index for
    every cached function of it, as a compile killed half-way or a full disk leaves
    (numba names an entry by module, function and line: the module is imported here,
    nothing compiled); returns how many."""
    from beltsync.sim.compiled import import_source
    from beltsync.sim.cache import source_digest
    model = load_model(path)
    layout = make_layout(model, model.solver.step)
    source = generated_source(model, layout)
    digest = source_digest(source)
    cache.mkdir()
    module = import_source(cache / f"bs_{digest}.py", source, f"heal_test_{digest}")
    damaged = 0
    for function in vars(module).values():
        files = getattr(getattr(function, "_cache", None), "_cache_file", None)
        if files is not None:
            os.makedirs(files._cache_path, exist_ok=True)
            with open(files._index_path, "wb") as stream:
                stream.write(b"\x80\x05truncated")          # a pickle cut short
            damaged += 1
    del sys.modules[f"heal_test_{digest}"]
    return damaged, model, layout


def test_a_damaged_cache_heals_in_two_processes_at_once(tmp_path, monkeypatch):
    """issue 25, item 4: exit 70 UnpicklingError on every run until the cache was
    deleted by hand. Two processes meet the damage at once: each discards, compiles,
    writes (numba renames each entry into place), and both runs give the numbers of
    the loop; a third process then loads the healed cache without a notice."""
    path = tmp_path / "d.yaml"
    path.write_text(DIAGRAM)
    cache = tmp_path / "cache"
    damaged, model, layout = _damage(cache, path)
    assert damaged >= 3
    env = {**os.environ, "BELTSYNC_CACHE": str(cache), "MPLBACKEND": "Agg"}
    command = [str(Path(sys.executable).with_name("beltsync")), "simulate", str(path),
               "--engine", "compiled", "--json"]
    runs = [subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=env) for _ in range(2)]
    outcomes = [(run.wait(timeout=600), *run.communicate()) for run in runs]
    for status, out, err in outcomes:
        assert status == 0, err
        lines = err.splitlines()
        heal = [line for line in lines if "could not be read" in line]
        assert len(heal) <= 1 and all(line.startswith("beltsync: the compile cache of "
                                                      "this diagram structure") for line in heal)
    assert any("could not be read" in err for _, _, err in outcomes)
    assert outcomes[0][1] == outcomes[1][1]
    third = subprocess.run(command, capture_output=True, text=True, env=env, timeout=600)
    assert third.returncode == 0 and third.stderr == "" and third.stdout == outcomes[0][1]
    monkeypatch.setenv("BELTSYNC_CACHE", str(cache))
    assert is_compiled(model, layout)
    # and the run is the loop's: x' = lag, 0.2 lag' = -0.5 x - lag, from x = 1 (the
    # python engine, uncompiled, is the independent reference; ode2 both)
    import json
    ran = json.loads(third.stdout)["metrics"]["x.y"]["final"]
    reference = beltsync.load(path).simulate(engine="python")["x.y"][-1]
    assert ran == pytest.approx(reference, rel=0, abs=1e-12)   # same arithmetic, order
