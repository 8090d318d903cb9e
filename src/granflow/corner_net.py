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

from .errors import NumericalError
from .net import DiscontinuityBoundary, Net
from .physics import nearest_uniform_jump, ray_line_parameter, type_margin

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
    eps = law.eps
    unit_weight = law.unit_weight
    ch = _Characteristics(corner_field, eps)
    cf = corner_field
    cx, cy = vertex
    if data.reversed is False:
        raise NumericalError(f"the corner region {name} would need its line on the right", name, vertex)
    d_line = (math.cos(cf.theta_line), math.sin(cf.theta_line))
    eta_line = cf.theta_line + 0.5 * math.pi
    # where the straight line meets the first boundary in ``ends``
    reach, end_on = math.inf, None
    for k, (end_name, point, direction) in enumerate(ends):
        lam = ray_line_parameter(vertex, d_line, point, direction)
        if lam is not None and 0.0 < lam < reach:
            reach, end_on = lam, k
    same_plus = plus_orientation[0] == plus_orientation[1]

    def state(r, t):
        s, psi = ch.field(t)
        return unit_weight * r * s, psi

    def line_node(r):
        x, y = cx + r * d_line[0], cy + r * d_line[1]
        _, psi_m = cf.s_psi(cf.theta_line)
        psi_m = float(psi_m)
        p_plus, psi_plus = plus(x, y)
        eta, p_m, gap = nearest_uniform_jump(p_plus, psi_plus, psi_m, law.phi, eta_line)
        if gap > 1e-6:  # measured 1e-13: the ray is where the field meets the jump conditions
            raise NumericalError(f"the jump conditions of {line_name} do not hold on the corner field's ray "
                                 f"(its line is {math.degrees(math.asin(gap)):.3g} deg off)", name, (x, y))
        zeta = eta + 0.5 * math.pi
        margin = min(type_margin(zeta, psi_plus, law.phi, same_plus),
                     -type_margin(zeta, psi_m, law.phi, data.orientation[0] == data.orientation[1]))
        if not margin > 0.0:
            raise NumericalError(f"{line_name} is not spacelike upstream and timelike downstream", name, (x, y))
        node = {"x": x, "y": y, "p_minus": p_m, "psi_minus": psi_m, "eta": eta, "p_plus": p_plus,
                "psi_plus": psi_plus, "chord": d_line, "type_margin": margin, "lam": math.nan, "mu": math.nan}
        return node

    # row 0: the seed, with the labels of its points' characteristics
    dx, dy = data.x - cx, data.y - cy
    r = np.hypot(dx, dy)
    theta = np.arctan2(dy, dx)
    theta = theta + 2.0 * np.pi * np.round((cf.theta_wall - theta) / (2.0 * np.pi))
    t = ch.t_of(np.clip(theta, min(cf.theta_wall, cf.theta_line), max(cf.theta_wall, cf.theta_line)))
    t[0], t[-1] = ch.t_line, 0.0  # the seed's ends lie on the line and on the wall
    lr = np.log(r)
    a_lab = lr - ch.A(t)
    b_lab = lr - ch.B(t)
    first = line_node(r[0])
    first["type_margin"] = math.nan
    line = DiscontinuityBoundary(plus, first, ends, plus_orientation, name=line_name)
    line.plus = plus
    rows_x, rows_y, rows_p, rows_psi, rows_kind = [], [], [], [], []
    p0, psi0 = state(r, t)
    p0[0] = first["p_minus"]
    rows_x.append(cx + r * np.cos(ch.theta(t)))
    rows_y.append(cy + r * np.sin(ch.theta(t)))
    rows_x[0][0], rows_y[0][0] = first["x"], first["y"]
    rows_x[0][-1], rows_y[0][-1] = data.x[-1], data.y[-1]
    rows_p.append(p0)
    rows_psi.append(psi0)
    rows_kind.append(np.zeros(r.size, dtype=np.int8))
    rows_t = [t]
    n0s, lons, rons = [0], [True], [True]
    labels = (a_lab, b_lab)
    line_ended = False
    stopped = "max_generations"
    rows_below = 0
    for m in range(1, max_generations + 1):
        a_prev, b_prev = labels
        if a_prev.size == 0:
            stopped = "domain of determinacy exhausted"
            break
        a_new = list(a_prev[:-1])
        b_new = list(b_prev[1:])
        kinds = [0] * len(a_new)
        n0 = n0s[-1] + 1
        left_on = right_on = False
        # the line (left): receives the beta line of the first node
        if not lons[-1] and not line_ended:
            r_node = math.exp(b_prev[0] + ch.B_line)
            if r_node >= reach:
                r_node = reach
                line_ended = True
                line.end_on = ends[end_on][0]
            node = line_node(r_node)
            line.nodes.append(node)
            a_new.insert(0, math.log(r_node) - ch.A_line)
            b_new.insert(0, math.log(r_node) - ch.B_line)
            kinds.insert(0, 1)
            n0 = n0s[-1] - 1
            left_on = True
        # the wall (right): receives the alpha line of the last node
        if not rons[-1]:
            lr_node = a_prev[-1] + ch.A_wall
            a_new.append(a_prev[-1])
            b_new.append(lr_node - ch.B_wall)
            kinds.append(2)
            right_on = True
        if not a_new:
            stopped = "domain of determinacy exhausted"
            break
        a_arr, b_arr, kind = np.array(a_new), np.array(b_new), np.array(kinds, dtype=np.int8)
        tt = np.empty(a_arr.size)
        inner = kind == 0
        if np.any(inner):
            got = ch.meet(a_arr[inner], b_arr[inner])
            if got is None:
                raise NumericalError("the traced characteristics of the corner field leave the corner region",
                                     f"{name}, generation {m}", (float(rows_x[-1][0]), float(rows_y[-1][0])))
            tt[inner] = got
        tt[kind == 1] = ch.t_line
        tt[kind == 2] = 0.0
        rr = np.exp(a_arr + ch.A(tt))
        th = ch.theta(tt)
        x, y = cx + rr * np.cos(th), cy + rr * np.sin(th)
        p, psi = state(rr, tt)
        if kind[0] == 1:
            last = line.nodes[-1]
            x[0], y[0], p[0], psi[0] = last["x"], last["y"], last["p_minus"], last["psi_minus"]
        rows_x.append(x)
        rows_y.append(y)
        rows_p.append(p)
        rows_psi.append(psi)
        rows_kind.append(kind)
        rows_t.append(tt)
        n0s.append(n0)
        lons.append(left_on)
        rons.append(right_on)
        labels = (a_arr, b_arr)
        # two consecutive rows below the level (as granflow.net.march: the wall's nodes come
        # every other generation, and the level beside it is covered once both lie below)
        below = np.all(x < stop_below) and (line_ended or line.nodes[-1]["x"] < stop_below)
        rows_below = rows_below + 1 if below else 0
        if rows_below >= 2:
            stopped = "outlet"
            break
    counts = [len(v) for v in rows_x]
    net = Net(np.concatenate(rows_x), np.concatenate(rows_y), np.concatenate(rows_p), np.concatenate(rows_psi),
              np.concatenate(rows_kind), np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
              np.array(n0s, dtype=np.int64), np.array(lons, dtype=bool), np.array(rons, dtype=bool),
              orientation=tuple(data.orientation), name=name, stopped_by=stopped)
    # The exact grad psi = (d psi/d theta)/r e_theta (psi is a function of the polar angle alone), for
    # the velocity march: the net's nodes crowd along the beta lines next to the envelope wall,
    # where a least-squares fit of the node values degenerates.  On the wall d psi/d theta is
    # infinite (the square-root layer), but its factor there is the normal velocity, which the
    # wall condition makes zero, and the derivative along the wall is zero: the wall nodes get 0.
    tt = np.concatenate(rows_t)
    rr = np.hypot(net.x - cx, net.y - cy)
    on_wall = tt == 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        dpsi = np.where(on_wall, 0.0, ch.psi_t(tt) / (2.0 * np.where(on_wall, 1.0, tt) * ch.sign))
    th = ch.theta(tt)
    net.stats["psi_gradient"] = (-np.sin(th) * dpsi / rr, np.cos(th) * dpsi / rr)
    line.family = "beta"
    line.min_margin = float(min(n["type_margin"] for n in line.nodes[1:])) if len(line.nodes) > 1 else math.inf
    return net, line
