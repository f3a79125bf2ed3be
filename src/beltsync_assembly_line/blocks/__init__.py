"""The paper's block types: the two-link arm, the belt, the engagement geometry, the
guidance laws and the computed-torque controller.

This package is a block library like any third party's: the distribution declares it
in the entry point group ``beltsync.blocks`` (``pyproject.toml``), the toolbox's
registry imports it the first time it is asked which block types exist, and importing
it imports every module in its folder (:func:`beltsync.primitives.registry.import_modules`),
each registering its types with :func:`beltsync.primitives.register`. Diagrams name
them by type name (``two_link_arm``, ``belt``, ``lhg_guidance``, ...) as they name the
built-in ones.
"""

import sys as _sys

from beltsync.primitives.registry import import_modules as _import_modules

_import_modules(_sys.modules[__name__])
