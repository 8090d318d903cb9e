"""The free-surface corner fields at a fully rough wall (``phi_w >= phi``).

The wall ray is then an alpha characteristic, a singular ray of the corner ODE
(:mod:`.corner_field`): :class:`RoughCornerFamily` holds the fields regular there (none meets the
top state, :func:`rough_wall_corner_lines`), :func:`_rough_wall_envelope_corner` the field whose
wall is the envelope of the arriving alpha lines, which :func:`granflow.exact.free_surface_corner`
returns for such a wall.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import CharacteristicCurveError, ConvergenceError
from ..physics import PASSIVE, normalise_state
from ._common import brentq, solve_ivp
from .corner_field import CornerField, _corner_fold, _corner_line, _corner_rhs
from .ode import _ATOL, _RTOL, _numerators


def _corner_field_vector(v, sin_phi):
    """The corner ODE as an autonomous system in a parameter ``tau``: ``(theta, s, delta)' = (D, N_s, N_delta)``."""
    Ns, Nd, det = _numerators(v[0], v[1], v[2], 1.0, sin_phi, False)
    return np.array([det, Ns, Nd])


@dataclass(frozen=True)
class RoughCornerFamily:
    """The self-similar free-surface corner fields that are regular at a fully rough wall.

    With ``phi_w >= phi`` the wall ray ``theta = theta_wall = pi + theta_w`` about the corner is an
    alpha characteristic: ``delta = psi_w - theta_wall = eps - pi`` makes the determinant
    ``D = 2 s S (S + cos 2delta)`` of the corner ODE (:class:`CornerField`) vanish.  A solution
    regular there needs ``N_s = N_delta = 0`` as well, which fixes ``s_wall = cos(theta_w + phi)/cos(phi)``
    (the alpha relation along the wall from ``p = 0`` at the corner: the Goursat wall's
    ``dp/ds``).  Written as the autonomous system ``(theta, s, delta)' = (D, N_s, N_delta)`` in a
    parameter ``tau`` the wall state is a critical point on the curve of critical points
    ``delta = eps - pi``, ``s = -cos(theta + phi)/cos(phi)`` (that curve is itself an exact solution:
    the centred fan of alpha rays from the corner).  Its Jacobian has the eigenvalue 0 along the
    curve and the double eigenvalue ``rate = 4 sin(phi) s cos(phi)`` with a single eigenvector
    ``e1 = (1, a, -1)`` (``psi = delta + theta`` constant) and a generalised one ``e2``
    (``(J - rate) e2 = e1``, ``e2[0] = 0``): a degenerate node.  Every solution leaving it into the
    material is, to first order, ``v - v_wall = -B exp(rate tau) (tau e1 + e2)``, ``tau -> -inf``
    (``B > 0``, the family's free coefficient; ``B -> inf`` is the field of uniform ``psi = psi_w``),
    so ``theta - theta_wall = -B tau exp(rate tau)`` and ``psi - psi_w = -B exp(rate tau) e2[2]``:
    ``psi - psi_w ~ xi / ln(1/xi)`` with the sign of ``-e2[2]``, the same for every member.

    ``fan`` (radians, >= 0) starts the members at the critical point ``theta_wall + fan``
    instead: a centred fan of that angle at the corner, then the member.

    Attributes
    ----------
    theta_wall, s_wall, delta_wall : float
        The critical point (``fan`` included).
    rate : float
        The double eigenvalue.
    e1, e2 : ndarray
        The eigenvector and the generalised eigenvector (``theta`` component 1 and 0).
    """

    phi: float
    theta_w: float
    fan: float
    theta_wall: float
    s_wall: float
    delta_wall: float
    rate: float
    e1: np.ndarray = field(repr=False, compare=False)
    e2: np.ndarray = field(repr=False, compare=False)
    jacobian: np.ndarray = field(repr=False, compare=False)

    @property
    def theta_top(self) -> float:
        """The polar angle of the top surface about the corner (horizontal, toward the axis)."""
        return 1.5 * math.pi

    def member(self, log_b, start=1e-7):
        """The member ``B = exp(log_b)``, integrated in ``tau`` from ``|v - v_wall| = start``.

        Returns the ``solve_ivp`` result for ``v = (theta, s, delta)`` (dense output), ended where
        the ray becomes characteristic again (``D = 0``), ``s`` vanishes, or the top surface is
        reached.
        """
        sin_phi = math.sin(self.phi)
        v0 = np.array([self.theta_wall, self.s_wall, self.delta_wall])
        b = math.exp(log_b)
        rate = self.rate
        norm = float(np.linalg.norm(self.e1))
        # |w| ~ -B tau exp(rate tau) |e1| = start on the branch tau < -1/rate (a member with a
        # smaller B leaves the linear regime closer to the wall than that: start nearer)
        start = min(start, 0.1 * b * norm / (math.e * rate))
        tau0 = brentq(lambda t: -b * t * math.exp(rate * t) * norm - start, -1.0 / rate - 2000.0, -1.0 / rate)
        w0 = -b * math.exp(rate * tau0) * (tau0 * self.e1 + self.e2)

        def rhs(tau, w):
            return _corner_field_vector(v0 + w, sin_phi)

        def fold(tau, w):
            return _corner_field_vector(v0 + w, sin_phi)[0]

        def top(tau, w):
            return v0[0] + w[0] - self.theta_top

        def empty(tau, w):
            return v0[1] + w[1]

        for event in (fold, top, empty):
            event.terminal = True
        fold.direction = -1
        with np.errstate(under="ignore"):
            sol = solve_ivp(rhs, (tau0, tau0 + 1000.0), w0, method="DOP853", rtol=1e-11, atol=1e-15,
                            dense_output=True, events=(fold, top, empty))
        sol.v_wall = v0
        return sol

    def profile(self, log_b, points=4001, start=1e-7):
        """``(theta, s, psi)`` along the member, from next to the wall to where it ends."""
        sol = self.member(log_b, start)
        tau = np.linspace(sol.t[0], sol.t[-1], points)
        w = sol.sol(tau)
        theta = sol.v_wall[0] + w[0]
        return theta, sol.v_wall[1] + w[1], sol.v_wall[2] + w[2] + theta

    def jump_residuals(self, theta, s, psi, state="passive"):
        """The jump conditions (15)-(16) with the top Rankine state on the ray ``theta`` (per ``rho g r``)."""
        passive = normalise_state(state) == PASSIVE
        sin_phi = math.sin(self.phi)
        top_factor = (1.0 - sin_phi) if passive else (1.0 + sin_phi)
        psi_top = 0.0 if passive else 0.5 * math.pi
        eta = np.asarray(theta) + 0.5 * math.pi
        s_top = -np.cos(theta) / top_factor
        normal = (s_top * (-1.0 + sin_phi * np.cos(2 * psi_top - 2 * eta))
                  - s * (-1.0 + sin_phi * np.cos(2 * psi - 2 * eta)))
        shear = s_top * np.sin(2 * psi_top - 2 * eta) - s * np.sin(2 * psi - 2 * eta)
        return normal, shear


