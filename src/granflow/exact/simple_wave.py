"""The weightless simple wave next to a smoothly bending wall, and the cusp of its envelope.

A weightless (``rho g = 0``) cohesionless Coulomb material is in a uniform state ``(p0, psi0)``
next to a straight wall.  From the point ``w0`` the wall bends smoothly, over the arc length
``L``, by the total turn ``Delta`` (positive: counter-clockwise) toward the material, whose side is
the one the wall turns into (a concave bend); its curvature is the bump

    kappa(s) = (Delta / L) (1 - cos(2 pi s / L)),     0 <= s <= L,

zero outside, so that the wall's tangent angle is
``theta(s) = theta0 + Delta (s/L - sin(2 pi s/L) / (2 pi))`` (continuous curvature at both ends).
The wall keeps the angle of ``s1`` to its tangent (a Coulomb wall of constant friction), so on
the wall ``psi(s) = psi0 + theta(s) - theta0``.

The family that leaves the wall into the material (``family``) carries the wall's values along
straight lines; the other family arrives from the uniform region and carries its Riemann invariant
across the wave (weightless compatibility relations, eqs. 8-9 with ``rho g = 0``):

    along alpha   ln p + 2 tan(phi) psi = const,      along beta   ln p - 2 tan(phi) psi = const,

so with beta leaving ``p = p0 exp(-2 tan(phi) (psi - psi0))`` and with alpha leaving
``p = p0 exp(+2 tan(phi) (psi - psi0))``, ``p`` and ``psi`` constant along each leaving line.  The
leaving line from the wall point ``w(s)`` has the direction ``e(s)`` of angle
``chi(s) = psi(s) -+ eps`` (the sense that enters the material), at the constant signed angle
``beta`` from the wall's tangent ``t(s)`` (``sin(beta) = t x e``).

**Envelope and cusp.**  The points ``X = w(s) + l e(s)`` fold (``dX/ds x dX/dl = 0``) where
``sin(beta) - l kappa(s) = 0``: the envelope is ``E(s) = w(s) + (sin(beta) / kappa(s)) e(s)``.  Its
tangent is ``dE/ds = (cos(beta) - sin(beta) kappa'(s) / kappa(s)^2) e(s)``; the envelope has its
cusp, the first point where neighbouring characteristics cross and a discontinuity starts, where
that vanishes:

    cos(beta) kappa(s)^2 = sin(beta) kappa'(s),
    i.e. with u = 2 pi s / L:   Delta cos(beta) (1 - cos u)^2 = 2 pi sin(beta) sin u,

one root ``u*`` in ``(0, 2 pi)`` (on the rising half of the bump when the leaving lines lean
forward along the wall, ``cos(beta) > 0``, on the falling half otherwise).

**Far away.**  A sharp corner of the same total turn joins the uniform state to the wall's state
beyond the bend, ``psi0 + Delta``, by one straight discontinuity (:meth:`SimpleWave.sharp_corner_jump`);
with the wall beyond the bend, the line that starts at the cusp tends to it far from the cusp.
Without it (the field beyond the bend carried by the leaving lines alone, as from Cauchy data
across the whole wave), once the line has absorbed every line of the wave it is the straight
jump from the uniform state to the state that carries the leaving family's invariant of the
state beyond the bend (:meth:`SimpleWave.far_jump`), the sharp corner's but for a term of the
third power of the turn.

Everything here is a closed form except the wall's position (Gauss-Legendre quadrature of the
smooth tangent, exact to round-off) and the root ``u*`` (bracketed, to round-off).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError
from ..physics import nearest_uniform_jump, vertex_jump
from ._common import _as_output, _check_phi, brentq

_GAUSS = np.polynomial.legendre.leggauss(48)


class SimpleWave:
    """The simple wave next to a wall bending smoothly toward the material (see the module).

    Parameters
    ----------
    phi : float
        Angle of internal friction (radians).
    p0, psi0 : float
        The uniform state next to the straight wall upstream of the bend.
    w0 : tuple of float
        The wall point where the bend starts.
    theta0 : float
        Angle of the wall's tangent there (the direction in which ``s`` grows).
    turn : float
        Total turn ``Delta`` of the wall (radians, non-zero, ``|Delta| < pi/2``); the material lies
        on the side it turns into.
    length : float
        Arc length ``L`` of the bend, > 0.
    family : str
        ``"beta"`` or ``"alpha"``: the family leaving the wall into the material.
    """

    def __init__(self, phi, p0, psi0, w0, theta0, turn, length, family="beta"):
        self.phi = float(_check_phi(phi))
        if not (p0 > 0.0 and math.isfinite(p0)):
            raise ParameterError("p0", f"must be > 0, got {p0!r}")
        if not (0.0 < abs(turn) < 0.5 * math.pi):
            raise ParameterError("turn", f"must be non-zero and below 90 degrees, got {turn!r}")
        if not length > 0.0:
            raise ParameterError("length", f"must be > 0, got {length!r}")
        if family not in ("alpha", "beta"):
            raise ParameterError("family", f"must be 'alpha' or 'beta', got {family!r}")
        self.p0, self.psi0 = float(p0), float(psi0)
        self.w0 = (float(w0[0]), float(w0[1]))
        self.theta0, self.turn, self.length, self.family = float(theta0), float(turn), float(length), family
        self.eps = 0.25 * math.pi + 0.5 * self.phi
        self._shift = -self.eps if family == "alpha" else self.eps
        t, chi = self.theta0, self.psi0 + self._shift
        n_in = self._inward(t)  # the material: left of t for a left turn
        into = n_in[0] * math.cos(chi) + n_in[1] * math.sin(chi)
        if abs(into) < 1e-9:
            raise ParameterError("psi0", "the leaving characteristic runs along the wall")
        self._sense = 1.0 if into > 0.0 else -1.0
        # the signed angle beta from t to e (constant along the wall)
        self.beta = math.atan2(math.sin(chi - t), math.cos(chi - t)) if self._sense > 0 else \
            math.atan2(-math.sin(chi - t), -math.cos(chi - t))
        # The march along the wall runs toward growing s only if the leaving line and the
        # arriving one (toward the wall) reach the next wall node downstream: sin(beta_L - beta_A) > 0.
        other = self.psi0 - self._shift
        e_a = (math.cos(other), math.sin(other))
        if e_a[0] * n_in[0] + e_a[1] * n_in[1] > 0.0:
            e_a = (-e_a[0], -e_a[1])
        beta_a = math.atan2(math.cos(t) * e_a[1] - math.sin(t) * e_a[0], math.cos(t) * e_a[0] + math.sin(t) * e_a[1])
        if math.sin(self.beta - beta_a) <= 0.0:
            raise ParameterError("family", f"with the {family} family leaving the wall, the march along the "
                                           "wall runs against s (the bend seen from the uniform state is convex)")
        self._riemann = -2.0 * math.tan(self.phi) if family == "beta" else 2.0 * math.tan(self.phi)
        self._end = self._wall_point(self.length)

    # --- the wall --------------------------------------------------------------------------

    def curvature(self, s):
        """``kappa(s)`` and ``kappa'(s)`` (arrays like ``s``)."""
        s = np.asarray(s, dtype=float)
        u = 2.0 * math.pi * s / self.length
        inside = (s > 0.0) & (s < self.length)
        k = np.where(inside, self.turn / self.length * (1.0 - np.cos(u)), 0.0)
        dk = np.where(inside, self.turn / self.length * (2.0 * math.pi / self.length) * np.sin(u), 0.0)
        return k, dk

    def tangent_angle(self, s):
        """``theta(s)``, the wall's tangent angle (constant beyond both ends of the bend)."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        u = 2.0 * math.pi * s / self.length
        return self.theta0 + self.turn * (s / self.length - np.sin(u) / (2.0 * math.pi))

    def _wall_point(self, s):
        if s <= 0.0:
            return (self.w0[0] + s * math.cos(self.theta0), self.w0[1] + s * math.sin(self.theta0))
        b = min(s, self.length)
        nodes, weights = _GAUSS
        ss = 0.5 * b * (nodes + 1.0)
        th = self.tangent_angle(ss)
        x = self.w0[0] + 0.5 * b * float(np.dot(weights, np.cos(th)))
        y = self.w0[1] + 0.5 * b * float(np.dot(weights, np.sin(th)))
        if s > self.length:
            th1 = self.theta0 + self.turn
            x, y = x + (s - self.length) * math.cos(th1), y + (s - self.length) * math.sin(th1)
        return x, y

    def wall(self, s):
        """The wall point ``w(s)`` (``s < 0`` and ``s > L``: the straight parts)."""
        if s > self.length and hasattr(self, "_end"):
            th1 = self.theta0 + self.turn
            return (self._end[0] + (s - self.length) * math.cos(th1),
                    self._end[1] + (s - self.length) * math.sin(th1))
        return self._wall_point(float(s))

    # --- the field -------------------------------------------------------------------------

    def state(self, s):
        """``(p, psi)`` carried by the leaving line from the wall point ``s``."""
        psi = self.psi0 + float(self.tangent_angle(s)) - self.theta0
        return self.p0 * math.exp(self._riemann * (psi - self.psi0)), psi

    def direction(self, s):
        """Unit direction ``e(s)`` of the leaving line from ``w(s)``, into the material."""
        chi = self.state(s)[1] + self._shift
        return (self._sense * math.cos(chi), self._sense * math.sin(chi))

    def point(self, s, l):
        """The point at distance ``l`` from ``w(s)`` along its leaving line."""
        w, e = self.wall(s), self.direction(s)
        return (w[0] + l * e[0], w[1] + l * e[1])

    def _offset(self, s, x, y):
        w, e = self.wall(s), self.direction(s)
        return e[0] * (y - w[1]) - e[1] * (x - w[0]), e[0] * (x - w[0]) + e[1] * (y - w[1])

    def origin(self, x, y, samples=400):
        """The wall parameter ``s`` of the leaving line through ``(x, y)``.

        Raises :class:`~granflow.errors.ParameterError` for a point reached by no leaving line or
        by more than one (beyond the envelope, where the simple wave has folded).
        """
        grid = np.concatenate([[-1e6 * self.length], np.linspace(0.0, self.length, samples + 1),
                               [self.length * (1.0 + 1e6)]])
        g = np.array([self._offset(s, x, y)[0] for s in grid])
        roots = []
        for k in range(grid.size - 1):
            if g[k] == 0.0:
                roots.append(grid[k])
            elif g[k] * g[k + 1] < 0.0:
                roots.append(brentq(lambda s: self._offset(s, x, y)[0], grid[k], grid[k + 1], xtol=1e-15,
                                    rtol=1e-15))
        roots = [s for s in roots if self._offset(s, x, y)[1] > 0.0]
        if len(roots) != 1:
            raise ParameterError("point", f"({x:.6g}, {y:.6g}) is reached by {len(roots)} leaving lines "
                                          "(the simple wave holds where exactly one reaches it)")
        return float(roots[0])

    def field(self, x, y):
        """``(p, psi)`` at the points ``(x, y)`` (floats or arrays), where the wave has not folded."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        p, psi = np.empty(x.shape), np.empty(x.shape)
        for k in np.ndindex(x.shape):
            p[k], psi[k] = self.state(self.origin(float(x[k]), float(y[k])))
        return _as_output(p), _as_output(psi)

    # --- the envelope and its cusp ---------------------------------------------------------

    def envelope(self, s):
        """The envelope point ``E(s) = w(s) + (sin(beta)/kappa(s)) e(s)`` inside the bend."""
        k, _ = self.curvature(s)
        return self.point(s, math.sin(self.beta) / float(k))

    def cusp(self):
        """``(x, y, s)``: the cusp of the envelope, where a discontinuity starts (module docstring)."""
        a, b = self.turn * math.cos(self.beta), 2.0 * math.pi * math.sin(self.beta)

        def f(u):
            return b * math.sin(u) - a * (1.0 - math.cos(u)) ** 2

        # f grows from 0 at u = 0+ (sign of b) and changes sign once in (0, 2 pi)
        if abs(math.cos(self.beta)) < 1e-12:  # the leaving lines normal to the wall: the bump's peak
            u = math.pi
        elif a * b > 0.0:
            u = brentq(f, 1e-9, math.pi, xtol=1e-15, rtol=1e-15)
        else:
            u = brentq(f, math.pi, 2.0 * math.pi - 1e-9, xtol=1e-15, rtol=1e-15)
        s = u * self.length / (2.0 * math.pi)
        x, y = self.envelope(s)
        return x, y, s

    def orientation(self):
        """``(sigma_alpha, sigma_beta)``: the downstream senses of a net of this wave.

        The leaving family runs into the material, the arriving one toward the wall (the senses
        of :mod:`granflow.net.unitprocess`, relative to ``(cos chi, sin chi)``).
        """
        t, n_in = self.theta0, self._inward(self.theta0)
        other = self.psi0 - self._shift
        toward = math.cos(other) * n_in[0] + math.sin(other) * n_in[1] < 0.0
        arriving = 1.0 if toward else -1.0
        return (self._sense, arriving) if self.family == "alpha" else (arriving, self._sense)

    def _inward(self, theta):
        side = 1.0 if self.turn > 0.0 else -1.0
        return (-side * math.sin(theta), side * math.cos(theta))

    def sharp_corner_jump(self):
        """The discontinuity a sharp corner of the same total turn at ``w0`` sends into the uniform state.

        :func:`granflow.physics.vertex_jump` from ``psi+ = psi0`` to the wall's state beyond the
        bend, ``psi- = psi0 + Delta``: the root that enters the material wedge of the corner, is
        spacelike for the uniform state and timelike for the other (with :meth:`orientation`).

        Returns ``(ratio, eta, direction, psi_minus)``: ``p-/p+``, the line's normal angle, its unit
        direction from the corner and ``psi-``.
        """
        n0, n1 = self._inward(self.theta0), self._inward(self.theta0 + self.turn)

        def inside(d):
            return d[0] * n0[0] + d[1] * n0[1] > 0.0 and d[0] * n1[0] + d[1] * n1[1] > 0.0

        psi_m = self.psi0 + self.turn
        ratio, eta, d = vertex_jump(self.psi0, psi_m, self.phi, inside, self.orientation(), name="sharp corner",
                                    vertex=self.w0)
        return ratio, eta, d, psi_m

    def far_jump(self):
        """The straight discontinuity far from the cusp when the field beyond the bend is the
        leaving family's (no wall closes it): the uniform state ``(p0, psi0)`` on the plus side,
        and on the minus side the state reached along the leaving lines from the uniform state
        beyond the bend, ``(p1, psi1) = state(s > L)``, whose Riemann invariant of the leaving
        family they carry to the line:

            ln p- -+ 2 tan(phi) psi- = ln p1 -+ 2 tan(phi) psi1    (leaving beta: -, alpha: +)

        with the jump conditions (15)-(16) between ``(p0, psi0)`` and ``(p-, psi-)`` (the root
        nearest :meth:`sharp_corner_jump`'s).  It differs from the sharp corner's, which has
        ``psi- = psi0 + Delta`` exactly, by the third power of the turn.

        Returns ``(ratio, eta, psi_minus)``.
        """
        _, eta_corner, _, psi_corner = self.sharp_corner_jump()
        p1, psi1 = self.state(2.0 * self.length)
        sign = -1.0 if self.family == "beta" else 1.0
        t2 = 2.0 * math.tan(self.phi)
        target = math.log(p1 / self.p0) + sign * t2 * psi1

        def root(psi_m):
            eta, ratio, _ = nearest_uniform_jump(1.0, self.psi0, psi_m, self.phi, eta_corner)
            return eta, ratio

        def residual(psi_m):
            return math.log(root(psi_m)[1]) + sign * t2 * psi_m - target

        width = 0.25 * abs(self.turn)
        psi_m = brentq(residual, psi_corner - width, psi_corner + width, xtol=1e-15, rtol=1e-15)
        eta, ratio = root(psi_m)
        return ratio, eta, psi_m
