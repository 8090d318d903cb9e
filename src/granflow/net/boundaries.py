"""The boundaries of a region's net: what the march does at each end of a row.

* a *left* boundary receives a beta characteristic (the first node of the previous row is the
  beta neighbour), a *right* boundary an alpha characteristic;
* a :class:`LineBoundary` (wall, axis, loaded surface: a straight line with prescribed ``psi``),
  or a :class:`PolylineBoundary` (a curved one: a polyline, ``psi`` linear along each segment),
  keeps its ``n`` fixed, so its nodes appear in every other generation (the reflection of one
  family into the other);
* a :class:`PrescribedBoundary` supplies known nodes, one per generation (Goursat data on a
  characteristic, or the nodes of a centred fan, which is a degenerate characteristic);
* a :class:`CharacteristicBoundary` (a fully rough wall: a straight boundary that is itself a
  characteristic of the family it receives) gets a node every generation, placed on it
  a step downstream of the previous one, whose relation along the boundary gives its ``p``
  (Goursat data the march makes as it goes; the other family leaves the boundary into the net);
* no boundary: the row loses its end node, and the net ends on the characteristic through
  the last data point (the edge of the domain of determinacy);
* :class:`ChainBoundary` uses one boundary after another (a fan, then the loaded surface).

Each class encodes itself for the compiled march (``_encode``: a segment kind of
:mod:`granflow.net._codes` and its parameters; :class:`_Encoding` collects them).
"""

from __future__ import annotations

import math

import numpy as np

from . import _codes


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

    def _encode(self, code):
        return _codes.SEG_LINE, [*self.point, *self.direction, self.psi]


class PolylineBoundary:
    """A curved boundary with prescribed ``psi``: a polyline whose ``psi`` is linear along each
    segment (a curved wall, say, sampled at many points with its ``psi`` there).

    It is marched like a :class:`LineBoundary` (a node every other generation, where the
    arriving characteristic meets it; :func:`granflow.net._nodes.polyline_node`), the node's
    ``psi`` the boundary's at that point.  (The stress march only: the velocity march's slip
    condition, :class:`granflow.net.velocity.SlipBoundary`, is along a straight wall.)

    Parameters
    ----------
    x, y, psi : array_like
        The vertices in order along the boundary and ``psi`` at each.
    name : str
    """

    def __init__(self, x, y, psi, name="boundary"):
        self.x, self.y, self.psi = (np.asarray(v, dtype=float) for v in (x, y, psi))
        if self.x.size < 2 or not (self.x.shape == self.y.shape == self.psi.shape):
            raise ValueError("a polyline boundary needs at least two vertices, each with x, y and psi")
        self.name = name

    def _encode(self, code):
        first = code.add_prescribed(np.column_stack([self.x, self.y, np.zeros_like(self.x), self.psi]))
        return _codes.SEG_POLYLINE, [first, len(self.x)]


class CharacteristicBoundary:
    """A straight boundary with prescribed ``psi`` that is a characteristic of the family it receives.

    A fully rough wall (``phi_w >= phi``) has ``psi_w = theta_w + eps``: the wall is an alpha
    line (the traction ratio on it is ``tan(phi)``: the material shears along it), so no alpha
    characteristic arrives at it.  Instead the wall
    carries Goursat data: each generation gets one wall node, ``step`` down the wall from the
    previous one, with ``psi = psi_w`` and ``p`` from the alpha relation along the wall from the
    previous wall node (``dp = S_alpha ds``, ``psi`` being constant); the beta lines leave the
    wall into the net (:func:`granflow.net._nodes.characteristic_node`).  Where the alpha line of
    the node next to the boundary reaches it before the beta line of the boundary's last node
    meets that alpha line (a Goursat node would put the next node behind the boundary), the
    alpha lines arrive at the boundary, which is their envelope there, and the node is the
    arriving line's ordinary boundary node.  The boundary continues from its own previous node
    only, and ends (the rows then lose that end) after its first node below ``x = end_below``.

    Parameters
    ----------
    point : tuple of float
        A point of the boundary (the region's vertex).
    psi : float
        The boundary value of ``psi``; the boundary's direction is the characteristic's,
        ``sigma (cos(psi -+ eps), sin(psi -+ eps))`` (the caller checks that it is the wall's).
    step : float
        Distance between consecutive boundary nodes, > 0.
    end_below : float, optional
        The level below which the boundary ends (none: it never ends; the march's
        ``max_generations`` or ``stop_below`` ends the net).
    """

    def __init__(self, point, psi, step, end_below=None, name="boundary"):
        if not step > 0.0:
            raise ValueError(f"a characteristic boundary needs a step > 0, got {step!r}")
        self.point = (float(point[0]), float(point[1]))
        self.psi = float(psi)
        self.step = float(step)
        self.end_below = -math.inf if end_below is None else float(end_below)
        self.name = name

    def _encode(self, code):
        return _codes.SEG_CHARACTERISTIC, [*self.point, self.psi, self.step, self.end_below]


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

    def _encode(self, code):
        first = code.add_prescribed(np.column_stack([self.x, self.y, self.p, self.psi]))
        return _codes.SEG_PRESCRIBED, [first, len(self.x), self.m_start, float(self.last_on_boundary), 0.0]