def rough_wall_corner_family(theta_w, phi, fan=0.0):
    """The corner fields regular at a fully rough wall (see :class:`RoughCornerFamily`)."""
    sin_phi = math.sin(phi)
    eps = 0.25 * math.pi + 0.5 * phi
    theta0 = math.pi + theta_w + fan
    s0 = -math.cos(theta0 + phi) / math.cos(phi)
    if not s0 > 1e-9:  # (round-off at theta_w + phi = 90 deg)
        raise CharacteristicCurveError("no corner field is regular at the fully rough wall: the alpha relation "
                                       "along it gives p <= 0 (theta_w + phi >= 90 deg, fan included)")
    v0 = np.array([theta0, s0, eps - math.pi])
    h = 1e-6
    jac = np.empty((3, 3))
    for j in range(3):
        step = np.zeros(3)
        step[j] = h
        jac[:, j] = (_corner_field_vector(v0 + step, sin_phi) - _corner_field_vector(v0 - step, sin_phi)) / (2 * h)
    rate = 4.0 * s0 * sin_phi * math.cos(phi)  # = -dD/ddelta
    a = jac - rate * np.eye(3)
    # e1 = (1, e, -1): (J - rate) e1 = 0 (psi = theta + delta constant along it)
    e1 = np.array([1.0, np.linalg.lstsq(a[:, 1:2], -(a[:, 0] - a[:, 2]), rcond=None)[0][0], -1.0])
    e2 = np.concatenate([[0.0], np.linalg.lstsq(a[:, 1:], e1, rcond=None)[0]])
    return RoughCornerFamily(phi=phi, theta_w=theta_w, fan=fan, theta_wall=theta0, s_wall=s0,
                             delta_wall=eps - math.pi, rate=rate, e1=e1, e2=e2, jacobian=jac)


