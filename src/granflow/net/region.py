"""The characteristic net of one region and its march, generation by generation.

Index space.  Every node lies on one alpha line ``a`` and one beta line ``b``.  Moving
downstream along an alpha line ``b`` grows by one, along a beta line ``a`` falls by one, so a
node ``(a, b)`` is built from its alpha neighbour ``(a, b - 1)`` and its beta neighbour
``(a + 1, b)``.  The net is stored by *generations* ``m = b - a`` (as gas-dynamics
method-of-characteristics codes store it by generations from the initial data line): row ``m``
holds the nodes ``n = a + b = n0, n0 + 2, ...``; its interior nodes come from consecutive
pairs of row ``m - 1``, and each end of the row is handled by the region's boundary on that
side (the march itself is compiled: :func:`granflow.net._march.march_region`; what it does at
each end of a row is described in :mod:`granflow.net.boundaries`).

The marcher knows nothing of hoppers: a region is its initial row, its orientation, its two
boundaries and a stopping rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import CharacteristicCurveError, CrossingCharacteristicsError, ParameterError
from . import _codes, kernels, unitprocess
from .boundaries import _Encoding


@dataclass
class Row:
    """One generation of nodes, ordered by ``n = n0, n0 + 2, ...``.

    ``kind`` marks each node: 0 interior or initial data, 1 on the left boundary, 2 on the
    right boundary.  ``left_on_boundary``/``right_on_boundary`` say whether the end nodes lie
    on the region's boundary (then the next row has no node there).
    """

    x: np.ndarray
    y: np.ndarray
    p: np.ndarray
    psi: np.ndarray
    n0: int
    kind: np.ndarray
    left_on_boundary: bool = False
    right_on_boundary: bool = False

    def __len__(self):
        return int(self.x.shape[0])

    def node(self, k):
        return (float(self.x[k]), float(self.y[k]), float(self.p[k]), float(self.psi[k]))


@dataclass
class Net:
    """The nodes of one region, stored flat generation after generation.

    ``row_start[m]:row_start[m + 1]`` are the nodes of generation ``m``, whose ``n`` indices are
    ``row_n0[m], row_n0[m] + 2, ...``; ``kind`` is 0 for interior or initial-data nodes, 1 on
    the left boundary, 2 on the right one.  ``stats`` holds what is derived from the nodes and
    worth keeping while the solve runs (the triangles shared by every reader of the net).
    """

    x: np.ndarray = field(repr=False)
    y: np.ndarray = field(repr=False)
    p: np.ndarray = field(repr=False)
    psi: np.ndarray = field(repr=False)
    kind: np.ndarray = field(repr=False)
    row_start: np.ndarray = field(repr=False)
    row_n0: np.ndarray = field(repr=False)
    row_left_on: np.ndarray = field(repr=False)
    row_right_on: np.ndarray = field(repr=False)
    orientation: tuple = (-1.0, -1.0)
    name: str = "region"
    stopped_by: str = ""
    stats: dict = field(default_factory=dict)
    #: ``(where, point)`` of the fold that ended a march with ``keep_before_fold`` (``stopped_by == "fold"``)
    folded_at: tuple = None

    @classmethod
    def from_rows(cls, rows, orientation, name="region", stopped_by=""):
        """A net from a list of :class:`Row` (nets built outside :func:`march`, e.g. in tests)."""
        counts = [len(r) for r in rows]
        return cls(
            np.concatenate([r.x for r in rows]).astype(float), np.concatenate([r.y for r in rows]).astype(float),
            np.concatenate([r.p for r in rows]).astype(float), np.concatenate([r.psi for r in rows]).astype(float),
            np.concatenate([r.kind for r in rows]).astype(np.int8),
            np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
            np.array([r.n0 for r in rows], dtype=np.int64),
            np.array([r.left_on_boundary for r in rows], dtype=bool),
            np.array([r.right_on_boundary for r in rows], dtype=bool),
            orientation=tuple(orientation), name=name, stopped_by=stopped_by)

    @property
    def node_count(self) -> int:
        return int(self.x.size)

    @property
    def generations(self) -> int:
        return int(self.row_n0.size)

    @property
    def rows(self):
        """The generations as :class:`Row` views (for inspection; the arrays are shared)."""
        out = []
        for m in range(self.generations):
            s = slice(int(self.row_start[m]), int(self.row_start[m + 1]))
            out.append(Row(self.x[s], self.y[s], self.p[s], self.psi[s], int(self.row_n0[m]), self.kind[s],
                           bool(self.row_left_on[m]), bool(self.row_right_on[m])))
        return out

    def flat(self):
        """All nodes as flat arrays: dict with ``x, y, p, psi, m, n, a, b, kind``.

        ``a = (n - m)/2`` and ``b = (n + m)/2`` are the alpha- and beta-line indices.
        """
        counts = np.diff(self.row_start)
        m = np.repeat(np.arange(self.generations, dtype=np.int64), counts)
        n = np.repeat(self.row_n0, counts) + 2 * (np.arange(self.node_count) - np.repeat(self.row_start[:-1], counts))
        return {"x": self.x, "y": self.y, "p": self.p, "psi": self.psi, "m": m, "n": n, "kind": self.kind,
                "a": (n - m) // 2, "b": (n + m) // 2}

    def triangles(self):
        """The net's triangles and their neighbours (see :func:`granflow.net._mesh.net_triangles`).

        Returns ``(tri, nbr)``: ``tri[t]`` the three nodes of triangle ``t``, ``nbr[t, k]`` the
        triangle across the edge opposite its ``k``-th node (-1 at the net's edge).
        """
        cached = self.stats.get("triangles")
        if cached is None:
            tri = kernels.net_triangles(self.x, self.y, self.row_start, self.row_n0)
            cached = (tri, kernels.triangle_neighbours(tri, self.node_count))
            self.stats["triangles"] = cached
        return cached


    def release(self):
        """Drop the cached triangles (they are rebuilt on demand): memory stays a few arrays per node."""
        self.stats.pop("triangles", None)


class CauchyData:
    """Validated Cauchy data and the orientation of the net that marches from them.

    A curve carries Cauchy data when both characteristics through each of its points leave it
    toward the side where the solution is wanted (``downstream``, any vector pointing to that
    side).  Each family's downstream sign is fixed here; the point order is reversed if needed
    so that the alpha characteristic of a point meets the beta characteristic of the next one
    downstream (the net's "left" end is then the first point).  A curve that is characteristic
    anywhere (a characteristic meets it at less than ``min_angle`` radians or returns upstream)
    raises :class:`~granflow.errors.CharacteristicCurveError` naming that point.

    Attributes
    ----------
    x, y, p, psi : ndarray
        The data in marching order.
    orientation : tuple of float
        ``(sigma_alpha, sigma_beta)`` for :func:`march`.
    reversed : bool
        True when the order was reversed (the first given point is then the net's right end).
    min_margin : float
        Smallest angle (radians) between the curve and a characteristic.

    ``tangent``, optional, is the curve's tangent ``(tx, ty)`` at each point where it is known
    exactly (any length, either sense); by default it is taken from the points.
    """

    def __init__(self, law, x, y, p, psi, downstream, min_angle=1e-6, where="initial data", tangent=None):
        x, y, p, psi = (np.asarray(v, dtype=float) for v in (x, y, p, psi))
        if x.size < 2:
            raise ParameterError("resolution", "initial data need at least two points")
        # The curve's own tangent where it is known (an arc); else from the points, which at an
        # end is the last chord's direction, off by half its turn: that would move the test of a
        # nearly characteristic curve with the resolution.
        tx, ty = (np.gradient(x), np.gradient(y)) if tangent is None else (np.asarray(t, dtype=float) for t in tangent)
        norm = np.hypot(tx, ty)
        if np.any(norm == 0.0):
            raise ParameterError("initial data", "repeated points on the data curve")
        tx, ty = tx / norm, ty / norm
        nx, ny = -ty, tx
        flip = nx * downstream[0] + ny * downstream[1] < 0.0
        nx, ny = np.where(flip, -nx, nx), np.where(flip, -ny, ny)
        eps = law.eps
        e_a = (np.cos(psi - eps), np.sin(psi - eps))
        e_b = (np.cos(psi + eps), np.sin(psi + eps))
        # Each family's downstream sign from the first point, where it leaves the curve.
        sig_a = 1.0 if e_a[0][0] * nx[0] + e_a[1][0] * ny[0] > 0.0 else -1.0
        sig_b = 1.0 if e_b[0][0] * nx[0] + e_b[1][0] * ny[0] > 0.0 else -1.0
        # Sine of the angle from the curve to each downstream characteristic (> 0: leaves downstream).
        margin_a = sig_a * (e_a[0] * nx + e_a[1] * ny)
        margin_b = sig_b * (e_b[0] * nx + e_b[1] * ny)
        margin = np.minimum(margin_a, margin_b)
        bad = margin < np.sin(min_angle)
        if np.any(bad):
            k = int(np.argmax(bad))
            family = "alpha" if margin_a[k] < margin_b[k] else "beta"
            raise CharacteristicCurveError(
                f"the data curve is characteristic: the {family} characteristic does not leave it "
                f"(angle {np.degrees(np.arcsin(np.clip(margin[k], -1, 1))):.3g} deg)",
                where,
                (x[k], y[k]),
            )
        # The alpha characteristic from a point and the beta one from its successor meet
        # downstream only if alpha leans further toward increasing index than beta does:
        # (d_a.t)/(d_a.n) > (d_b.t)/(d_b.n).  Otherwise the points are taken in reverse order.
        lean_a = sig_a * (e_a[0][0] * tx[0] + e_a[1][0] * ty[0]) / margin_a[0]
        lean_b = sig_b * (e_b[0][0] * tx[0] + e_b[1][0] * ty[0]) / margin_b[0]
        self.reversed = bool(lean_a < lean_b)
        order = slice(None, None, -1) if self.reversed else slice(None)
        self.x, self.y, self.p, self.psi = x[order], y[order], p[order], psi[order]
        self.orientation = (sig_a, sig_b)
        self.min_margin = float(np.min(np.arcsin(np.clip(margin, -1.0, 1.0))))

    def row(self, first_on_boundary=False, last_on_boundary=False):
        kind = np.zeros(self.x.size, dtype=np.int8)
        return Row(self.x.copy(), self.y.copy(), self.p.copy(), self.psi.copy(), 0, kind,
                   first_on_boundary, last_on_boundary)


_STOP_REASONS = {_codes.STOP_MAX_GENERATIONS: "max_generations",
                 _codes.STOP_EXHAUSTED: "domain of determinacy exhausted",
                 _codes.STOP_OUTLET: "outlet"}


_TRIM = {None: 0, "right": 1, "left": 2}


def march(law, orientation, first_row, left=None, right=None, stop_below=None, max_generations=100000,
          name="region", tol=unitprocess.DEFAULT_TOL, max_iter=unitprocess.DEFAULT_MAX_ITER, keep_before_fold=False,
          stop_at_fold=False, trim_fold=None):
    """March a region generation by generation from ``first_row`` (compiled: :func:`granflow.net._march.march_region`).

    Parameters
    ----------
    law : CoulombLaw
    orientation : tuple of float
        ``(sigma_alpha, sigma_beta)`` (see :mod:`granflow.net.unitprocess`).
    first_row : Row
        Generation 0 (Cauchy data, or the single common node of Goursat data).
    left, right : LineBoundary, CharacteristicBoundary, PrescribedBoundary, DiscontinuityBoundary, ChainBoundary or None
        The boundaries at the two ends of each row.
    stop_below : float, optional
        End the march after the second consecutive row lying entirely below ``x = stop_below``
        (with a discontinuity boundary, once its line has also ended or passed below); recorded
        as ``"outlet"``.  (A wall or axis has a node every other generation: the triangles of the
        last two rows cover the level beside it only once both lie below it.)
    max_generations : int
        Hard limit; reaching it ends the march with reason ``"max_generations"``.
    keep_before_fold : bool
        When the characteristics of one family cross after the region's discontinuity line has
        ended on a wall or the axis, return the complete generations before the fold instead of
        raising (``stopped_by = "fold"``, ``folded_at = (where, point)``).  The net beyond its
        line's end lies below the next vertex, where the next line bounds it: what the next
        region reads of it is checked there (a point outside the net is an error naming the fold).
    stop_at_fold : bool
        At any crossing of the characteristics of one family, return the complete generations
        before it (``stopped_by = "fold"``, ``folded_at = (where, point)``) instead of raising:
        for locating where a discontinuity must start (:func:`granflow.net.cusp.fold_cusp`).
    trim_fold : {None, "right", "left"}
        Where the characteristics cross, end (``"right"``) or start (``"left"``) that generation
        there: the node and those to its right (left) are left out, with that end's boundary
        node, so that the net's right (left) edge follows the fold.  Marched from data across a
        cusp, the net is then one sheet of the folded field, up to its own fold: the plus side
        of the discontinuity born at the cusp (which lies before that fold), or the minus side's
        undisturbed field (:mod:`granflow.net.cusp`).

    Returns
    -------
    Net

    Raises
    ------
    CrossingCharacteristicsError, ConvergenceError, CharacteristicCurveError
        With the region, generation, boundary and point where the march failed.
    """
    if trim_fold not in _TRIM:
        raise ValueError(f"trim_fold must be None, 'right' or 'left', got {trim_fold!r}")
    code = _Encoding()
    for side, boundary in ((0, left), (1, right)):
        if boundary is not None:
            code.add(side, boundary)
    seg_side, seg_kind, seg_mlast, seg_par, prescribed = code.arrays()
    line = code.line
    line_first, ends, plus_arrays, plus_same = _line_arrays(line)
    row = first_row
    result = kernels.march_region(
        law.kernel_parameters(), float(orientation[0]), float(orientation[1]),
        np.ascontiguousarray(row.x, dtype=float), np.ascontiguousarray(row.y, dtype=float),
        np.ascontiguousarray(row.p, dtype=float), np.ascontiguousarray(row.psi, dtype=float),
        bool(row.left_on_boundary), bool(row.right_on_boundary),
        seg_side, seg_kind, seg_mlast, seg_par, prescribed, line_first, ends, *plus_arrays, plus_same,
        math.nan if stop_below is None else float(stop_below), int(max_generations), _TRIM[trim_fold], float(tol),
        int(max_iter))
    (status, err_m, err_side, err_x, err_y, stopped, x, y, p, psi, kind, row_start, row_n0, row_lon, row_ron,
     line_nodes, line_end, line_alpha) = result
    if status != _codes.OK:
        return _failed(result, code, line, orientation, name, keep_before_fold, stop_at_fold)
    if line is not None:
        line._record(line_nodes, line_end, line_alpha)
    return Net(x, y, p, psi, kind, row_start, row_n0, row_lon, row_ron, orientation=tuple(orientation), name=name,
               stopped_by=_STOP_REASONS[stopped])


def _line_arrays(line):
    """What the compiled march reads of a discontinuity boundary (or of none): its first node
    (columns :data:`granflow.net._codes.LINE_COLUMNS`), its ends, its plus side's net and whether
    that net's families march with the same sign."""
    if line is None:
        empty = np.empty((0, 3), dtype=np.int32)
        return np.empty(0), np.empty((0, 5)), (np.empty(0), np.empty(0), np.empty(0), np.empty(0), empty, empty), True
    plus = line.plus
    tri, nbr = plus.triangles
    first = dict(line.nodes[0])
    first["chord_x"], first["chord_y"] = first["chord"]
    first["type_margin"] = math.nan
    line_first = np.array([first.get(c, 0.0) for c in _codes.LINE_COLUMNS], dtype=float)
    ends = np.array([[*point, *direction, float(end in line.through)] for end, point, direction in line.ends],
                    dtype=float).reshape(-1, 5)
    plus_arrays = (plus._px, plus._py, plus._v1, plus._v2, tri, nbr)
    return line_first, ends, plus_arrays, bool(line.plus_orientation[0] == line.plus_orientation[1])


def _failed(result, code, line, orientation, name, keep_before_fold, stop_at_fold=False):
    """The error of a failed march, raised; or, at a fold that :func:`march` keeps
    (``keep_before_fold`` after the line's end, ``stop_at_fold`` anywhere), the net of the
    generations completed before it."""
    status, err_m, err_side, err_x, err_y = result[:5]
    line_nodes, line_end, line_alpha = result[15:]
    if line is not None:  # keep the nodes computed before the failure (for the caller's diagnosis)
        line._record(line_nodes, line_end, line_alpha)
    where = f"{name}, generation {err_m}"
    if err_side in (0, 1):
        where += f", {_segment_name(code, err_side, err_m)}"
    error = unitprocess.error_for(status, where, (err_x, err_y))
    fold = isinstance(error, CrossingCharacteristicsError)
    if not (fold and (stop_at_fold or (keep_before_fold and line is not None and line.end_on in ("axis", "wall")))):
        raise error
    x, y, p, psi, kind, row_start, row_n0, row_lon, row_ron = result[6:15]
    keep = slice(0, int(row_start[-1]))  # the generations before the failing one (row_n0.size of them)
    return Net(x[keep].copy(), y[keep].copy(), p[keep].copy(), psi[keep].copy(), kind[keep].copy(),
               row_start.copy(), row_n0.copy(), row_lon.copy(), row_ron.copy(), orientation=tuple(orientation),
               name=name, stopped_by="fold", folded_at=(error.where, error.point))


def _segment_name(code, side, m):
    for k, s in enumerate(code.side):
        if s == side and (code.mlast[k] < 0 or m <= code.mlast[k]):
            return code.names[k]
    return "boundary"

