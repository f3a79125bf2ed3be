"""What the fast path needs from numba beyond ``njit``.

- :func:`kernel`: a block function compiled (lazily, ``error_model="numpy"``), after
  :func:`prepare` has registered the module-level helpers it calls;
- ``unowned``: views of arrays, strings and tuples of them that numba does not
  reference-count (see the comment at its definition);
- ``local_vector``: a float vector of a size fixed at compile time in the calling
  function's stack frame (see the comment at its definition);
- :class:`FastCall` and :func:`type_key`: calling a compiled function from Python
  without numba's per-call typing of the arguments.

numba is imported when this module is: only the compiled path imports it.
"""

from __future__ import annotations

import importlib
import inspect

import numpy as np

__all__ = ["heal_cache", "heal_function", "set_cache_notice", "kernel", "kernel_of", "kernel_function", "prepare", "register_helpers", "unowned", "local_vector",
           "FastCall", "type_key", "OWN_KERNELS"]

#: What the notice of a healed entry of the package's own ``cache=True`` kernels calls
#: their cache (:func:`heal_cache`'s `what`).
OWN_KERNELS = "beltsync's own compiled kernels"

_REGISTERED: set = set()
_REGISTERED_FUNCTIONS: dict = {}
_KERNELS: dict = {}


def register_helpers(module) -> None:
    """Make the module-level functions of `module` callable from compiled kernels.

    A module may define ``numba_overloads()``, which registers numba's own
    implementations of some of its functions and returns their names; the others are
    compiled as they are (``register_jitable``).
    """
    from numba.extending import register_jitable
    if module.__name__ in _REGISTERED:
        return
    _REGISTERED.add(module.__name__)
    overloads = getattr(module, "numba_overloads", None)
    skip = {"numba_overloads"} | (set(overloads()) if callable(overloads) else set())
    for name, obj in vars(module).items():
        if inspect.isfunction(obj) and obj.__module__ == module.__name__ and name not in skip:
            register_jitable(forceinline=True)(obj)


def prepare(kinds) -> None:
    """Register the helpers of each block type's module, and of the modules it takes
    functions from (:func:`beltsync.sim.codegen.kernel_modules`, the same modules the
    compiled cache's fingerprint covers), and the callables a type holds in its
    ``functions`` (python_function's), before its kernels are compiled."""
    from beltsync.sim.codegen import kernel_modules
    for name in sorted(kernel_modules(kinds)):
        register_helpers(importlib.import_module(name))
    for kind in kinds:          # functions a type calls that are no module's helpers
        for function in getattr(kind, "functions", {}).values():
            if id(function) not in _REGISTERED_FUNCTIONS:
                from numba.extending import register_jitable
                register_jitable(function)
                _REGISTERED_FUNCTIONS[id(function)] = function      # kept alive


def kernel_of(qualified: str, which: str):
    """The compiled ``which`` function (``output``, ``update``, ``hold``) of the block
    type ``module:Class``; what generated modules call."""
    module_name, _, class_name = qualified.partition(":")
    kind = importlib.import_module(module_name)
    for part in class_name.split("."):
        kind = getattr(kind, part)
    prepare([kind])
    return kernel(kernel_function(kind, which))


def kernel_function(kind, which: str):
    """The function of block type `kind` that the fast path compiles for ``which``
    (``output``, ``update``, ``hold``): its ``<which>_kernel`` if it has one (a form
    for numba of a function whose Python form does more, as python_function's), else
    the function itself."""
    return getattr(kind, f"{which}_kernel", None) or getattr(kind, which)


def kernel(function):
    """The numba dispatcher of a block function, compiled lazily.

    Not cached on its own: numba caches machine code, which LLVM cannot inline into
    the generated module that calls the kernel. Compiled in the same process, kernels
    are inlined there; cached per block type (tried, in generated modules of their own)
    a new diagram structure compiled about 10 s sooner but the engagement's step loop
    ran about 30 % slower. The generated module is cached instead, under a name that
    includes a fingerprint of every source file involved
    (:func:`beltsync.sim.codegen.fingerprint`), so an edited block recompiles.
    ``error_model="numpy"``: a division by zero gives inf or nan (which the run loop
    reports as non-finite) instead of raising, which keeps reference counting out of
    the kernels' hot path.
    """
    import numba
    if function not in _KERNELS:
        _KERNELS[function] = numba.njit(error_model="numpy", forceinline=True)(function)
    return _KERNELS[function]


