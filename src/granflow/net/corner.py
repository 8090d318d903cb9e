"""The characteristic net of an exactly self-similar corner region, traced in the exact field.

Under a free surface the wall region below the top corner of a wedge hopper is exactly
self-similar about the corner: ``p = rho g r s(theta)``, ``psi = psi(theta)`` in the whole sector
between the wall and the first discontinuity, which is the straight ray ``theta = theta_line``
(:class:`granflow.exact.CornerField`: with no surcharge the Rankine state above is
proportional to the distance from the corner, and so is the region below).  Its characteristics are then
self-similar too: in polar coordinates about the corner a characteristic of direction ``chi``
obeys ``d ln r / d theta = cot(chi - theta)``, so every alpha line is ``ln r = c + A(theta)`` and
every beta line ``ln r = c + B(theta)`` with one function ``A`` and one ``B`` each
(``A(theta) = int cot(psi - eps - theta)``, ``B(theta) = int cot(psi + eps - theta)`` from the
wall).  An alpha line of label ``a`` and a beta line of label ``b`` meet where
``A(theta) - B(theta) = b - a``.

At a fully rough wall (``phi_w >= phi``) the corner field has a square-root layer at the wall
(``psi - psi_w ~ -sqrt(xi)``, ``xi`` the angle off the wall): the wall is the envelope of the
arriving alpha lines, which touch it tangentially.  A net marched node by node has to find where
an almost tangent alpha chord meets the wall, which is ill-conditioned (the wall node moves by
``~ 1/sqrt(xi)`` times the error of ``psi`` next to it), and the marched net folds there.  In
the variable ``t = sqrt(xi)`` the layer is regular (``A'(theta) ~ 1/t``, ``dA/dt`` finite), so
``A`` and ``B`` are integrated in ``t`` and the wall node of an alpha line is where its label
puts it, ``ln r = a + A(theta_wall)``: well-conditioned.

:func:`corner_region_net` builds the region's net with the same topology as
:func:`granflow.net.march` (generations, boundary nodes every other generation on the wall and
on the line, the line ending where it reaches another boundary and the rows then losing that
end), from the same seed, with every node placed on the exact characteristics and given the
exact ``(p, psi)``.  The line's nodes carry the plus-side state read from the upstream net and
the minus-side ``p`` that meets both jump conditions with it (eqs. 15-16, to round-off), with
the exact ``psi``.  It is valid only where the corner field is exact: a plane (wedge) hopper.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import NumericalError
from ..physics import nearest_uniform_jump, ray_line_parameter, type_margin
from .boundaries import DiscontinuityBoundary
from .region import Net

#: Points of the ``t = sqrt(xi)`` grid on which ``A`` and ``B`` are integrated (cubic splines).
GRID = 4001


class _Characteristics:
    """``A``, ``B`` and the inverse of ``A - B`` of a corner field, in ``t = sqrt(|theta - theta_wall|)``."""

    def __init__(self, corner_field, eps):
        cf = corner_field
        self.cf = cf
        self.sign = 1.0 if cf.theta_line > cf.theta_wall else -1.0
        self.t_line = math.sqrt(abs(cf.theta_line - cf.theta_wall))
        # denser near the wall, where psi turns fastest
        u = np.linspace(0.0, 1.0, GRID)
        t = self.t_line * u * (1.0 + u) / 2.0
        theta = cf.theta_wall + self.sign * t ** 2
        _, psi = cf.s_psi(theta)
        with np.errstate(divide="ignore", invalid="ignore"):
            da = 2.0 * t * self.sign / np.tan(psi - eps - theta)
            db = 2.0 * t * self.sign / np.tan(psi + eps - theta)
        # at the wall itself the alpha line is radial: dA/dt has a finite limit (extrapolated)
        if not np.isfinite(da[0]):
            da[0] = da[1] + (da[1] - da[2]) * (t[1] - t[0]) / (t[2] - t[1])
        if not (np.all(np.isfinite(da)) and np.all(np.isfinite(db))):
            raise NumericalError("a characteristic of the corner field turns radial inside the corner region",
                                 "corner region")
        from scipy.interpolate import CubicSpline  # (0.3 s to import: only a traced corner needs it)

        # The field itself as splines in t (the dense ODE output is slow to evaluate at every
        # node), on the grid and 100 more points crowding toward the wall, where the layer's
        # higher terms need them: largest error 4e-11 in s, 2e-10 in psi (1e-7 without them).
        near = self.t_line * np.geomspace(1e-10, 3e-3, 100)
        tf = np.union1d(t, near)
        s_f, psi_f = cf.s_psi(self.theta(tf))
        self._s_of_t = CubicSpline(tf, s_f)
        self._psi_of_t = CubicSpline(tf, psi_f)
        self.psi_t = self._psi_of_t.derivative()  # d psi / dt (finite at the wall)
        self.A = CubicSpline(t, da).antiderivative()
        self.B = CubicSpline(t, db).antiderivative()
        d = self.A(t) - self.B(t)
        step = np.diff(d)
        if not (np.all(step > 0.0) or np.all(step < 0.0)):
            raise NumericalError("the characteristics of the corner field meet twice inside the corner region",
                                 "corner region")
        self.t = t
        self.d = d
        order = slice(None) if step[0] > 0.0 else slice(None, None, -1)
        self._t_of_d = CubicSpline(d[order], t[order])
        self.A_wall, self.A_line = float(self.A(0.0)), float(self.A(self.t_line))
        self.B_wall, self.B_line = float(self.B(0.0)), float(self.B(self.t_line))
        self.d_lo, self.d_hi = float(min(d[0], d[-1])), float(max(d[0], d[-1]))

    def theta(self, t):
        return self.cf.theta_wall + self.sign * np.asarray(t) ** 2

    def field(self, t):
        """``(s, psi)`` of the corner field at ``t``."""
        return self._s_of_t(t), self._psi_of_t(t)

    def t_of(self, theta):
        return np.sqrt(np.abs(np.asarray(theta, dtype=float) - self.cf.theta_wall))

    def meet(self, a, b):
        """``t`` of the meeting point of alpha label ``a`` and beta label ``b`` (Newton-polished)."""
        target = np.asarray(b, dtype=float) - np.asarray(a, dtype=float)
        if np.any(target < self.d_lo - 1e-12) or np.any(target > self.d_hi + 1e-12):
            return None
        target = np.clip(target, self.d_lo, self.d_hi)
        t = np.clip(self._t_of_d(target), 0.0, self.t_line)
        dA, dB = self.A.derivative(), self.B.derivative()
        for _ in range(3):
            t = np.clip(t - (self.A(t) - self.B(t) - target) / (dA(t) - dB(t)), 0.0, self.t_line)
        return t


class _CornerLine:
    """The corner region's first discontinuity, the corner field's ray ``theta = theta_line``
    from the vertex: its nodes, where it ends, and its labels."""

    def __init__(self, law, corner_field, vertex, plus, plus_orientation, orientation, ends, name, line_name):
        self.law, self.cf, self.vertex, self.plus = law, corner_field, vertex, plus
        self.direction = (math.cos(corner_field.theta_line), math.sin(corner_field.theta_line))
        self.eta = corner_field.theta_line + 0.5 * math.pi
        self.same_plus = plus_orientation[0] == plus_orientation[1]
        self.same_minus = orientation[0] == orientation[1]
        self.name, self.line_name, self.ends = name, line_name, ends
        # where the straight line meets the first boundary in ``ends``
        self.reach, self.end_on = math.inf, None
        for k, (_, point, direction) in enumerate(ends):
            lam = ray_line_parameter(vertex, self.direction, point, direction)
            if lam is not None and 0.0 < lam < self.reach:
                self.reach, self.end_on = lam, k

    def node(self, r):
        """The line node at distance ``r`` from the vertex: the plus side read from the upstream
        net, ``psi-`` the corner field's and ``p-`` meeting both jump conditions (eqs. 15-16)."""
        law, cf = self.law, self.cf
        x, y = self.vertex[0] + r * self.direction[0], self.vertex[1] + r * self.direction[1]
        _, psi_m = cf.s_psi(cf.theta_line)
        psi_m = float(psi_m)
        p_plus, psi_plus = self.plus(x, y)
        eta, p_m, gap = nearest_uniform_jump(p_plus, psi_plus, psi_m, law.phi, self.eta)
        if gap > 1e-6:  # measured 1e-13: the ray is where the field meets the jump conditions
            raise NumericalError(f"the jump conditions of {self.line_name} do not hold on the corner field's ray "
                                 f"(its line is {math.degrees(math.asin(gap)):.3g} deg off)", self.name, (x, y))
        zeta = eta + 0.5 * math.pi
        margin = min(type_margin(zeta, psi_plus, law.phi, self.same_plus),
                     -type_margin(zeta, psi_m, law.phi, self.same_minus))
        if not margin > 0.0:
            raise NumericalError(f"{self.line_name} is not spacelike upstream and timelike downstream", self.name,
                                 (x, y))
        return {"x": x, "y": y, "p_minus": p_m, "psi_minus": psi_m, "eta": eta, "p_plus": p_plus,
                "psi_plus": psi_plus, "chord": self.direction, "type_margin": margin, "lam": math.nan,
                "mu": math.nan}


