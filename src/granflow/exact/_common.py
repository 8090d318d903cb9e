"""What the modules of :mod:`granflow.exact` share: scipy imported on first use, argument checks.

scipy.integrate and scipy.optimize take 0.3-0.7 s to import: only the paths that integrate or
shoot (a free-surface corner, the radial field, the critical angles) pay for them, through the
wrappers below, so that ``import granflow`` and the closed forms import neither.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError


def solve_ivp(*args, **kwargs):
    """:func:`scipy.integrate.solve_ivp`, imported on first use."""
    from scipy.integrate import solve_ivp as _solve_ivp

    return _solve_ivp(*args, **kwargs)


def brentq(*args, **kwargs):
    """:func:`scipy.optimize.brentq`, imported on first use."""
    from scipy.optimize import brentq as _brentq

    return _brentq(*args, **kwargs)


def minimize_scalar(*args, **kwargs):
    """:func:`scipy.optimize.minimize_scalar`, imported on first use."""
    from scipy.optimize import minimize_scalar as _minimize_scalar

    return _minimize_scalar(*args, **kwargs)


_HALF_PI = 0.5 * math.pi


# --------------------------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------------------------


def _check_phi(phi, name="phi"):
    phi_arr = np.asarray(phi, dtype=float)
    if not np.all(np.isfinite(phi_arr)) or np.any(phi_arr <= 0.0) or np.any(phi_arr >= _HALF_PI):
        raise ParameterError(name, f"must lie in (0, 90) degrees, got {_deg_text(phi_arr)}")
    return phi_arr


def _check_unit_weight(unit_weight):
    w = np.asarray(unit_weight, dtype=float)
    if not np.all(np.isfinite(w)) or np.any(w < 0.0):
        raise ParameterError("unit_weight", f"rho*g must be finite and >= 0 N/m^3, got {unit_weight!r}")
    return w


def _deg_text(angle):
    a = np.degrees(np.asarray(angle, dtype=float))
    if a.ndim == 0:
        return f"{float(a):.6g} deg"
    return f"{np.array2string(a, precision=6)} deg"


def _as_output(a):
    """Return a float for 0-d results, the array otherwise."""
    a = np.asarray(a, dtype=float)
    return float(a) if a.ndim == 0 else a