def _make_unowned():
    """The numba intrinsic ``unowned`` (see the comment below)."""
    from numba.core import cgutils, types
    from numba.extending import intrinsic

    def counted(typ) -> bool:
        if isinstance(typ, (types.Array, types.UnicodeType)):
            return True
        return isinstance(typ, types.BaseTuple) and any(counted(t) for t in typ)

    def strip(context, builder, typ, value):
        """`value` of type `typ` with every meminfo (and parent object) NULL."""
        if isinstance(typ, (types.Array, types.UnicodeType)):
            proxy = cgutils.create_struct_proxy(typ)(context, builder, value=value)
            proxy.meminfo = cgutils.get_null_value(proxy.meminfo.type)
            proxy.parent = cgutils.get_null_value(proxy.parent.type)
            return proxy._getvalue()
        if isinstance(typ, types.BaseTuple) and counted(typ):
            for i, element in enumerate(typ):
                part = strip(context, builder, element, builder.extract_value(value, i))
                value = builder.insert_value(value, part, i)
        return value

    @intrinsic
    def unowned(typingctx, value):
        def codegen(context, builder, signature, args):
            return strip(context, builder, signature.args[0], args[0])
        return value(value), codegen
    return unowned


# unowned(value), in compiled code: `value` (an array, a string, or a tuple of them and
# of numbers, such as the parameter tuples) as a view that numba does not
# reference-count. Every slice of a numba array, and every array or string taken out
# of a tuple and passed on, takes a reference to its memory: an atomic increment, then
# a decrement. The generated functions do that for every block call, and the atomic
# operations cost more than the blocks' arithmetic. A view without an owner
# (``meminfo`` NULL, as ``numba.carray`` makes) skips them. The caller keeps `value`
# itself alive while the view is used and never returns the view to Python.
unowned = _make_unowned()


def _make_local_vector():
    """The numba intrinsic ``local_vector`` (see the comment below)."""
    from numba.core import cgutils, types
    from numba.extending import intrinsic
    from numba.np.arrayobj import make_array, populate_array

    @intrinsic
    def local_vector(typingctx, size):
        if not isinstance(size, types.IntegerLiteral):
            return None
        n = max(int(size.literal_value), 1)
        vector = types.Array(types.float64, 1, "C")

        def codegen(context, builder, signature, args):
            double = context.get_value_type(types.float64)
            storage = cgutils.alloca_once(builder, double, size=n)   # entry block
            cgutils.memset(builder, storage, context.get_constant(types.intp, 8 * n), 0)
            array = make_array(vector)(context, builder)
            itemsize = context.get_constant(types.intp, 8)
            populate_array(array, data=storage,
                           shape=[context.get_constant(types.intp, int(size.literal_value))],
                           strides=[itemsize], itemsize=itemsize, meminfo=None)
            return array._getvalue()
        return vector(size), codegen
    return local_vector


# local_vector(n), in compiled code (n an integer literal): a zeroed float vector of n
# elements in the caller's stack frame, without an owner (like ``unowned``'s views),
# never to be returned. Generated evaluation functions keep each block's inputs and
# outputs in such vectors: once the block functions are inlined, every element sits at
# a constant offset, so LLVM keeps them in registers, drops outputs nobody reads and
# shares the arithmetic (a sine of the same angle) that blocks repeat; through the
# shared signal vector it cannot, since any store there might change any load.
local_vector = _make_local_vector()


def type_key(value):
    """A cheap key for the numba type of `value` (named tuples of numbers, strings and
    arrays): two values with the same key get the same compiled code."""
    if isinstance(value, tuple):
        return (type(value), tuple(type_key(v) for v in value))
    if isinstance(value, np.ndarray):
        return ("array", value.dtype.str, value.ndim, value.flags.writeable,
                value.flags.c_contiguous)
    return type(value)


