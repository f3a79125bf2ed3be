"""Solving the algebraic loops a diagram marks (``algebraic_loops:``), on every engine.

A loop group (:class:`beltsync.diagram.loops.LoopGroup`) is torn at its signals: the
blocks that read them read a guess ``z`` instead, so evaluating the group's members in
order gives the torn blocks' outputs ``F(z)``. The solve finds ``r(z) = F(z) - z = 0``
by Newton's method:

1. ``z`` starts from the group's last solution (warm start: the previous solver stage
   or step; zero at the start of a run, and for a cold evaluation outside a run);
2. converged when every element has ``|r| <= tol (1 + |z|)``, or when the Newton step
   is that small and ``|r| <= sqrt(tol) (1 + |z|)`` (a residual that round-off in
   ``F`` keeps above ``tol`` for large signals);
3. the torn signals then carry the solution ``z`` (more accurate than ``F(z)``, which
   multiplies the error of ``z`` by the loop's gain ``dF/dz``), the other signals of
   the loop their values at ``z``;
4. otherwise the Jacobian ``dF/dz - I`` by forward differences (step
   ``sqrt(eps) max(1, |z_c|)`` per torn element; exact to round-off for a linear
   loop), the step ``dz = -J^-1 r`` by Gaussian elimination with partial pivoting,
   ``z += dz``, and again, at most ``max_iterations`` steps.

One solve costs ``1 + k (n + 1)`` evaluations of the group for ``k`` Newton steps and
``n`` torn elements; a warm-started solve of a smooth signal takes one or two steps.

A solve that does not converge, whose residual is not finite (while the state is), or
whose Jacobian is singular records the first such failure in the run's *loop memory*
and leaves NaN in the loop's signals; every later solve of the run does the same, so
the run ends at the next step start, and :func:`failure_result` turns that result into
stop reason ``failed`` naming the loop, its blocks and the time.

The loop memory is one float vector (:func:`memory_size`): :data:`HEADER` slots of the
failure record, then each group's last solution. The python engine keeps it on the
engine; the compiled engine passes it as the last element of the parameter tuple ``P``
(:mod:`beltsync.sim.codegen` generates the same solve, calling the helpers below, whose
text it copies into the generated module).
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["HEADER", "memory_size", "group_offsets", "loop_verdict", "loop_fd_step",
           "loop_gauss", "PythonLoop", "failure_result", "failure_message",
           "HELPERS", "ARITHMETIC_ERRORS", "arithmetic_failure", "call_block"]

#: Slots of the failure record at the start of the loop memory: status (0 none,
#: 1 no convergence, 2 non-finite residual, 3 singular Jacobian), group, time (s),
#: largest residual, Newton steps taken.
HEADER = 5
_CONVERGED, _GOING = -1, 0


# What a block function raises on arithmetic (numpy under errstate "raise", math, or
# Python floats); ValueError only as "math domain error" (see arithmetic_failure).
ARITHMETIC_ERRORS = (FloatingPointError, ZeroDivisionError, OverflowError, ValueError)


def arithmetic_failure(error: Exception) -> bool:
    """Whether `error` is a failure of arithmetic (rather than a bug)."""
    return not isinstance(error, ValueError) or "math domain error" in str(error)


def call_block(output, t, xs, inputs, params, out) -> None:
    """A block's ``output`` into `out`, NaN where it fails on arithmetic (the `call`
    of :class:`PythonLoop` on the python and reference engines)."""
    try:
        output(t, xs, inputs, params, out)
    except ARITHMETIC_ERRORS as error:
        if not arithmetic_failure(error):
            raise
        out[:] = np.nan


def group_offsets(flat) -> list:
    """The offset in the loop memory of each group's solution, and its size."""
    out, offset = [], HEADER
    for group in flat.loops:
        size = sum(_port_size(flat, i, port) for i, port in group.torn)
        out.append((offset, size))
        offset += size
    return out