class ChainBoundary:
    """Boundaries used one after another: ``segments`` is a list of ``(boundary, m_last)``.

    A segment serves generations up to ``m_last`` (``None`` for the last segment: no limit);
    ``boundary`` may be ``None`` (no boundary: the row loses that end).
    """

    def __init__(self, segments):
        self.segments = list(segments)
        self.name = "+".join(getattr(b, "name", "?") for b, _ in self.segments)


class DiscontinuityBoundary:
    """A stress discontinuity line that bounds a region on its downstream (minus) side.

    Each line node is computed by the discontinuity unit process (:func:`granflow.net._line.line_node`)
    from the previous line node and the minus-side characteristic arriving from the region (beta
    at a left boundary, alpha at a right one), with the plus-side values read from the upstream
    region (one triangle of its net for each node's Newton solve).  When the chord to a new node
    crosses one of ``ends`` (the boundaries where the line may end: axis, wall, outlet level) the
    node is recomputed exactly on that boundary and the line ends; from then on the region's row
    loses that end (the region ends one characteristic past the line's end).  Every node is
    type-checked: spacelike for the upstream state, timelike for the downstream one.

    Parameters
    ----------
    plus : TriangulatedField
        The upstream region's ``(p, psi)``.
    first : dict
        The first line node (keys ``x, y, p_minus, psi_minus, eta, p_plus, psi_plus, chord``).
    ends : list of (name, point, direction)
    plus_orientation : tuple
        Orientation of the upstream net, for the type check of each node.
    name : str
    through : tuple of str
        Names of ``ends`` the line passes through instead of ending there (the outlet section): a
        node is solved on it and the line goes on, so that the region's net covers that level up
        to the line (the characteristic from a line's end can run above it, leaving the level
        beside the line's end outside the net); the line's nodes are kept up to that one, which
        is its end (``end_on`` its name); those beyond it, the region's boundary nodes below
        that level, are ``beyond``.
    """

    def __init__(self, plus, first, ends, plus_orientation, name="line", through=()):
        self.plus = plus
        self.nodes = [dict(first)]
        self.ends = list(ends)
        self.through = tuple(through)
        self.beyond = []
        self.plus_orientation = plus_orientation
        self.name = name
        self.end_on = None
        self.family = None
        self.min_margin = math.inf
        #: How many times finer than the resolution the seed of the region below was (set by the
        #: caller that refined it).
        self.seed_refinement = 1

    def _record(self, table, end, alpha):
        """Keep the nodes the march computed (rows of :data:`granflow.net._codes.LINE_COLUMNS`)."""
        columns = _codes.LINE_COLUMNS
        for row in table[1:]:
            node = dict(zip(columns, row.tolist()))
            node["chord"] = (node.pop("chord_x"), node.pop("chord_y"))
            self.nodes.append(node)
        if len(table) > 1:
            self.family = "alpha" if alpha else "beta"
        self.end_on = self.ends[end][0] if end >= 0 else None
        for name, point, direction in self.ends:
            if name not in self.through:
                continue
            # the node solved on a level passed through (on it to round-off) ends the line there
            on = [k for k, node in enumerate(self.nodes)
                  if abs(direction[0] * (node["y"] - point[1]) - direction[1] * (node["x"] - point[0]))
                  <= 1e-12 * max(1.0, abs(point[0]), abs(point[1]))]
            if on:
                self.beyond = self.nodes[on[0] + 1:]
                del self.nodes[on[0] + 1:]
                self.end_on = name
        if len(self.nodes) > 1:
            self.min_margin = float(min(node["type_margin"] for node in self.nodes[1:]))

    def arrays(self):
        """The line's nodes as arrays: ``x, y, eta, p_plus, psi_plus, p_minus, psi_minus``."""
        from ..physics import reduce_eta

        keys = ("x", "y", "p_plus", "psi_plus", "p_minus", "psi_minus")
        out = {k: np.array([n[k] for n in self.nodes], dtype=float) for k in keys}
        out["eta"] = np.array([reduce_eta(n["eta"]) for n in self.nodes], dtype=float)
        return out


class _Encoding:
    """Boundaries of one march as the arrays :func:`granflow.net._march.march_region` reads."""

    def __init__(self):
        self.side, self.kind, self.mlast, self.par, self.names = [], [], [], [], []
        self.prescribed = [np.empty((0, 4))]
        self.count = 0
        self.line = None

    def add_prescribed(self, nodes):
        first = self.count
        self.prescribed.append(nodes)
        self.count += len(nodes)
        return first

    def add(self, side, boundary):
        segments = boundary.segments if isinstance(boundary, ChainBoundary) else [(boundary, None)]
        for item, m_last in segments:
            if item is None:
                kind, par = _codes.SEG_NONE, []
            elif isinstance(item, DiscontinuityBoundary):
                if self.line is not None:
                    raise ValueError("a region has at most one discontinuity boundary")
                self.line = item
                kind, par = _codes.SEG_DISCONTINUITY, []
            else:
                kind, par = item._encode(self)
            self.side.append(side)
            self.kind.append(kind)
            self.mlast.append(-1 if m_last is None else int(m_last))
            self.par.append(list(par) + [0.0] * (5 - len(par)))
            self.names.append(getattr(item, "name", "none"))

    def arrays(self):
        return (np.asarray(self.side, dtype=np.int64), np.asarray(self.kind, dtype=np.int64),
                np.asarray(self.mlast, dtype=np.int64), np.asarray(self.par, dtype=float).reshape(-1, 5),
                np.ascontiguousarray(np.concatenate(self.prescribed)))
