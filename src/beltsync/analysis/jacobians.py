"""A diagram's linearization assembled from its blocks' own linear models.

When every primitive of a diagram has a linear model of its own at a point, the
diagram's is exact algebra on them, with no finite differences: each block gives
``(A_i, B_i, C_i, D_i)`` at its state and inputs there (:func:`block_matrices`), the
wires say which output element drives which input element, and

``y = C x + D u_b``, ``u_b = M y + N u``  give  ``y = L (C x + D N u)``,
``L = (I - D M)^-1``,

``dx/dt = A x + B (M y + N u)``,

with ``A, B, C, D`` block-diagonal over the blocks, ``M`` the wires between blocks
and ``N`` those from the diagram's inputs. ``I - D M`` is invertible when no
algebraic loop runs through the feedthrough (the flat model refuses those unless
marked, and a diagram with marked loops is linearized by differences through its
solves: :mod:`beltsync.analysis.linearize`).

A block's linear model (:meth:`Primitive.linearization
<beltsync.primitives.base.Primitive.linearization>`):

``linear``
    its matrices (``linear_matrices``), held states included;
``jacobian``
    its exact Jacobian (``Primitive.jacobian``) over the continuous states and the
    inputs; the held states, which a linear analysis holds constant (zero
    derivative), enter through forward differences of its functions in them (the
    columns of A and C that read a held state), as ``control.linearize`` takes them;
``approximation``
    the system it stands for in a linear analysis (``analysis_matrices``: a
    transport delay's Pade approximation), whatever the point.

A block without continuous states or inputs (a source) has nothing to differentiate
but its held states, and counts as exact too. A block with none of these
(``differences``) makes the whole diagram fall back to
``control.linearize`` of the nonlinear interconnection: :func:`assembled` returns
None.
"""

from __future__ import annotations

import numpy as np

__all__ = ["EXACT_KINDS", "exact", "block_matrices", "assembled"]

#: The linearizations that give a block's linear model without differences of the
#: diagram.
EXACT_KINDS = ("linear", "jacobian", "approximation")

_EPS = 1e-6     # forward-difference step of the held-state columns (control.linearize's)


def exact(block) -> bool:
    """Whether `block` has a linear model of its own (module docstring)."""
    return (block.type.linearization() in EXACT_KINDS
            or (block.n_continuous == 0 and block.n_inputs == 0))


def block_matrices(block, t: float, x, u) -> tuple:
    """``(A, B, C, D)`` of `block` at ``(t, x, u)`` over the states a linear analysis
    gives it (``Block.analysis_system``'s: every state, or an approximation's).

    Raises
    ------
    ValueError
        If the block's type has no linear model of its own (``differences``).
    """
    kind = block.type.linearization()
    if kind == "approximation":
        return tuple(np.atleast_2d(np.asarray(m, float))
                     for m in block.type.analysis_matrices(block.params))
    n, ni, no, nc = block.n_states, block.n_inputs, block.n_outputs, block.n_continuous
    if kind == "linear":
        A, B, C, D = (np.atleast_2d(np.asarray(m, float))
                      for m in block.type.linear_matrices(block.params))
        return A.reshape(n, n), B.reshape(n, ni), C.reshape(no, n), D.reshape(no, ni)
    if not exact(block):
        raise ValueError(f"block {block.name!r} ({block.type.type_name}) has no exact "
                         "Jacobian")
    x, u = np.asarray(x, float), np.asarray(u, float)
    if kind == "jacobian":
        Ac, Bc, Cc, D = (np.asarray(m, float) for m in block.jacobian(t, x, u))
    else:                           # a source: nothing but held states
        Ac, Bc, Cc, D = np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((no, 0)), np.zeros((no, 0))
    A, B, C = np.zeros((n, n)), np.zeros((n, ni)), np.zeros((no, n))
    A[:nc, :nc], B[:nc], C[:, :nc] = Ac.reshape(nc, nc), Bc.reshape(nc, ni), Cc.reshape(no, nc)
    if n > nc:                      # held columns: differences (module docstring)
        dx0, y0 = block.update(t, x, u)[:nc], block.output(t, x, u)
        for j in range(nc, n):
            shifted = x.copy()
            shifted[j] += _EPS
            A[:nc, j] = (block.update(t, shifted, u)[:nc] - dx0) / _EPS
            C[:, j] = (block.output(t, shifted, u) - y0) / _EPS
    return A, B, C, D.reshape(no, ni)


