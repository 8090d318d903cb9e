"""A solution of an ODE ``y' = f(x, y)`` kept as samples: piecewise cubic Hermite interpolation
with the slopes ``f(x_i, y_i)`` of the equation itself.

The self-similar fields the solver needs (the free-surface corner field, Jenike's radial field)
are integrated once by scipy's DOP853 and then held as samples, :data:`PER_STEP` in each of the
integrator's steps (graded where the field varies fast, as the steps are): the same
interpolant whether the samples come from a fresh integration or from the disk cache
(:mod:`.cache`), so a run gives the same numbers either way, and a cached field needs no ODE
solver (no scipy import) in a later process.  Before a stored field is used its samples are
checked against the equation at full accuracy (:meth:`SampledSolution.holds`): the interpolant
built from every other sample, with the equation's slopes, must reproduce the samples between
them, which fails for samples that are not a solution of the equation.
"""

from __future__ import annotations

import numpy as np

#: Samples in each step of the integrator (even).  Cubic Hermite's error falls like ``h^4``: in
#: the default hopper's corner field (25 DOP853 steps) the interpolant on every other sample
#: misses the samples between them by 3.2e-9 of the field with 8 per step and 1.3e-11 with 32,
#: so the interpolant on all of them is within about 1e-12 of the integrator's dense output.
PER_STEP = 32
#: The largest relative mismatch at the samples between the even ones that a stored field may
#: show (:meth:`SampledSolution.holds`).
HOLDS_RTOL = 1e-10


class SampledSolution:
    """``sol(x)`` of an ODE solution from samples ``x`` (monotone) and ``y`` (shape ``(k, n)``),
    the slopes ``rhs(x_i, y_i, *args)``; the interface of scipy's ``OdeSolution`` that the
    fields use (``sol``, ``t``, ``y``)."""

    def __init__(self, x, y, rhs, args=()):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x[0] > x[-1]:
            x, y = x[::-1], y[:, ::-1]
        self.t, self.y = np.ascontiguousarray(x), np.ascontiguousarray(y)
        self._rhs, self._args = rhs, tuple(args)
        self._slope = np.array([rhs(float(xi), self.y[:, i], *self._args) for i, xi in enumerate(self.t)],
                               dtype=float).T

    @classmethod
    def of(cls, solution, rhs, args=(), per_step=PER_STEP):
        """The samples of a dense scipy solution (``solve_ivp(..., dense_output=True)``), ``per_step``
        in each of its steps, from its start to its end exactly."""
        ts = np.asarray(solution.sol.ts, dtype=float)
        x = np.concatenate([np.linspace(ts[i], ts[i + 1], per_step + 1)[:-1] for i in range(ts.size - 1)]
                           + [ts[-1:]])
        return cls(x, solution.sol(x), rhs, args)

    def sol(self, x):
        """The interpolated solution at ``x`` (scalar or array): shape ``(k,)`` or ``(k,) + x.shape``."""
        return _hermite(self.t, self.y, self._slope, np.asarray(x, dtype=float))

    def holds(self, rtol=HOLDS_RTOL):
        """Whether the samples are a solution of the equation: the interpolant on the even samples
        reproduces the odd ones to ``rtol`` of the field's size."""
        even = slice(0, None, 2)
        if self.t.size < 5 or self.t.size % 2 == 0 or not np.all(np.isfinite(self.y)):
            return False
        odd = _hermite(self.t[even], self.y[:, even], self._slope[:, even], self.t[1::2])
        scale = np.maximum(np.max(np.abs(self.y), axis=1, keepdims=True), 1e-300)
        return bool(np.all(np.abs(odd - self.y[:, 1::2]) <= rtol * scale))


def _hermite(x, y, slope, xq):
    """Piecewise cubic Hermite interpolation of samples ``y`` (slopes ``slope``) at ``xq``."""
    flat = np.atleast_1d(xq).ravel()
    i = np.clip(np.searchsorted(x, flat, side="right") - 1, 0, x.size - 2)
    h = x[i + 1] - x[i]
    t = (flat - x[i]) / h
    h00 = (1.0 + 2.0 * t) * (1.0 - t) ** 2
    h10 = t * (1.0 - t) ** 2
    h01 = t * t * (3.0 - 2.0 * t)
    h11 = t * t * (t - 1.0)
    out = h00 * y[:, i] + h10 * h * slope[:, i] + h01 * y[:, i + 1] + h11 * h * slope[:, i + 1]
    return out.reshape((y.shape[0],) + np.shape(xq))
