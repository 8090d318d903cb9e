"""The characteristic net of one region and its march, generation by generation.

Index space.  Every node lies on one alpha line ``a`` and one beta line ``b``.  Moving
downstream along an alpha line ``b`` grows by one, along a beta line ``a`` falls by one, so a
node ``(a, b)`` is built from its alpha neighbour ``(a, b - 1)`` and its beta neighbour
``(a + 1, b)``.  The net is stored by *generations* ``m = b - a`` (as gas-dynamics
method-of-characteristics codes store it by generations from the initial data line): row ``m``
holds the nodes ``n = a + b = n0, n0 + 2, ...``; its interior nodes come from consecutive
pairs of row ``m - 1`` (vectorised over the row), and each end of the row is handled by the
region's boundary on that side:

* a *left* boundary receives a beta characteristic (the first node of the previous row is the
  beta neighbour), a *right* boundary an alpha characteristic;
* a :class:`LineBoundary` (wall, axis, loaded surface: a straight line with prescribed ``psi``)
  keeps its ``n`` fixed, so its nodes appear in every other generation (the reflection of one
  family into the other);
* a :class:`PrescribedBoundary` supplies known nodes, one per generation (Goursat data on a
  characteristic, or the nodes of a centred fan, which is a degenerate characteristic);
* no boundary: the row loses its end node, and the net ends on the characteristic through
  the last data point (the edge of the domain of determinacy);
* :class:`ChainBoundary` uses one boundary after another (a fan, then the loaded surface).

The marcher knows nothing of hoppers: a region is its initial row, its orientation, its two
boundaries and a stopping rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import unitprocess
from .errors import CharacteristicCurveError, ParameterError

LEFT, RIGHT = "left", "right"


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


class LineBoundary:
    """A straight boundary on which ``psi`` is prescribed: wall with friction, axis, loaded surface.

    Parameters
    ----------
    point, direction : tuple of float
        A point of the line and a direction along it (normalised here).
    psi : float
        The boundary value of ``psi`` (continuous with the net's ``psi``; see
        :func:`granflow.physics.wall_psi`).
    name : str
        Used in error messages and outputs (``wall``, ``axis`` ...).
    """

    def __init__(self, point, direction, psi, name="boundary"):
        d = np.asarray(direction, dtype=float)
        self.point = (float(point[0]), float(point[1]))
        self.direction = tuple(d / np.hypot(*d))
        self.psi = float(psi)
        self.name = name

    def next_node(self, side, m, nbr, nbr_on_boundary, law, orientation, where):
        if nbr_on_boundary:
            return None
        family = "beta" if side == LEFT else "alpha"
        node = unitprocess.boundary_node(
            law, orientation, nbr, family, self.point, self.direction, self.psi, where=f"{where}, {self.name}"
        )
        return node, True


class PrescribedBoundary:
    """Known nodes entering the net at one end of each row, one per generation.

    ``nodes[k]`` is the node of generation ``m_start + k``.  ``last_on_boundary`` says whether
    the last prescribed node lies on the boundary that takes over after it (the centre of a fan
    lies on the surface that bounds the region beyond it).
    """

    def __init__(self, x, y, p, psi, m_start=1, last_on_boundary=False, name="prescribed"):
        self.x, self.y, self.p, self.psi = (np.asarray(v, dtype=float) for v in (x, y, p, psi))
        self.m_start = int(m_start)
        self.last_on_boundary = bool(last_on_boundary)
        self.name = name

    @property
    def m_end(self):
        return self.m_start + len(self.x) - 1

    def next_node(self, side, m, nbr, nbr_on_boundary, law, orientation, where):
        k = m - self.m_start
        if 0 <= k < len(self.x):
            node = (float(self.x[k]), float(self.y[k]), float(self.p[k]), float(self.psi[k]))
            on_boundary = self.last_on_boundary and k == len(self.x) - 1
            return node, on_boundary
        return None


class ChainBoundary:
    """Boundaries used one after another: ``segments`` is a list of ``(boundary, m_last)``.

    A segment serves generations up to ``m_last`` (``None`` for the last segment: no limit).
    """

    def __init__(self, segments):
        self.segments = list(segments)
        self.name = "+".join(getattr(b, "name", "?") for b, _ in self.segments)

    def next_node(self, side, m, nbr, nbr_on_boundary, law, orientation, where):
        for boundary, m_last in self.segments:
            if m_last is None or m <= m_last:
                if boundary is None:
                    return None
                return boundary.next_node(side, m, nbr, nbr_on_boundary, law, orientation, where)
        return None


@dataclass
class Net:
    """The nodes of one region, by generation, with the orientation used to march them.

    ``stats`` holds what is derived from the nodes and worth keeping while the solve runs
    (the Delaunay triangulation shared by every reader of the net).
    """

    rows: list = field(repr=False)
    orientation: tuple
    name: str = "region"
    stopped_by: str = ""
    stats: dict = field(default_factory=dict)

    @property
    def node_count(self) -> int:
        return sum(len(r) for r in self.rows)

    def flat(self):
        """All nodes as flat arrays: dict with ``x, y, p, psi, m, n, a, b, kind``.

        ``a = (n - m)/2`` and ``b = (n + m)/2`` are the alpha- and beta-line indices.
        """
        parts = {k: [] for k in ("x", "y", "p", "psi", "m", "n", "kind")}
        for m, row in enumerate(self.rows):
            count = len(row)
            parts["x"].append(row.x)
            parts["y"].append(row.y)
            parts["p"].append(row.p)
            parts["psi"].append(row.psi)
            parts["m"].append(np.full(count, m, dtype=np.int64))
            parts["n"].append(row.n0 + 2 * np.arange(count, dtype=np.int64))
            parts["kind"].append(row.kind)
        out = {k: np.concatenate(v) if v else np.empty(0) for k, v in parts.items()}
        out["a"] = (out["n"] - out["m"]) // 2
        out["b"] = (out["n"] + out["m"]) // 2
        return out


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
    """

    def __init__(self, law, x, y, p, psi, downstream, min_angle=1e-6, where="initial data"):
        x, y, p, psi = (np.asarray(v, dtype=float) for v in (x, y, p, psi))
        if x.size < 2:
            raise ParameterError("resolution", "initial data need at least two points")
        tx, ty = np.gradient(x), np.gradient(y)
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


