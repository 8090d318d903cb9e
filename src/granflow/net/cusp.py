"""Where the characteristics of one family of a net converge and cross: the cusp of their
envelope, and the discontinuity that starts there.

Where the characteristics of one family converge (a wall bending into the material, say) the
net folds: neighbouring lines would cross, and a stress discontinuity must start at the first
crossing point, the cusp of the lines' envelope.  :func:`granflow.net.march` with
``stop_at_fold=True`` returns the generations before the fold; :func:`fold_cusp` locates the
cusp from them; :func:`split_at_cusp` starts the line there and marches the regions on both of
its sides (Cauchy data across the fold and at most a boundary on the side away from the line:
a wall, curved or straight; not yet a region that is itself bounded by a line, and not the
hopper's regions, whose folds still stop a run).
:func:`node_jacobian` is the net's Jacobian at its nodes, one sign on a net that has not folded.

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

from ..errors import CharacteristicCurveError, NumericalError
from .boundaries import DiscontinuityBoundary
from .interpolate import TriangulatedField
from .region import CauchyData, march


#: Neighbours that cross within this many last chords ahead of their last nodes are about to
#: fold (in a net marched to its fold those next to the cusp cross within about one; lines that
#: merely bend toward each other cross a distance ahead that does not shrink with the spacing).
IMMINENT = 2.0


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


def node_jacobian(net):
    """``(C - A) x (C - B)`` at every node ``C`` of ``net`` with both its alpha neighbour ``A`` and
    its beta neighbour ``B`` (the net's Jacobian, up to the index steps): one sign on a net that
    has not folded, zero where neighbouring characteristics meet."""
    f = net.flat()
    a, b = f["a"].astype(np.int64), f["b"].astype(np.int64)
    a0, b0 = int(a.min()), int(b.min())
    width = int(b.max()) - b0 + 2
    key = (a - a0) * width + (b - b0 + 1)
    order = np.argsort(key)
    sorted_key = key[order]

    def find(k):
        pos = np.clip(np.searchsorted(sorted_key, k), 0, sorted_key.size - 1)
        return np.where(sorted_key[pos] == k, order[pos], -1)

    ia, ib = find(key - 1), find(key + width)  # (a, b - 1) and (a + 1, b)
    ok = (ia >= 0) & (ib >= 0)
    c = np.flatnonzero(ok)
    ax, ay = net.x[c] - net.x[ia[ok]], net.y[c] - net.y[ia[ok]]
    bx, by = net.x[c] - net.x[ib[ok]], net.y[c] - net.y[ib[ok]]
    return ax * by - ay * bx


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
        envelope's progression does not change sign in the run of converging neighbours that
        holds them.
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
    # the run of contiguous crossings (neighbours all converging) that holds it
    lo = hi = int(first)
    while lo > 0 and c[lo - 1, 0] == c[lo, 0] - 1.0:
        lo -= 1
    while hi < c.shape[0] - 1 and c[hi + 1, 0] == c[hi, 0] + 1.0:
        hi += 1
    w = c[lo:hi + 1]
    v = np.einsum("ij,ij->i", np.diff(w[:, 1:3], axis=0), 0.5 * (w[1:, 5:7] + w[:-1, 5:7]))
    change = np.flatnonzero(v[:-1] * v[1:] < 0.0)
    if change.size == 0 or w.shape[0] < 3:
        raise NumericalError(f"the {family} characteristics of {net.name} fold, but their envelope has no cusp "
                             "in the net", net.name, near)
    k = change[np.argmin(np.abs(change + 1 - (first - lo)))]  # the sign change nearest the imminent pair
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


@dataclass
class CuspSplit:
    """A region split by the discontinuity born at the cusp of one family's envelope.

    ``upstream`` the net marched to the fold, ``cusp`` its :class:`Cusp`, ``plus`` the sheet on
    the line's upstream side (marched from the same data and trimmed at its own fold, which lies
    beyond the line), ``sheet`` the undisturbed field on the downstream side (likewise, trimmed on
    the other side), ``seed`` the downstream region's Cauchy data (the cusp, then a generation of
    ``sheet``), ``minus`` the downstream region's net with ``line`` as one boundary.
    """

    upstream: object
    cusp: Cusp
    plus: object
    sheet: object
    seed: object
    minus: object
    line: object


def split_at_cusp(law, data, family, ends=(), boundary=None, on_boundary=False, max_generations=100000,
                  name="region"):
    """March the Cauchy data ``data`` to their fold, start a discontinuity at the cusp and march
    the regions on both sides of it.

    The discontinuity is marched by the line unit process (:class:`~granflow.net.DiscontinuityBoundary`)
    as a line born at a vertex is: its plus side is read from the net upstream of it, its minus
    side is the region it bounds, marched from a seed whose first point is the line's first node.

    * The converging family's lines on the side from which the other family arrives are the
      **plus** side: they run into the line, which lies before their own fold (the envelope's
      far branch).  That sheet is the data's net with each generation trimmed where it folds
      (``march(..., trim_fold=...)``): beta lines (indexed by ``b``) fold into a line whose plus
      side is the rows' left part, alpha lines into one whose plus side is their right part.
    * The **minus** region's seed is the cusp followed by the nodes past the cusp of the
      generation of the other sheet (trimmed the other way) whose trimmed end lies nearest the
      cusp; it takes the line as its boundary on the cusp's side (left for a beta family, where
      the beta lines arrive; right for an alpha family).
    * The line's first node is the cusp with no jump (``p- = p+``, ``psi- = psi+``), its normal
      the cusp's direction turned by -pi/2; its strength grows as it absorbs the lines of both sides.

    Parameters
    ----------
    law : CoulombLaw
    data : CauchyData
    family : str
        The converging family, ``"alpha"`` or ``"beta"``.
    ends : sequence of (name, point, direction)
        Where the line may end (:class:`~granflow.net.DiscontinuityBoundary`).
    boundary : optional
        The region's boundary on the side away from the line's (right for a beta family, left
        for alpha): a wall, say (:class:`~granflow.net.PolylineBoundary` for a curved one); none
        by default.  Every march of the split takes it on that side.
    on_boundary : bool
        Whether the data's end on that side lies on ``boundary``.
    max_generations : int
    name : str

    Returns
    -------
    CuspSplit
    """
    on_left = family == "beta"
    orientation = data.orientation
    sides = {"left": None, "right": boundary} if on_left else {"left": boundary, "right": None}

    def row():
        return data.row(bool(on_boundary) and not on_left, bool(on_boundary) and on_left)

    upstream = march(law, orientation, row(), max_generations=max_generations, name=name, stop_at_fold=True, **sides)
    if upstream.stopped_by != "fold":
        raise NumericalError(f"the characteristics of {name} do not fold: no discontinuity starts in it", name)
    cusp = fold_cusp(upstream, family)
    plus_edge, sheet_edge = ("right", "left") if family == "beta" else ("left", "right")
    plus = march(law, orientation, row(), max_generations=max_generations, name=f"{name} (plus side)",
                 trim_fold=plus_edge, **sides)
    sheet = march(law, orientation, row(), max_generations=max_generations, name=f"{name} (minus side)",
                  trim_fold=sheet_edge, **sides)
    seed, far_on = _minus_seed(law, sheet, cusp, family, f"seed of {name} past its cusp")
    if seed.reversed:  # the cusp must stay the seed's end on the line's side
        raise NumericalError(f"the seed past the cusp of {name} runs to the wrong side of its line", name,
                             (cusp.x, cusp.y))
    zeta = math.atan2(cusp.direction[1], cusp.direction[0])
    first = {"x": cusp.x, "y": cusp.y, "p_minus": cusp.p, "psi_minus": cusp.psi, "eta": zeta - 0.5 * math.pi,
             "p_plus": cusp.p, "psi_plus": cusp.psi, "chord": cusp.direction, "type_margin": math.nan}
    line = DiscontinuityBoundary(TriangulatedField(plus, name=plus.name), first, list(ends), orientation,
                                 name=f"line from the cusp of {name}")
    left, right = (line, boundary) if on_left else (boundary, line)
    minus = march(law, seed.orientation, seed.row(on_left or far_on, not on_left or far_on), left=left,
                  right=right, max_generations=max_generations, name=f"{name} past its cusp")
    return CuspSplit(upstream, cusp, plus, sheet, seed, minus, line)


def _minus_seed(law, sheet, cusp, family, where):
    """The downstream region's Cauchy data: the cusp, then the nodes past it of the generation of
    ``sheet`` whose trimmed end lies nearest the cusp (the end on the line's side: left for a
    beta family, right for alpha).

    The cusp lies inside a cell of that generation: the chord from it to the nearest nodes may
    run close to a characteristic, or back across one.  Those nodes are left out until the data
    are Cauchy data at least half as far from the characteristics as the generation's own nodes
    are (:class:`~granflow.net.CauchyData`'s margin).  Returns ``(seed, far_on)``: whether the
    seed's far end lies on the region's boundary.
    """
    best, best_d = None, math.inf
    for m, r in enumerate(sheet.rows):
        if len(r) < 3:
            continue
        k = 0 if family == "beta" else len(r) - 1
        d = math.hypot(r.x[k] - cusp.x, r.y[k] - cusp.y)
        if d < best_d:
            best, best_d = m, d
    if best is None:
        raise NumericalError("no generation of the downstream sheet reaches the cusp", sheet.name, (cusp.x, cusp.y))
    r, m = sheet.rows[best], best
    far_on = bool(r.right_on_boundary if family == "beta" else r.left_on_boundary)
    index = (r.n0 + 2 * np.arange(len(r)) + m) // 2 if family == "beta" else (r.n0 + 2 * np.arange(len(r)) - m) // 2
    past = np.flatnonzero(index > cusp.index if family == "beta" else index < cusp.index)
    if family == "alpha":
        past = past[::-1]  # from the cusp outward
    if past.size < 3:
        raise NumericalError("the downstream sheet's generation at the cusp is too short", sheet.name,
                             (cusp.x, cusp.y))
    own = CauchyData(law, r.x[past], r.y[past], r.p[past], r.psi[past], downstream=cusp.direction,
                     where=where).min_margin
    for k in range(min(past.size - 2, 32)):
        take = past[k:]
        sx, sy = np.r_[cusp.x, r.x[take]], np.r_[cusp.y, r.y[take]]
        sp, spsi = np.r_[cusp.p, r.p[take]], np.r_[cusp.psi, r.psi[take]]
        if family == "alpha":
            sx, sy, sp, spsi = sx[::-1], sy[::-1], sp[::-1], spsi[::-1]
        try:
            seed = CauchyData(law, sx, sy, sp, spsi, downstream=cusp.direction, where=where)
        except CharacteristicCurveError:
            continue
        if seed.min_margin >= 0.5 * own:
            return seed, far_on
    raise NumericalError("no chord from the cusp crosses the characteristics of the downstream sheet",
                         sheet.name, (cusp.x, cusp.y))