def assembled(flat, x, u, outputs, t: float = 0.0):
    """The diagram linearized at state `x` and inputs `u` from its blocks' linear
    models (module docstring), or None if a block has none or a loop is marked.

    Parameters
    ----------
    flat : FlatModel
        The flat graph.
    x : array_like
        The state in the order of the leaves, each leaf's analysis states
        (``Block.analysis_initial_state``'s sizes).
    u : array_like
        The diagram's inputs, in the order of ``flat.inputs``, element by element.
    outputs : list of (int, int)
        ``(leaf, element of its output vector)`` of each output of the result.
    t : float, optional
        The time of the operating point (s); time-varying blocks' models are taken
        there.

    Returns
    -------
    (A, B, C, D) : tuple of ndarray, or None
    """
    leaves = [leaf.block for leaf in flat.leaves]
    if flat.loops or not all(exact(b) for b in leaves):
        return None
    x, u = np.asarray(x, float), np.asarray(u, float)
    sizes = [b.analysis_initial_state().size for b in leaves]
    starts = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
    y_starts = np.concatenate([[0], np.cumsum([b.n_outputs for b in leaves])]).astype(int)
    u_starts = np.concatenate([[0], np.cumsum([b.n_inputs for b in leaves])]).astype(int)
    input_starts, m = {}, 0
    for name, size in flat.inputs.items():
        input_starts[name] = m
        m += size
    n_y, n_u, n_x = int(y_starts[-1]), int(u_starts[-1]), int(starts[-1])
    M, N = np.zeros((n_u, n_y)), np.zeros((n_u, m))
    for i, row in enumerate(flat.sources):
        for k, source in enumerate(row):
            if source[0] == "out":
                M[u_starts[i] + k, y_starts[source[1]] + source[2]] = 1.0
            else:
                N[u_starts[i] + k, input_starts[source[1]] + source[2]] = 1.0
    signals = _signals(leaves, x, u, M, N, starts, y_starts, t)
    block_u = M @ signals + N @ u
    A, B = np.zeros((n_x, n_x)), np.zeros((n_x, n_u))
    C, D = np.zeros((n_y, n_x)), np.zeros((n_y, n_u))
    for i, block in enumerate(leaves):
        xs, ys, us = (slice(starts[i], starts[i + 1]), slice(y_starts[i], y_starts[i + 1]),
                      slice(u_starts[i], u_starts[i + 1]))
        Ai, Bi, Ci, Di = block_matrices(block, t, x[xs], block_u[us])
        A[xs, xs], B[xs, us], C[ys, xs], D[ys, us] = Ai, Bi, Ci, Di
    L = np.linalg.inv(np.eye(n_y) - D @ M)
    Cy, Dy = L @ C, L @ D @ N
    A_all = A + B @ M @ Cy
    B_all = B @ (M @ Dy + N)
    rows = [y_starts[i] + e for i, e in outputs]
    return A_all, B_all, Cy[rows], Dy[rows]


def _signals(leaves, x, u, M, N, starts, y_starts, t):
    """Every block's outputs at ``(x, u)``: evaluated pass after pass until they
    settle (without algebraic loops, in at most one pass per block)."""
    y = np.zeros(int(y_starts[-1]))
    u_starts = np.concatenate([[0], np.cumsum([b.n_inputs for b in leaves])]).astype(int)
    for _ in range(len(leaves) + 1):
        block_u = M @ y + N @ u
        new = y.copy()
        for i, block in enumerate(leaves):
            xi, ui = x[starts[i]:starts[i + 1]], block_u[u_starts[i]:u_starts[i + 1]]
            if block.type.linearization() == "approximation":
                _, _, Ci, Di = (np.atleast_2d(np.asarray(m_, float)) for m_ in
                                block.type.analysis_matrices(block.params))
                new[y_starts[i]:y_starts[i + 1]] = Ci @ xi + Di @ ui
            else:
                new[y_starts[i]:y_starts[i + 1]] = block.output(t, xi, ui)
        if np.array_equal(new, y):
            break
        y = new
    return y