def memory_size(flat) -> int:
    """Length of the loop memory of `flat` (0 without loops)."""
    offsets = group_offsets(flat)
    return offsets[-1][0] + offsets[-1][1] if offsets else 0


def _port_size(flat, i, port) -> int:
    s = flat.leaves[i].block.output_slice(port)
    return s.stop - s.start


# ---- helpers shared by the engines: plain loops, compiled as they are by numba ----

def loop_verdict(r, z, dz, iterations, tol, max_iterations):
    """-1 converged, 0 go on, 1 out of iterations, 2 a non-finite residual (see the
    module docstring for the test)."""
    small = True
    loose = True
    small_step = iterations > 0
    loose_tol = np.sqrt(tol)
    for k in range(r.size):
        if not (np.isfinite(r[k]) and np.isfinite(z[k])):
            return 2
        scale = 1.0 + abs(z[k])
        if abs(r[k]) > tol * scale:
            small = False
        if abs(r[k]) > loose_tol * scale:
            loose = False
        if abs(dz[k]) > tol * scale:
            small_step = False
    if small or (small_step and loose):
        return -1
    if iterations >= max_iterations:
        return 1
    return 0


def loop_fd_step(value):
    """The forward-difference step for a torn element of `value`."""
    return 1.4901161193847656e-08 * max(1.0, abs(value))


def loop_gauss(a, r, dz, n):
    """``dz = -A^-1 r`` for ``A`` the ``n x n`` matrix in `a` (row after row; it is
    overwritten), by Gaussian elimination with partial pivoting; False if a pivot is
    zero or not finite."""
    for k in range(n):
        dz[k] = -r[k]
    for col in range(n):
        pivot = col
        best = abs(a[col * n + col])
        for row in range(col + 1, n):
            if abs(a[row * n + col]) > best:
                best = abs(a[row * n + col])
                pivot = row
        if not (best > 0.0 and np.isfinite(best)):
            return False
        if pivot != col:
            for c in range(n):
                held = a[col * n + c]
                a[col * n + c] = a[pivot * n + c]
                a[pivot * n + c] = held
            held = dz[col]
            dz[col] = dz[pivot]
            dz[pivot] = held
        for row in range(col + 1, n):
            m = a[row * n + col] / a[col * n + col]
            for c in range(col, n):
                a[row * n + c] -= m * a[col * n + c]
            dz[row] -= m * dz[col]
    for row in range(n - 1, -1, -1):
        acc = dz[row]
        for c in range(row + 1, n):
            acc -= a[row * n + c] * dz[c]
        dz[row] = acc / a[row * n + row]
    return True


def record(memory, code, group, t, r, iterations) -> None:
    """The first failure of a run into the loop memory's header."""
    if memory[0] == 0.0:
        memory[0] = code
        memory[1] = group
        memory[2] = t
        worst = 0.0
        for k in range(r.size):
            if not np.isfinite(r[k]):
                worst = np.inf
            elif abs(r[k]) > worst:
                worst = abs(r[k])
        memory[3] = worst
        memory[4] = iterations


#: The helpers whose text the generated modules of diagrams with loops hold.
HELPERS = (loop_verdict, loop_fd_step, loop_gauss, record)


