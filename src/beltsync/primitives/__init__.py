"""Primitive block types, one module per subject.

Importing this package registers every built-in block type (see
:func:`beltsync.primitives.base.block_types`).
"""

from beltsync.primitives import (  # noqa: F401  (each module registers its types)
    arm,
    belt,
    control,
    data,
    differences,
    discrete,
    discrete_pid,
    engagement,
    functions,
    guidance,
    guidance_laws,
    hit_crossing,
    integrator,
    linear,
    math,
    nonlinear,
    routing,
    sources,
    tables,
)
from beltsync.primitives.base import (  # noqa: F401
    Block,
    Parameter,
    Primitive,
    Signal,
    block_types,
    get_type,
    make_block,
    register,
)