def _seed(ch, cf, vertex, data):
    """Distance ``r`` from the vertex, ``t`` and the characteristics' labels ``(a, b)`` of the seed's
    points (its ends lie on the line and on the wall)."""
    dx, dy = data.x - vertex[0], data.y - vertex[1]
    r = np.hypot(dx, dy)
    theta = np.arctan2(dy, dx)
    theta = theta + 2.0 * np.pi * np.round((cf.theta_wall - theta) / (2.0 * np.pi))
    t = ch.t_of(np.clip(theta, min(cf.theta_wall, cf.theta_line), max(cf.theta_wall, cf.theta_line)))
    t[0], t[-1] = ch.t_line, 0.0
    lr = np.log(r)
    return r, t, lr - ch.A(t), lr - ch.B(t)


def _next_labels(ch, corner, line, labels, left_on, right_on, line_ended):
    """The labels and kinds of the next generation's nodes: interior nodes from consecutive
    pairs, a line node on the left unless the previous row ended on the line (the line receives
    the beta line of the first node), a wall node on the right unless it ended on the wall (the
    wall receives the alpha line of the last node).  Returns ``(a, b, kind, line_node, line_ended)``."""
    a_prev, b_prev = labels
    a_new, b_new = list(a_prev[:-1]), list(b_prev[1:])
    kinds = [0] * len(a_new)
    node = None
    if not left_on and not line_ended:
        r_node = math.exp(b_prev[0] + ch.B_line)
        if r_node >= corner.reach:
            r_node = corner.reach
            line_ended = True
            line.end_on = corner.ends[corner.end_on][0]
        node = corner.node(r_node)
        a_new.insert(0, math.log(r_node) - ch.A_line)
        b_new.insert(0, math.log(r_node) - ch.B_line)
        kinds.insert(0, 1)
    if not right_on:
        a_new.append(a_prev[-1])
        b_new.append(a_prev[-1] + ch.A_wall - ch.B_wall)
        kinds.append(2)
    return np.array(a_new), np.array(b_new), np.array(kinds, dtype=np.int8), node, line_ended