#: The members of the rough-wall corner family scanned for a root of the jump conditions.
ROUGH_CORNER_LOG_B = tuple(np.linspace(-8.0, 10.0, 37))


def rough_wall_corner_lines(theta_w, phi, log_b=ROUGH_CORNER_LOG_B):
    """Where the members of the rough-wall corner family could meet the top state across a line.

    For each member (``log B`` of :class:`RoughCornerFamily`) the rays between the wall and the
    top surface (or where the member ends) on which the shear jump (16) with the top Rankine
    state vanishes, with the normal jump (15) there: a corner field is a member and a ray where
    both vanish.  Returns a list of ``(log_b, [(theta_line, normal_jump), ...])``.
    """
    family = rough_wall_corner_family(theta_w, phi)
    out = []
    for lb in log_b:
        theta, s, psi = family.profile(lb)
        normal, shear = family.jump_residuals(theta, s, psi)
        change = np.flatnonzero(np.sign(shear[1:]) != np.sign(shear[:-1]))
        out.append((float(lb), [(float(theta[k]), float(normal[k])) for k in change]))
    return out


#: Bisections of an edge of existence of the line in the rough envelope corner's scan (to round-off).
_EDGE_BISECTIONS = 60


def _bracketed_roots(f, grid, values):
    """The roots of ``f`` in the brackets of a scan ``values = f(grid)`` (NaN: none there)."""
    roots = []
    for i in range(len(grid) - 1):
        a, b = values[i], values[i + 1]
        if np.isfinite(a) and np.isfinite(b) and a * b < 0.0:
            roots.append(brentq(f, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15))
    return roots


def _move_to_edges(f, grid, values):
    """Where ``f`` (NaN where the corner field has no line) starts or stops existing between two
    grid points, move the one without a value to the edge of existence, bisected to round-off
    (in place), so that a root between the edge and the grid point beside it is bracketed."""
    for i in range(len(grid) - 1):
        a, b = values[i], values[i + 1]
        if np.isfinite(a) == np.isfinite(b):
            continue
        without, with_line = (grid[i], grid[i + 1]) if np.isfinite(b) else (grid[i + 1], grid[i])
        for _ in range(_EDGE_BISECTIONS):
            mid = 0.5 * (without + with_line)
            if mid in (without, with_line):
                break
            if np.isfinite(f(mid)):
                with_line = mid
            else:
                without = mid
        k = i if np.isfinite(b) else i + 1
        grid[k], values[k] = with_line, f(with_line)


