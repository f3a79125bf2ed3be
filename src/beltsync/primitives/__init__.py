"""Primitive block types, one module per subject.

Importing this package imports every module in its folder (listed, not kept by hand:
:func:`beltsync.primitives.registry.import_modules`), so every built-in block type is
registered; installed block libraries (entry point group ``beltsync.blocks``) are
loaded the first time the registry is asked (:func:`block_types`, :func:`get_type`).
"""

import sys as _sys

from beltsync.primitives.registry import import_modules as _import_modules

_import_modules(_sys.modules[__name__])

from beltsync.primitives.base import (  # noqa: E402,F401
    Block,
    Parameter,
    Primitive,
    Signal,
    block_types,
    get_type,
    make_block,
    register,
)