def _place(ch, vertex, unit_weight, a, b, kind, where, point):
    """Nodes of labels ``(a, b)`` on the exact characteristics, with the exact state:
    ``(x, y, p, psi, t)``."""
    tt = np.empty(a.size)
    inner = kind == 0
    if np.any(inner):
        got = ch.meet(a[inner], b[inner])
        if got is None:
            raise NumericalError("the traced characteristics of the corner field leave the corner region", where,
                                 point)
        tt[inner] = got
    tt[kind == 1] = ch.t_line
    tt[kind == 2] = 0.0
    rr = np.exp(a + ch.A(tt))
    th = ch.theta(tt)
    s, psi = ch.field(tt)
    return vertex[0] + rr * np.cos(th), vertex[1] + rr * np.sin(th), unit_weight * rr * s, psi, tt


def _exact_psi_gradient(ch, net, t, vertex):
    """The exact grad psi = (d psi/d theta)/r e_theta at the nodes of parameter ``t``.

    psi is a function of the polar angle alone.  It serves the velocity march: the net's nodes
    crowd along the beta lines next to the envelope wall, where a least-squares fit of the node
    values degenerates.  On the wall d psi/d theta is infinite (the square-root layer), but its
    factor there is the normal velocity, which the wall condition makes zero, and the derivative
    along the wall is zero: the wall nodes get 0.
    """
    rr = np.hypot(net.x - vertex[0], net.y - vertex[1])
    on_wall = t == 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        dpsi = np.where(on_wall, 0.0, ch.psi_t(t) / (2.0 * np.where(on_wall, 1.0, t) * ch.sign))
    th = ch.theta(t)
    return -np.sin(th) * dpsi / rr, np.cos(th) * dpsi / rr


