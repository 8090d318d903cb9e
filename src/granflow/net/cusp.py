"""Where the characteristics of one family of a net converge and first cross: the cusp of their envelope.

Where the characteristics of one family converge (a wall bending into the material, say) the
net folds: neighbouring lines would cross, and a stress discontinuity must start at the first
crossing point, the cusp of the lines' envelope.  :func:`granflow.net.march` with
``stop_at_fold=True`` returns the generations before the fold; :func:`fold_cusp` locates the
cusp from them.

The method.  Each line ``k`` of the family (ordered across the family) is continued straight
from its last node along its last chord (exact for the straight lines of a weightless simple
wave, second order in the node spacing for curved ones near their last nodes).  Neighbours
``k, k + 1`` cross at ``E_(k+1/2)``, a point of the envelope ``E(s)`` at the mid-parameter to
second order.  Along the envelope ``dE/ds = v(s) e(s)``, ``e`` the lines' direction; at the cusp
``v`` changes sign (the envelope's two branches leave the cusp downstream).  With
``v_k = (E_(k+1/2) - E_(k-1/2)) . e_k`` the cusp's fractional index ``k*`` is the linear
zero of ``v`` between the two pairs where it changes sign, and the cusp the quadratic
interpolation of the three nearest ``E`` at ``k*``.  As ``dE/dk`` vanishes at the cusp, an
``O(h)`` error of ``k*`` moves the point by ``O(h^2)`` only: the location is second order.
The state at the cusp is each line's state continued linearly along the line to its crossing
(constant along the straight lines of a simple wave), interpolated to ``k*`` likewise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import NumericalError


#: Neighbours that cross within this many last chords ahead of their last nodes are about to
#: fold (in a net marched to its fold those next to the cusp cross within about one; lines that
#: merely bend toward each other cross a distance ahead that does not shrink with the spacing).
IMMINENT = 2.0
#: How many crossings on each side of the imminent one the location reads.
WINDOW = 6


@dataclass(frozen=True)
class Cusp:
    """The first crossing point of the characteristics of one family of a net.

    ``x, y`` the point, ``p, psi`` the state there, ``direction`` the unit downstream direction of
    the family's lines there (the envelope's tangent at the cusp: the line that starts there
    leaves it along it), ``index`` the fractional position across the family (0 the first line
    of the net's order), ``family`` ``"alpha"`` or ``"beta"``.
    """

    x: float
    y: float
    p: float
    psi: float
    direction: tuple
    index: float
    family: str


def _lines(net, family):
    """Each line of ``family`` with at least two nodes: ``(index, last, previous)`` node numbers,
    ordered across the family."""
    f = net.flat()
    key, along = (f["a"], f["b"]) if family == "alpha" else (f["b"], -f["a"])  # downstream: b grows, a falls
    order = np.lexsort((along, key))
    key_s, along_s = key[order], along[order]
    out = []
    starts = np.flatnonzero(np.r_[True, key_s[1:] != key_s[:-1]])
    ends = np.r_[starts[1:], key_s.size]
    for i0, i1 in zip(starts, ends):
        if i1 - i0 >= 2:
            out.append((int(key_s[i0]), int(order[i1 - 1]), int(order[i1 - 2])))
    return out


def _crossings(net, lines):
    """The crossing points of neighbouring lines continued from their last chords: rows of
    ``(mid-index, x, y, p, psi, dx, dy, ahead)``, ``ahead`` the distance of the crossing ahead
    of the farther last node in last chords; pairs that are not neighbours in the net, nearly
    parallel or diverging (crossing behind both last nodes) are left out."""
    x, y, p, psi = net.x, net.y, net.p, net.psi
    rows = []
    for (k0, i0, j0), (k1, i1, j1) in zip(lines[:-1], lines[1:]):
        if k1 != k0 + 1:
            continue
        d0 = np.array([x[i0] - x[j0], y[i0] - y[j0]])
        d1 = np.array([x[i1] - x[j1], y[i1] - y[j1]])
        h0, h1 = float(np.hypot(*d0)), float(np.hypot(*d1))
        if h0 == 0.0 or h1 == 0.0:
            continue
        d0, d1 = d0 / h0, d1 / h1
        det = d1[0] * d0[1] - d0[0] * d1[1]
        q = (x[i1] - x[i0], y[i1] - y[i0])
        if abs(det) < 1e-14:
            continue
        l0 = (d1[0] * q[1] - d1[1] * q[0]) / det
        l1 = (d0[0] * q[1] - d0[1] * q[0]) / det
        # converging: they cross ahead of one of them at least (the last nodes of neighbours lie
        # a generation apart: next to the fold one may have just passed the crossing)
        ahead = max(l0, l1) / max(h0, h1)
        if not ahead > 0.0:
            continue
        cx, cy = x[i0] + l0 * d0[0], y[i0] + l0 * d0[1]
        # each line's state continued linearly along it to the crossing, averaged
        pc = 0.5 * (p[i0] + l0 * (p[i0] - p[j0]) / h0 + p[i1] + l1 * (p[i1] - p[j1]) / h1)
        sc = 0.5 * (psi[i0] + l0 * (psi[i0] - psi[j0]) / h0 + psi[i1] + l1 * (psi[i1] - psi[j1]) / h1)
        e = d0 + d1
        e /= np.hypot(*e)
        rows.append((k0 + 0.5, cx, cy, pc, sc, e[0], e[1], ahead))
    return np.array(rows, dtype=float).reshape(-1, 8)


def fold_cusp(net, family, near=None):
    """The cusp of the envelope of the ``family`` lines of ``net`` (see the module docstring).

    Parameters
    ----------
    net : Net
        A net whose ``family`` lines converge, typically marched with ``stop_at_fold=True``.
    family : str
        ``"alpha"`` or ``"beta"``.
    near : tuple of float, optional
        Where the fold was met (``net.folded_at[1]`` by default): of several pairs of neighbours
        about to cross, the one nearest to it.

    Returns
    -------
    Cusp

    Raises
    ------
    NumericalError
        When no neighbours of the family are about to cross (:data:`IMMINENT`), or their
        envelope's progression does not change sign within :data:`WINDOW` crossings.
    """
    if family not in ("alpha", "beta"):
        raise ValueError(f"family must be 'alpha' or 'beta', got {family!r}")
    if near is None and net.folded_at is not None:
        near = net.folded_at[1]
    c = _crossings(net, _lines(net, family))
    imminent = np.flatnonzero(c[:, 7] <= IMMINENT) if c.size else np.empty(0, dtype=int)
    if imminent.size == 0:
        raise NumericalError(f"the {family} characteristics of {net.name} do not fold in the net (no cusp)",
                             net.name, near)
    if near is not None:
        first = imminent[np.argmin(np.hypot(c[imminent, 1] - near[0], c[imminent, 2] - near[1]))]
    else:
        first = imminent[np.argmin(c[imminent, 7])]
    # the contiguous crossings around it, up to WINDOW on each side
    lo = hi = int(first)
    while lo > 0 and first - lo < WINDOW and c[lo - 1, 0] == c[lo, 0] - 1.0:
        lo -= 1
    while hi < c.shape[0] - 1 and hi - first < WINDOW and c[hi + 1, 0] == c[hi, 0] + 1.0:
        hi += 1
    w = c[lo:hi + 1]
    v = np.einsum("ij,ij->i", np.diff(w[:, 1:3], axis=0), 0.5 * (w[1:, 5:7] + w[:-1, 5:7]))
    change = np.flatnonzero(v[:-1] * v[1:] < 0.0)
    if change.size == 0 or w.shape[0] < 3:
        raise NumericalError(f"the {family} characteristics of {net.name} fold, but their envelope has no cusp "
                             "in the net", net.name, near)
    k = change[np.argmin(np.abs(change + 1 - (first - lo)))]  # the sign change nearest the imminent crossing
    return _refine(w, v, k, family)


def _refine(c, v, k, family):
    """The cusp between the sign change of ``v`` from ``v[k]`` to ``v[k + 1]`` (``v[i]`` the
    progression between the crossings ``i`` and ``i + 1``, see :func:`fold_cusp`)."""
    t = k + 0.5 + v[k] / (v[k] - v[k + 1])  # the zero of v, in crossing numbers
    j = min(max(int(round(t)), 1), c.shape[0] - 2)  # the three crossings around it: j - 1, j, j + 1
    u = t - j
    w = np.array([0.5 * u * (u - 1.0), 1.0 - u * u, 0.5 * u * (u + 1.0)])  # quadratic through j-1, j, j+1
    val = w @ c[j - 1:j + 2]
    d = np.array(val[5:7])
    d /= np.hypot(*d)
    return Cusp(float(val[1]), float(val[2]), float(val[3]), float(val[4]), (float(d[0]), float(d[1])),
                float(val[0]), family)
