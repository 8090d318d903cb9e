"""The critical half-angle of a cone: the largest ``theta_w`` with a conical radial field.

Jenike's mass-flow limit of a conical hopper in this model (Haar-von Karman hoop stress), from the
shooting of the radial field (:mod:`.shooting`) as a function of the half-angle.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..errors import NoSolutionError
from ..physics import is_fully_rough
from ._common import _HALF_PI, _deg_text, brentq, minimize_scalar
from .ode import _Fold, _integrate_tau_to_fold
from .radial import _validate_radial
from .shooting import _SCAN_RTOL, _residual_function, _shoot


def _radial_field_exists(theta_w, phi, phi_w, geometry):
    try:
        _shoot(theta_w, phi, phi_w, geometry)
    except NoSolutionError:
        return False
    return True


def _max_residual(theta_w, phi, phi_w, geometry, near=None):
    """``sup over s0`` of the shooting residual: the radial field exists iff it is positive.

    The residual is negative in the weightless limit ``s0 -> infinity``, so a root exists exactly
    when the residual rises above zero somewhere; the supremum is continuous in ``theta_w``.
    ``near`` (``log t`` of a previous maximiser) starts a local search, abandoned for the grid
    search when the maximum lies on its bounds.  Returns ``(G, log t of the maximiser)``.
    """
    # rtol 1e-9: G is then accurate to ~1e-9 rad, ample for the half-angle, and 2x faster
    residual, _, _ = _residual_function(theta_w, phi, phi_w, geometry, rtol=_SCAN_RTOL)

    def objective(u):
        g = residual(math.exp(u))
        return 1e3 if g is None else -g  # finite: the bounded search does arithmetic with it

    if near is not None:
        lo, hi = near - 0.5, near + 0.5
        res = minimize_scalar(objective, bounds=(lo, hi), method="bounded", options={"xatol": 1e-5})
        if lo + 1e-3 < res.x < hi - 1e-3 and res.fun < 1e3:
            return -float(res.fun), float(res.x)
    top = max(3.0, math.log10(10.0 / theta_w))
    grid = np.logspace(-3.0, top, int(round(3 * (top + 3.0))) + 1)
    values = np.array([-np.inf if (g := residual(float(t))) is None else g for t in grid])
    k = int(np.argmax(values))
    lo, hi = math.log(grid[max(k - 1, 0)]), math.log(grid[min(k + 1, grid.size - 1)])
    res = minimize_scalar(objective, bounds=(lo, hi), method="bounded", options={"xatol": 1e-5})
    if -float(res.fun) >= float(values[k]):
        return -float(res.fun), float(res.x)
    return float(values[k]), math.log(grid[k])


def _rough_conical_limit(phi, tol):
    """Critical half-angle of a fully rough cone: the supremum over ``s0`` of the fold angle.

    With ``psi_w = theta_w + eps`` the shooting places the fold ``|delta| = eps`` on the wall, so the
    field exists exactly for the half-angles that the fold angle ``theta_fold(s0)`` takes.  Its
    supremum is usually reached where the fold first appears (the solution curve touching a
    singular point ``D = N_delta = 0``), found by bisection between a folding and a non-folding
    ``s0``.
    """
    sin_phi = math.sin(phi)

    def fold_angle(t):
        try:
            sol, folded = _integrate_tau_to_fold(t, _HALF_PI, sin_phi, True, rtol=1e-10)
        except _Fold:
            return None
        return float(sol.y_events[0][0][0]) if folded else None

    grid = np.logspace(-3.0, 5.0, 33)
    values = [fold_angle(float(t)) for t in grid]
    folded = [i for i, v in enumerate(values) if v is not None]
    if not folded:
        raise NoSolutionError("theta_w", f"no fully rough conical radial field for phi = {_deg_text(phi)}")
    k = max(folded, key=lambda i: values[i])
    if k > 0 and values[k - 1] is None:
        t_none, t_fold, best = float(grid[k - 1]), float(grid[k]), values[k]
        for _ in range(80):
            mid = math.sqrt(t_none * t_fold)
            v = fold_angle(mid)
            if v is None:
                t_none = mid
            else:
                t_fold, converged = mid, abs(v - best) <= tol
                best = max(best, v)
                if converged and t_fold / t_none - 1.0 < 1e-12:
                    break
        return best
    lo = math.log(grid[max(k - 1, 0)])
    hi = math.log(grid[min(k + 1, grid.size - 1)])

    def objective(u):
        v = fold_angle(math.exp(u))
        return 0.0 if v is None else -v

    res = minimize_scalar(objective, bounds=(lo, hi), method="bounded", options={"xatol": 1e-8})
    return max(values[k], -float(res.fun))


def conical_critical_half_angle(phi, phi_w, tol=1e-8):
    """Largest cone half-angle ``theta_w`` for which the conical radial field exists.

    Jenike's mass-flow limit of a conical hopper in this model (Haar-von Karman hoop stress),
    defined as the largest ``theta_w`` for which :func:`radial_field` finds a field: the answer is
    checked against it (``radial_field(theta_c - tol)`` exists, ``radial_field(theta_c + tol)``
    raises :class:`~granflow.errors.NoSolutionError`).

    The shooting residual ``psi(theta_w) - psi_w`` is negative for ``s0 -> infinity``.  Typically the
    solution branch folds at the limit (two roots in ``s0`` merge and disappear), and the limit is the
    root of the continuous supremum ``G(theta_w)`` of the residual over ``s0``, found with ``brentq``.
    For a fully rough wall the limit is the supremum of the angle at which the solution folds
    (``|psi - theta| = eps``).  When the check fails (walls close to fully rough, where the branch
    ends at a singular point of the ODE instead), the limit is found by plain bisection on existence.

    Parameters
    ----------
    phi, phi_w : float
        Internal and wall friction angles (radians).
    tol : float
        Absolute tolerance on the half-angle (radians), at least 1e-9.

    Returns
    -------
    float
        The critical half-angle (radians); ``pi/2`` if the field exists up to 90 degrees (less 1e-6 rad).

    Raises
    ------
    NoSolutionError
        If no conical radial field exists even at ``theta_w = 0.01`` rad.
    """
    _, phi, phi_w, _ = _validate_radial(0.1, phi, phi_w, "conical")
    tol = max(float(tol), 1e-9)
    lo, hi = 1e-2, _HALF_PI - 1e-6

    existence = {}

    def exists(theta_w):
        if theta_w not in existence:
            existence[theta_w] = _radial_field_exists(theta_w, phi, phi_w, "conical")
        return existence[theta_w]

    estimate = None
    try:
        if is_fully_rough(phi, phi_w):
            estimate = _rough_conical_limit(phi, tol)
        else:
            last = {"u": None}

            @functools.lru_cache(maxsize=None)
            def G(theta_w):
                value, last["u"] = _max_residual(theta_w, phi, phi_w, "conical", near=last["u"])
                return value

            if G(lo) > 0.0 and G(hi) <= 0.0:
                with np.errstate(under="ignore"):
                    estimate = float(brentq(G, lo, hi, xtol=0.1 * tol))
    except NoSolutionError:
        estimate = None
    if estimate is not None and lo + tol < estimate < hi - tol:
        if exists(estimate - tol) and not exists(estimate + tol):
            return estimate
    # fall back: bisection on existence
    if not exists(lo):
        raise NoSolutionError("theta_w", f"no conical radial field even at theta_w = {_deg_text(lo)}")
    if exists(hi):
        return _HALF_PI
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if exists(mid):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)
