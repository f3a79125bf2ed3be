"""The package's own ``cache=True`` kernels heal as the generated ones do: a stale
cache entry (pickled with a class since moved: an AttributeError when numba loads it)
is discarded, said in one line, compiled again, and gives the same numbers."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

numba = pytest.importorskip("numba")

from beltsync.sim import batch_threads  # noqa: E402


def _items(typed) -> list:
    return [(float(a), np.asarray(b).tolist()) for a, b in typed]


def test_a_stale_entry_of_an_own_kernel_is_compiled_again(tmp_path, monkeypatch):
    # the typed-list helpers of batch_threads are compiled inside a function (a
    # numba cache of their own under numba's CACHE_DIR, here a folder of this test:
    # the package's __pycache__ is shared with other processes)
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(batch_threads, "_LIST", {})
    params = [(1.5, np.arange(3.0)), (-2.25, np.array([0.1, 0.2, 0.3]))]
    first = _items(batch_threads.typed_params(params))
    assert first == [(1.5, [0.0, 1.0, 2.0]), (-2.25, [0.1, 0.2, 0.3])]

    # every entry's data becomes a pickle of a class that is no longer where it was
    class Moved:
        pass
    Moved.__module__, Moved.__qualname__ = batch_threads.__name__, "Moved"
    monkeypatch.setattr(batch_threads, "Moved", Moved, raising=False)
    stale = pickle.dumps(Moved())
    monkeypatch.delattr(batch_threads, "Moved")
    entries = 0
    for name in ("start", "append"):
        files = batch_threads._LIST[name].dispatcher._cache._cache_file
        for data_name in files._load_index().values():
            Path(files._data_path(data_name)).write_bytes(stale)
            entries += 1
    assert entries == 2
    with pytest.raises(AttributeError):           # what numba's load met unhealed
        pickle.loads(stale)

    # a new process's dispatchers (here: made again) meet the stale entries
    monkeypatch.setattr(batch_threads, "_LIST", {})
    monkeypatch.delitem(batch_threads.__dict__, "_beltsync_healed", raising=False)
    with pytest.warns(RuntimeWarning, match=r"the compile cache of beltsync's own "
                      r"compiled kernels in .* could not be read \(AttributeError in "
                      r"start\): its entries are discarded and compiled again"):
        again = _items(batch_threads.typed_params(params))
    assert again == first
    # the entries written by that compile load without a notice
    monkeypatch.setattr(batch_threads, "_LIST", {})
    monkeypatch.delitem(batch_threads.__dict__, "_beltsync_healed", raising=False)
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _items(batch_threads.typed_params(params)) == first


def test_every_own_cached_kernel_heals():
    """Each numba dispatcher with a disk cache in the package's modules of kernels is
    wrapped (a load that raises is a miss), not only the generated modules'."""
    from beltsync.bench import fused_examples, fused_support
    from beltsync_assembly_line.bench import fused_engagement
    wrapped = 0
    for module in (fused_engagement, fused_examples, fused_support):
        for function in vars(module).values():
            cache = getattr(function, "_cache", None)
            if getattr(cache, "_cache_file", None) is not None:
                assert getattr(cache, "_beltsync_healing", False), function
                wrapped += 1
    assert wrapped >= 10