def march(law, orientation, first_row, left=None, right=None, stop=None, max_generations=100000,
          name="region", tol=unitprocess.DEFAULT_TOL):
    """March a region generation by generation from ``first_row``.

    Parameters
    ----------
    law : CoulombLaw
    orientation : tuple of float
        ``(sigma_alpha, sigma_beta)`` (see :mod:`granflow.unitprocess`).
    first_row : Row
        Generation 0 (Cauchy data, or the single common node of Goursat data).
    left, right : boundary object or None
        ``next_node(side, m, nbr, nbr_on_boundary, law, orientation, where)`` returns
        ``((x, y, p, psi), on_boundary)`` or ``None`` for no node at that end of row ``m``.
    stop : callable, optional
        ``stop(row) -> str or None``; a non-empty string ends the march after that row and is
        recorded as the reason.
    max_generations : int
        Hard limit; reaching it ends the march with reason ``"max_generations"``.

    Returns
    -------
    Net
    """
    rows = [first_row]
    stopped_by = "max_generations"
    for m in range(1, max_generations + 1):
        prev = rows[-1]
        where = f"{name}, generation {m}"
        pieces_x, pieces_y, pieces_p, pieces_psi, kinds = [], [], [], [], []
        n0 = prev.n0 + 1
        left_on = right_on = False
        if left is not None and len(prev) > 0:
            got = left.next_node(LEFT, m, prev.node(0), prev.left_on_boundary, law, orientation, where)
            if got is not None:
                (xl, yl, pl, psil), left_on = got
                pieces_x.append([xl]); pieces_y.append([yl]); pieces_p.append([pl]); pieces_psi.append([psil])
                kinds.append([1])
                n0 = prev.n0 - 1
        if len(prev) >= 2:
            a = (prev.x[:-1], prev.y[:-1], prev.p[:-1], prev.psi[:-1])
            b = (prev.x[1:], prev.y[1:], prev.p[1:], prev.psi[1:])
            xc, yc, pc, psic = unitprocess.interior_nodes(law, orientation, a, b, tol=tol, where=where)
            pieces_x.append(xc); pieces_y.append(yc); pieces_p.append(pc); pieces_psi.append(psic)
            kinds.append(np.zeros(xc.size, dtype=np.int8))
        if right is not None and len(prev) > 0:
            got = right.next_node(RIGHT, m, prev.node(len(prev) - 1), prev.right_on_boundary, law, orientation, where)
            if got is not None:
                (xr, yr, pr, psir), right_on = got
                pieces_x.append([xr]); pieces_y.append([yr]); pieces_p.append([pr]); pieces_psi.append([psir])
                kinds.append([2])
        if not pieces_x:
            stopped_by = "domain of determinacy exhausted"
            break
        row = Row(
            np.concatenate(pieces_x).astype(float),
            np.concatenate(pieces_y).astype(float),
            np.concatenate(pieces_p).astype(float),
            np.concatenate(pieces_psi).astype(float),
            n0,
            np.concatenate(kinds).astype(np.int8),
            left_on,
            right_on,
        )
        if len(row) == 0:
            stopped_by = "domain of determinacy exhausted"
            break
        rows.append(row)
        if stop is not None:
            reason = stop(row)
            if reason:
                stopped_by = reason
                break
    return Net(rows=rows, orientation=orientation, name=name, stopped_by=stopped_by)