def _rough_wall_envelope_corner(theta_w, phi, psi_wall, theta_line0, top_factor, psi_top, stored=None):
    """The free-surface corner field at a fully rough wall that is the envelope of arriving alpha lines.

    No field regular at the wall meets the top state (:func:`rough_wall_corner_lines`).  With
    ``s_wall`` below the regular value ``cos(theta_w + phi)/cos(phi)`` the wall ray is a fold of
    the corner ODE instead: ``N_delta < 0`` there while ``D = 0``, so ``delta - delta_w ~ -sqrt(xi)``
    (a square-root layer: ``psi`` falls from ``psi_w`` off the wall, the alpha lines arrive at the
    wall tangentially and the wall is their envelope, as on the fully rough wall of Jenike's
    radial field).  The field is started off the wall by that series, at ``xi = 1e-10``, and
    ``s_wall`` is shot, as for ordinary walls, until the line where the shear jump vanishes also
    has no normal jump.

    ``stored``: the root ``(s_wall, theta_line)`` of an earlier shooting (the corner-root cache,
    :func:`granflow.exact.free_surface_corner`), used instead of the scan (seconds: about 140
    integrations) only if it is a root at full accuracy: its line is the stored one to the bit and
    the normal jump changes sign within 2e-14 of ``s_wall`` (:func:`_stored_root_holds`).
    """
    sin_phi = math.sin(phi)
    theta_wall = math.pi + theta_w
    delta_wall = psi_wall - theta_wall
    s_regular = math.cos(theta_w + phi) / math.cos(phi)
    if not s_regular > 1e-9:
        raise CharacteristicCurveError("no free-surface corner field at the fully rough wall: the alpha relation "
                                       "along it gives p <= 0 (theta_w + phi >= 90 deg)")
    xi0 = 1e-10

    def integrate(s_wall, theta_end):
        Ns, Nd, _ = _numerators(theta_wall, s_wall, delta_wall, 1.0, sin_phi, False)
        if not Nd < 0.0:
            return None
        rate = 4.0 * s_wall * sin_phi * math.cos(phi)  # D = -rate (delta - delta_wall) next to the wall
        tau = math.sqrt(2.0 * xi0 / (rate * -Nd))
        y0 = [s_wall + Ns * tau, delta_wall + Nd * tau]
        with np.errstate(under="ignore"):
            return solve_ivp(_corner_rhs, (theta_wall + xi0, theta_end), y0, method="DOP853", rtol=_RTOL,
                             atol=_ATOL, dense_output=True, args=(sin_phi,), events=_corner_fold)

    def line_for(s_wall):
        sol = integrate(s_wall, 1.5 * math.pi)
        if sol is None:
            return None
        return _corner_line(sol, np.linspace(sol.t[0], sol.t[-1], 2001), theta_line0, sin_phi, top_factor, psi_top)

    def normal_jump(s_wall):
        got = line_for(s_wall)
        return np.nan if got is None else got[1]

    if stored is not None and _stored_root_holds(stored, line_for):
        s_wall, theta_line = stored
        return CornerField(phi=phi, psi_wall=psi_wall, psi_top=psi_top, top_factor=top_factor, theta_wall=theta_wall,
                           theta_line=float(theta_line), s_wall=float(s_wall), solution=integrate(s_wall, theta_line))
    grid = s_regular * (1.0 - np.logspace(-7.0, -0.3, 36))[::-1]
    values = [normal_jump(sw) for sw in grid]
    roots = _bracketed_roots(normal_jump, grid, values)
    if not roots:
        # the root can lie between the last grid value with a line and the edge where the line
        # ceases to exist (theta_w = 10, phi = 30: at 0.9757 s_regular, the grid's values 0.9645
        # without a line and 0.9771 with the normal jump +0.010): the grid moved to the edges
        _move_to_edges(normal_jump, grid, values)
        roots = _bracketed_roots(normal_jump, grid, values)
    if not roots:
        raise ConvergenceError("the free-surface corner field at the fully rough wall could not be found "
                               "(no root of the jump conditions)")
    s_wall = min(roots, key=lambda sw: abs(line_for(sw)[0] - theta_line0))
    theta_line = line_for(s_wall)[0]
    sol = integrate(s_wall, theta_line)
    return CornerField(phi=phi, psi_wall=psi_wall, psi_top=psi_top, top_factor=top_factor, theta_wall=theta_wall,
                       theta_line=float(theta_line), s_wall=float(s_wall), solution=sol)


def _stored_root_holds(stored, line_for, rtol=2e-14):
    """Whether ``stored = (s_wall, theta_line)`` is the envelope corner's root: ``line_for(s_wall)``
    ends on the stored line angle to the bit and its normal jump vanishes there or changes sign
    between ``s_wall (1 -+ rtol)`` (a root of the scan's function within round-off of it)."""
    if len(stored) != 2 or not all(math.isfinite(v) for v in stored):
        return False
    s_wall, theta_line = stored
    got = line_for(s_wall)
    if got is None or got[0] != theta_line or not np.isfinite(got[1]):
        return False
    if got[1] == 0.0:
        return True
    below, above = line_for(s_wall * (1.0 - rtol)), line_for(s_wall * (1.0 + rtol))
    return (below is not None and above is not None and np.isfinite(below[1]) and np.isfinite(above[1])
            and below[1] * above[1] < 0.0)