class PythonLoop:
    """One loop group evaluated by the python engine (see the module docstring).

    Parameters
    ----------
    layout : Layout
    group : LoopGroup
    offset : int
        Where its solution sits in the loop memory.
    call : callable
        ``call(output, t, xs, inputs, params, out)``: a block's output function called
        as the python engine calls it (arithmetic failures give NaN).
    functions : dict, optional
        ``leaf index -> output`` replacing a member's ``block.type.output`` (same
        signature): the reference engine evaluates the members through their
        python-control systems (:mod:`beltsync.sim.loop_systems`).
    """

    def __init__(self, layout, group, offset: int, call, functions=None):
        flat = layout.flat
        self.group, self.offset, self.call = group, offset, call
        torn_index, z_of = [], {}
        for i, port in group.torn:
            where = layout.output_slice(i, port)
            for index in range(where.start, where.stop):
                z_of[index] = len(torn_index)
                torn_index.append(index)
        self.torn_index = np.array(torn_index, dtype=np.int64)
        self.n = len(torn_index)
        self.members, outputs = [], []
        for i, ports in group.members:
            block = flat.leaves[i].block
            gather = layout.gathers[i]
            positions = [k for k, index in enumerate(gather.tolist()) if index in z_of]
            slices = [(block.output_slice(p), layout.output_slice(i, p)) for p in ports]
            outputs += [where for _, where in slices]
            output = (functions or {}).get(i, block.type.output)
            self.members.append((output, block.params, layout.state_slice(i),
                                 gather, np.array(positions, dtype=np.int64),
                                 np.array([z_of[gather[k]] for k in positions],
                                          dtype=np.int64), slices, block.n_outputs))
        self.outputs = outputs

    def evaluate(self, t, x, y, z, f) -> None:
        """The members at the guess `z` into `y`; the torn outputs ``F(z)`` into `f`."""
        for output, params, xs, gather, positions, z_index, slices, n_out in self.members:
            inputs = y[gather]
            inputs[positions] = z[z_index]
            out = np.full(n_out, np.nan)
            self.call(output, t, x[xs], inputs, params, out)
            for local, where in slices:
                y[where] = out[local]
        f[:] = y[self.torn_index]

    def solve(self, t, x, y, memory) -> None:
        """The group solved at ``(t, x)``, its signals into `y` (NaN on failure)."""
        group, n = self.group, self.n
        if memory[0] != 0.0:
            self._fail(y)
            return
        z = memory[self.offset:self.offset + n].copy()
        f, zp, dz, jac = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n * n)
        self.evaluate(t, x, y, z, f)
        r = f - z
        iterations = 0
        while True:
            code = loop_verdict(r, z, dz, iterations, group.tolerance, group.max_iterations)
            if code != _GOING:
                break
            for c in range(n):
                zp[:] = z
                zp[c] = z[c] + loop_fd_step(z[c])
                h = zp[c] - z[c]
                self.evaluate(t, x, y, zp, f)
                for k in range(n):
                    jac[k * n + c] = ((f[k] - zp[k]) - r[k]) / h
            if not loop_gauss(jac, r, dz, n):
                code = 3
                break
            z += dz
            self.evaluate(t, x, y, z, f)
            r = f - z
            iterations += 1
        if code == _CONVERGED:
            memory[self.offset:self.offset + n] = z
            y[self.torn_index] = z
            return
        if code != 2 or np.isfinite(x).all():
            record(memory, code, group.index, t, r, iterations)
        self._fail(y)

    def _fail(self, y) -> None:
        for where in self.outputs:
            y[where] = np.nan


def failure_message(flat, memory) -> str:
    """The one line of a run's recorded loop failure, or '' if none."""
    if memory is None or memory.size == 0 or memory[0] == 0.0:
        return ""
    code, group = int(memory[0]), flat.loops[int(memory[1])]
    t, residual, steps = float(memory[2]), float(memory[3]), int(memory[4])
    if code == 1:
        what = (f"did not converge within {group.max_iterations} Newton iterations "
                f"(tolerance {group.tolerance:g}; largest residual {residual:.3g})")
    elif code == 2:
        what = f"gave a non-finite residual after {steps} Newton iterations"
    else:
        what = f"has a singular Jacobian after {steps} Newton iterations"
    return f"{group.describe()} {what} at t = {t:.10g} s"


def failure_result(result, flat, memory):
    """`result` with stop reason ``failed`` and the loop's message if the run's loop
    `memory` recorded a failure, else `result` itself."""
    message = failure_message(flat, memory)
    if not message:
        return result
    return dataclasses.replace(result, stop_reason="failed", message=message)