class PlusSide:
    """The plus-side (upstream) values of a discontinuity, read from the upstream region's net.

    Wraps an interpolator of the upstream net (:class:`~granflow.interpolate.TriangulatedField`)
    and keeps one interpolation cell per line node.
    """

    def __init__(self, interpolator):
        self.interpolator = interpolator
        self.guess = None
        self.stencil = None

    def begin(self):
        """Start a new line node: the next point chooses the stencil, later ones keep it.

        Within one node's Newton iteration the plus side is then one smooth polynomial, so that
        finite-difference derivatives never straddle a change of stencil.
        """
        self.stencil = None

    def __call__(self, x, y):
        p, psi, self.guess, self.stencil = self.interpolator.p_psi(x, y, self.guess, self.stencil)
        return p, psi


class DiscontinuityBoundary:
    """A stress discontinuity line that bounds a region on its downstream (minus) side.

    Each line node is computed by :func:`granflow.unitprocess.line_node` from the previous line
    node and the minus-side characteristic arriving from the region (beta at a left boundary,
    alpha at a right one), with the plus-side values read from the upstream region.  When the
    chord to a new node crosses one of ``ends`` (the boundaries where the line may end: axis,
    wall, outlet level) the node is recomputed exactly on that boundary and the line ends; from
    then on the region's row loses that end (the region ends one characteristic past the line's
    end).

    Parameters
    ----------
    plus : callable
        ``plus(x, y) -> (p+, psi+)``.
    first : dict
        The first line node (keys of :func:`~granflow.unitprocess.line_node`'s result).
    ends : list of (name, point, direction)
    plus_orientation : tuple
        Orientation of the upstream net, for the type check of each node.
    name : str
    """

    def __init__(self, plus, first, ends, plus_orientation, name="line"):
        self.plus = plus
        self.nodes = [dict(first)]
        self.ends = list(ends)
        self.plus_orientation = plus_orientation
        self.name = name
        self.end_on = None
        self.family = None
        self.min_margin = math.inf

    def _crossing(self, d, r):
        """The first end line crossed by the chord d -> r, with its parameter along the chord."""
        best = None
        for name, point, direction in self.ends:
            sd = direction[0] * (d[1] - point[1]) - direction[1] * (d[0] - point[0])
            sr = direction[0] * (r[1] - point[1]) - direction[1] * (r[0] - point[0])
            if sd == 0.0 or sd * sr > 0.0:
                continue
            t = sd / (sd - sr)
            if best is None or t < best[0]:
                best = (t, name, point, direction)
        return best

    def next_node(self, side, m, nbr, nbr_on_boundary, law, orientation, where):
        if self.end_on is not None or nbr_on_boundary:
            return None
        family = "beta" if side == LEFT else "alpha"
        self.family = family
        d = self.nodes[-1]
        prev = (d["x"], d["y"], d["p_minus"], d["psi_minus"])
        here = f"{where}, {self.name}"
        self.plus.begin()
        node = unitprocess.line_node(law, orientation, family, prev, d["eta"], d["chord"], nbr, self.plus,
                                     (d["eta"], d["psi_minus"]), where=here)
        crossing = self._crossing((d["x"], d["y"]), (node["x"], node["y"]))
        if crossing is not None:
            # The line ends between D and the new node: its last node is solved exactly on the
            # boundary it meets, and the region's row loses this end from then on.
            _, name, point, direction = crossing
            self.plus.begin()
            node = unitprocess.line_node(law, orientation, family, prev, d["eta"], d["chord"], nbr, self.plus,
                                         (d["eta"], d["psi_minus"]), end_line=(point, direction), where=here)
            self.end_on = name
        self._check_type(node, law, orientation, here)
        self.nodes.append(node)
        return (node["x"], node["y"], node["p_minus"], node["psi_minus"]), True

    def _check_type(self, node, law, orientation, where):
        from .physics import type_margin

        zeta = node["eta"] + 0.5 * math.pi
        up = type_margin(zeta, node["psi_plus"], law.phi, self.plus_orientation[0] == self.plus_orientation[1])
        down = -type_margin(zeta, node["psi_minus"], law.phi, orientation[0] == orientation[1])
        margin = min(up, down)
        node["type_margin"] = margin
        self.min_margin = min(self.min_margin, margin)
        if margin <= 0.0:
            raise CharacteristicCurveError(
                "the discontinuity line has become tangent to a characteristic "
                f"(type margin {math.degrees(margin):.3g} deg)", where, (node["x"], node["y"]))

    def arrays(self):
        """The line's nodes as arrays: ``x, y, eta, p_plus, psi_plus, p_minus, psi_minus``."""
        from .physics import reduce_eta

        keys = ("x", "y", "p_plus", "psi_plus", "p_minus", "psi_minus")
        out = {k: np.array([n[k] for n in self.nodes], dtype=float) for k in keys}
        out["eta"] = np.array([reduce_eta(n["eta"]) for n in self.nodes], dtype=float)
        return out