class FastCall:
    """A numba dispatcher called without its per-call type dispatch.

    numba works out the type of every argument on each call from Python, and for a
    tuple of parameter tuples that costs about 0.6 ms, more than a whole simulation
    step loop of a small model. The first call with a new :func:`type_key` of the
    arguments goes through the dispatcher (compiling or loading from the cache); later
    calls go straight to the compiled entry point of that signature.
    """

    def __init__(self, dispatcher):
        self.dispatcher = dispatcher
        self._entries: dict = {}

    def __call__(self, key, *args):
        entry = self._entries.get(key)
        if entry is not None:
            return entry(*args)
        result = self.dispatcher(*args)
        try:        # numba's internals: if they change, calls just keep dispatching
            signature = tuple(self.dispatcher.typeof_pyval(a) for a in args)
            entry = self.dispatcher.overloads[signature].entry_point
        except (AttributeError, KeyError, TypeError):
            entry = self.dispatcher
        self._entries[key] = entry
        return result


def set_cache_notice(module, notify) -> None:
    """Say a healed cache entry of `module` through `notify` (a function of one line of
    text; None: as a RuntimeWarning)."""
    module.__dict__["_beltsync_notice"] = notify


def heal_cache(module, what: str = "this diagram structure") -> None:
    """Make numba's disk cache of every function of `module` heal (a generated module,
    or one of the package's own modules of ``cache=True`` kernels: `what` names whose
    cache it is in the notice).

    numba loads a function's machine code from its cache entry (an index ``.nbi`` and
    data ``.nbc`` files in ``__pycache__``) at the first call of a signature; an entry
    that cannot be read (truncated by a killed process or a full disk, damaged on disk,
    or stale: pickled with a class the package has since moved, an AttributeError)
    raised there on every later run (``UnpicklingError``, ``EOFError``). Wrapped, such
    a load discards the function's entry files, says so in one line (the module's
    notice, :func:`set_cache_notice`) and counts as a miss: numba compiles the function
    again and writes a new entry, as it writes every entry, to a temporary file
    renamed into place (so a killed compile leaves no half-written entry and processes
    sharing the folder never read one); a save that fails leaves the function compiled
    in memory only. Functions without a disk cache are left alone."""
    for function in list(module.__dict__.values()):
        heal_function(function, module, what)


def heal_function(function, module, what: str = "this diagram structure") -> None:
    """:func:`heal_cache` for one numba dispatcher `function` of `module` (a function
    compiled inside another, not a module attribute); anything else is left alone."""
    cache = getattr(function, "_cache", None)
    files = getattr(cache, "_cache_file", None)
    if files is None or getattr(cache, "_beltsync_healing", False):
        return
    cache.load_overload = _healing_load(cache, files, module,
                                        getattr(function, "__name__", "?"), what)
    cache.save_overload = _tolerant_save(cache)
    cache._beltsync_healing = True


def _healing_load(cache, files, module, name, what):
    load = cache.load_overload

    def load_overload(sig, target_context):
        try:
            return load(sig, target_context)
        except Exception as error:  # noqa: BLE001 - any unreadable entry is a miss
            _discard(files)
            if module.__dict__.get("_beltsync_healed"):
                return None                 # said once per module
            module.__dict__["_beltsync_healed"] = True
            line = (f"the compile cache of {what} in "
                    f"{getattr(files, '_cache_path', 'the cache folder')} "
                    f"could not be read ({type(error).__name__} in {name}): its entries "
                    "are discarded and compiled again")
            notify = module.__dict__.get("_beltsync_notice")
            if notify is not None:
                notify(line)
            else:
                import warnings
                warnings.warn(line, RuntimeWarning, stacklevel=2)
            return None
    return load_overload


def _tolerant_save(cache):
    """numba's save of a compiled function, whose failure (a damaged index it could not
    remove, a folder that became read-only) leaves the function compiled in memory, not
    cached, instead of failing the run."""
    save = cache.save_overload

    def save_overload(sig, data):
        try:
            save(sig, data)
        except Exception:  # noqa: BLE001 - not cached this time; the run goes on
            pass
    return save_overload


def _discard(files) -> None:
    """Remove the index and data files of one function's cache entry (another process
    may have removed them first; numba's internals changed: nothing is removed, and
    numba overwrites the entry when it saves the new compile)."""
    from pathlib import Path
    try:
        folder = Path(files._cache_path)
        stem = Path(files._index_name).stem
    except (AttributeError, TypeError):
        return
    for path in [folder / files._index_name, *folder.glob(f"{stem}.*.nbc")]:
        try:
            path.unlink()
        except OSError:
            pass