def corner_region_net(law, corner_field, vertex, data, plus, plus_orientation, ends, stop_below, name, line_name,
                      max_generations=2_000_000):
    """The net and the first discontinuity of the corner region, traced in the exact corner field.

    ``data`` is the region's seed (:class:`granflow.net.CauchyData`, its first point on the line,
    its last on the wall, as the march of the region would take them), ``plus`` the upstream
    region's field and ``ends`` the boundaries the line may end on (``(name, point, direction)``).
    Returns ``(net, line)``: a :class:`granflow.net.Net` and a
    :class:`granflow.net.DiscontinuityBoundary` holding the line's nodes, as
    :func:`granflow.net.march` would.
    """
    ch = _Characteristics(corner_field, law.eps)
    if data.reversed is False:
        raise NumericalError(f"the corner region {name} would need its line on the right", name, vertex)
    corner = _CornerLine(law, corner_field, vertex, plus, plus_orientation, data.orientation, ends, name, line_name)
    r, t, a_lab, b_lab = _seed(ch, corner_field, vertex, data)
    first = corner.node(r[0])
    first["type_margin"] = math.nan
    line = DiscontinuityBoundary(plus, first, ends, plus_orientation, name=line_name)
    s, psi0 = ch.field(t)
    x0, y0 = vertex[0] + r * np.cos(ch.theta(t)), vertex[1] + r * np.sin(ch.theta(t))
    x0[0], y0[0], x0[-1], y0[-1] = first["x"], first["y"], data.x[-1], data.y[-1]
    p0 = law.unit_weight * r * s
    p0[0] = first["p_minus"]
    rows = [(x0, y0, p0, psi0, np.zeros(r.size, dtype=np.int8), t)]
    n0s, lons, rons = [0], [True], [True]
    labels, line_ended, stopped, rows_below = (a_lab, b_lab), False, "max_generations", 0
    for m in range(1, max_generations + 1):
        if labels[0].size == 0:
            stopped = "domain of determinacy exhausted"
            break
        a, b, kind, node, line_ended = _next_labels(ch, corner, line, labels, lons[-1], rons[-1], line_ended)
        if not a.size:
            stopped = "domain of determinacy exhausted"
            break
        x, y, p, psi, tt = _place(ch, vertex, law.unit_weight, a, b, kind, f"{name}, generation {m}",
                                  (float(rows[-1][0][0]), float(rows[-1][1][0])))
        if node is not None:
            line.nodes.append(node)
            x[0], y[0], p[0], psi[0] = node["x"], node["y"], node["p_minus"], node["psi_minus"]
        rows.append((x, y, p, psi, kind, tt))
        n0s.append(n0s[-1] - 1 if node is not None else n0s[-1] + 1)
        lons.append(node is not None)
        rons.append(bool(kind[-1] == 2))
        labels = (a, b)
        # two consecutive rows below the level (as granflow.net.march: the wall's nodes come
        # every other generation, and the level beside it is covered once both lie below)
        below = np.all(x < stop_below) and (line_ended or line.nodes[-1]["x"] < stop_below)
        rows_below = rows_below + 1 if below else 0
        if rows_below >= 2:
            stopped = "outlet"
            break
    x, y, p, psi, kind, t = (np.concatenate(column) for column in zip(*rows))
    net = Net(x, y, p, psi, kind, np.concatenate([[0], np.cumsum([len(row[0]) for row in rows])]).astype(np.int64),
              np.array(n0s, dtype=np.int64), np.array(lons, dtype=bool), np.array(rons, dtype=bool),
              orientation=tuple(data.orientation), name=name, stopped_by=stopped)
    net.stats["psi_gradient"] = _exact_psi_gradient(ch, net, t, vertex)
    line.family = "beta"
    line.min_margin = float(min(n["type_margin"] for n in line.nodes[1:])) if len(line.nodes) > 1 else math.inf
    return net, line
