"""The shooting of the free-surface corner field: :func:`free_surface_corner`.

The field of :class:`~granflow.exact.corner_field.CornerField` is fixed by two numbers, the wall
value ``s_wall`` and the line angle ``theta_line``, where both jump conditions (15)-(16) with the
top Rankine state hold.  It is shot from the wall (:class:`_CornerShooting`), or, where that misses
the root, from the line back to the wall (:func:`_corner_root_by_line`); a fully rough wall is
left to :mod:`.rough_corner`.  The roots are kept between processes (:mod:`.cache`).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .. import progress
from ..errors import CharacteristicCurveError, ConvergenceError
from ..physics import PASSIVE, normalise_state
from ._common import brentq, solve_ivp
from .cache import _SHOOTING, _corner_cache, _corner_cache_key, _field_cache
from .corner_field import CornerField, _corner_fold, _corner_jumps, _corner_line, _corner_rhs
from .ode import _ATOL, _FOLD_TOL, _RTOL, _Fold
from .rough_corner import _rough_wall_envelope_corner
from .sampled import SampledSolution

#: Tolerance of the scan for the corner field's brackets (the root is polished at _RTOL).
_CORNER_SCAN_RTOL = 1e-5
#: Bisections of an edge of existence of the shear root in the corner scan (to round-off: the
#: root can lie within 1e-3 of s_wall of the edge, see :meth:`_CornerShooting._move_to_edges`).
_CORNER_EDGE_BISECTIONS = 60
#: A stored corner root is used only if the normal jump there is this small at full accuracy
#: (a polished root leaves about 1e-15).
_CORNER_ROOT_CHECK = 1e-11


def _corner_minus_state(theta, sin_phi, top_factor, psi_top):
    """The state ``(s, psi)`` below a ray ``theta`` about the corner that the jump conditions
    (15)-(16) join to the top state above it, other than the top state itself, or ``None``.

    With ``a = 2 (psi - eta)`` (``eta = theta + pi/2`` the ray's normal) the traction on the ray
    is ``p (-1 + sin phi cos a, sin phi sin a)``; equal obliquities give
    ``sin a - k sin phi cos a = -k``, ``k = sin a+ / (-1 + sin phi cos a+)``, i.e.
    ``R sin(a - beta) = -k`` with ``R = sqrt(1 + k^2 sin^2 phi)``, ``tan beta = k sin phi``: two
    roots, ``a+`` and the other one; then ``s-`` from the normal traction.
    """
    eta = theta + 0.5 * math.pi
    s_top = -math.cos(theta) / top_factor
    a_plus = 2.0 * (psi_top - eta)
    k = math.sin(a_plus) / (-1.0 + sin_phi * math.cos(a_plus))
    r = math.hypot(1.0, k * sin_phi)
    beta = math.atan2(k * sin_phi, 1.0)
    c = math.asin(max(-1.0, min(1.0, -k / r)))
    for a in (beta + c, beta + math.pi - c):
        if abs(math.remainder(a - a_plus, 2.0 * math.pi)) > 1e-9:
            return s_top * (-1.0 + sin_phi * math.cos(a_plus)) / (-1.0 + sin_phi * math.cos(a)), eta + 0.5 * a
    return None


def _corner_root_holds(sol, theta_line, sin_phi, top_factor, psi_top):
    """True if the corner field ``sol`` (integrated from the wall) reaches the ray ``theta_line``
    and meets both jump conditions with the top state there (:data:`_CORNER_ROOT_CHECK`)."""
    if abs(sol.t[-1] - theta_line) > 1e-12:
        return False
    s, delta = sol.sol(theta_line)
    jumps = _corner_jumps(theta_line, s, delta + theta_line, sin_phi, top_factor, psi_top)
    return bool(max(abs(jumps[0]), abs(jumps[1])) <= _CORNER_ROOT_CHECK)


def _corner_root_by_line(theta_wall, psi_wall, sin_phi, top_factor, psi_top, theta_char, theta_surface,
                         theta_line0):
    """The corner field's line angle found by shooting from the line back to the wall.

    For a trial ray ``theta`` between the top state's characteristic ray from the corner
    ``theta_char`` and the top surface ``theta_surface`` (where the line is spacelike for the top
    state), the jump conditions give the state below it (:func:`_corner_minus_state`), and the
    corner ODE integrated from there back to the wall gives ``psi`` on the wall: its residual
    against ``psi_wall`` is a smooth function of ``theta`` (the integration starts at the line
    and runs away from the field's fold beyond it).  This finds the roots that the shooting from
    the wall misses where they lie within 1e-4 of the edge of the window of wall values for
    which the shear jump has a root before the fold (the line just short of characteristic on
    the wall side: the filling state just below the wall friction of the top corner's fan).  The
    trial rays cluster toward ``theta_char``, where the jump vanishes.  Returns ``(s_wall,
    theta_line)`` of the root nearest ``theta_line0``, or ``None``.
    """
    def back(theta, rtol):
        minus = _corner_minus_state(theta, sin_phi, top_factor, psi_top)
        if minus is None or not minus[0] > 0.0:
            return None
        s_minus, psi_minus = minus
        psi_minus += math.pi * round((psi_wall - psi_minus) / math.pi)
        try:
            # (a start at D = 0, phi near 90 deg: infinite derivatives, and the field folds at once)
            with np.errstate(under="ignore", divide="ignore", invalid="ignore"):
                sol = solve_ivp(_corner_rhs, (theta, theta_wall), [s_minus, psi_minus - theta], method="DOP853",
                                rtol=rtol, atol=_ATOL * rtol / _RTOL, args=(sin_phi,), events=_corner_fold)
        except (ValueError, ZeroDivisionError):
            return None
        if sol.status != 0 or not np.all(np.isfinite(sol.y[:, -1])):
            return None  # folded before the wall
        return math.remainder(sol.y[1][-1] + theta_wall - psi_wall, math.pi), float(sol.y[0][-1])

    # (the scan at 1e-9: next to the characteristic the field starts close to its fold, where a
    # coarse integration folds at once or strays)
    trial = theta_char + (theta_surface - theta_char) * np.logspace(-6.0, 0.0, 61)[:-1]
    values = [back(t, 1e-9) for t in trial]
    roots = []
    for i in range(len(trial) - 1):
        a, b = values[i], values[i + 1]
        if a is None or b is None or a[0] * b[0] > 0.0 or abs(a[0] - b[0]) > 0.5 * math.pi:
            continue  # (a jump of the residual by about pi is its wrap-around, not a root)

        def residual(t):
            got = back(t, _RTOL)
            if got is None:
                raise _Fold(t, "the corner field folds before the wall")
            return got[0]

        # (a root next to a trial ray may change sides at full accuracy: then the wider bracket)
        for lo, hi in ((i, i + 1), (max(i - 1, 0), min(i + 2, len(trial) - 1))):
            try:
                t_root = brentq(residual, trial[lo], trial[hi], xtol=1e-15, rtol=1e-15)
            except (ValueError, _Fold):
                continue
            roots.append((back(t_root, _RTOL)[1], t_root))
            break
    if not roots:
        near = [v[0] for v in values[:31] if v is not None]
        if len(near) == 31 and all(v * near[0] > 0.0 for v in near) and abs(near[0]) < 0.5 * abs(near[-1]):
            # one sign down to 1e-6 of the span from the characteristic, falling toward it: the only
            # root is the characteristic itself, a line of zero strength
            raise _Fold(theta_char, "degenerate")
        return None
    return min(roots, key=lambda root: abs(root[1] - theta_line0))



class _CornerShooting:
    """The shooting from the wall of :func:`free_surface_corner`, for one set of its inputs.

    A wall value ``s_wall`` gives the corner field integrated from the wall (:meth:`integrate`),
    the ray nearest the weightless line angle where its shear jump with the top state vanishes
    (:meth:`line_for`) and the normal jump there (:meth:`normal_jump`): the field is a root of
    that normal jump.  Scans run at :data:`_CORNER_SCAN_RTOL`, roots are polished at ``_RTOL``
    (:attr:`rtol`, the accuracy of the integrations).
    """

    def __init__(self, theta_w, phi, psi_wall, passive, line_angle_guess):
        self.theta_w, self.phi, self.psi_wall, self.passive = theta_w, phi, psi_wall, passive
        sin_phi = math.sin(phi)
        self.sin_phi = sin_phi
        self.top_factor = (1.0 - sin_phi) if passive else (1.0 + sin_phi)
        self.psi_top = psi_top = 0.0 if passive else 0.5 * math.pi
        self.theta_wall = theta_wall = math.pi + theta_w
        self.theta_line0 = line_angle_guess + 2.0 * math.pi * round((theta_wall - line_angle_guess) / (2.0 * math.pi))
        span = self.theta_line0 - theta_wall
        self.theta_max = theta_wall + math.copysign(0.5 * math.pi, span)
        # The top surface's ray from the corner (toward the axis) and the top state's characteristic
        # ray between it and the wall: the line lies between the two (spacelike for the top state).
        self.theta_surface = theta_surface = 1.5 * math.pi
        eps = 0.25 * math.pi + 0.5 * phi
        # (none: every ray of the material is spacelike for the top state)
        self.theta_char = next((t + k * math.pi for t in (psi_top - eps, psi_top + eps) for k in range(-2, 4)
                                if min(theta_wall, theta_surface) < t + k * math.pi < max(theta_wall, theta_surface)),
                               theta_wall)
        self.rtol = _CORNER_SCAN_RTOL  # the scan runs coarse; the root is polished at _RTOL

    def wall_is_characteristic(self):
        """True for a fully rough wall (``phi_w >= phi``): the wall is a characteristic."""
        return abs(self.sin_phi + math.cos(2.0 * (self.psi_wall - self.theta_wall))) <= _FOLD_TOL

    def integrate(self, s_wall, theta_end):
        rtol = self.rtol
        with np.errstate(under="ignore"):
            return solve_ivp(_corner_rhs, (self.theta_wall, theta_end), [s_wall, self.psi_wall - self.theta_wall],
                             method="DOP853", rtol=rtol, atol=_ATOL * rtol / _RTOL, dense_output=True,
                             args=(self.sin_phi,), events=_corner_fold)

    def line_for(self, s_wall):
        """Where, for this wall value, the shear jump vanishes (nearest the weightless angle)."""
        sol = self.integrate(s_wall, self.theta_max)
        return _corner_line(sol, np.linspace(self.theta_wall, sol.t[-1], 801)[1:], self.theta_line0, self.sin_phi,
                            self.top_factor, self.psi_top)

    def normal_jump(self, sw):
        got = self.line_for(sw)
        return np.nan if got is None else got[1]

    def edge(self, without, with_root):
        """The wall value between ``without`` (no shear root) and ``with_root`` where the shear root
        appears, on the side of ``with_root``, bisected to round-off."""
        for _ in range(_CORNER_EDGE_BISECTIONS):
            mid = 0.5 * (without + with_root)
            if mid in (without, with_root):
                break
            if np.isfinite(self.normal_jump(mid)):
                with_root = mid
            else:
                without = mid
        return with_root

    def _move_to_edges(self, grid, values):
        """Where the shear root appears or disappears between two grid points, move the grid point
        that has none up to the edge of existence (bisection), so no root is lost there.

        The edge is bisected to round-off: the shear root can appear where the field reaches its
        fold (a characteristic ray) with the normal jump small, and the root then lies just
        inside the edge (phi_w = 0, phi = 30: 5e-4 of s_wall from it at theta_w = 14 deg, where
        ten bisections stopped beyond it and the root was lost).
        """
        for i in range(len(grid) - 1):
            a, b = values[i], values[i + 1]
            if np.isfinite(a) != np.isfinite(b):
                lo, hi = (grid[i], grid[i + 1]) if np.isfinite(b) else (grid[i + 1], grid[i])
                hi = self.edge(lo, hi)
                if np.isfinite(a):
                    grid[i + 1], values[i + 1] = hi, self.normal_jump(hi)
                else:
                    grid[i], values[i] = hi, self.normal_jump(hi)

    def _polish(self, lo, hi):
        """The root in a bracket of the scan, at full accuracy, or ``None``.

        An end at an edge of existence (from the scan's accuracy) is moved to the edge at this
        accuracy; otherwise the bracket is widened slightly in case it moved.
        """
        a, b = self.normal_jump(lo), self.normal_jump(hi)
        if np.isfinite(a) != np.isfinite(b):
            if np.isfinite(a):
                hi = self.edge(hi, lo)
                b = self.normal_jump(hi)
            else:
                lo = self.edge(lo, hi)
                a = self.normal_jump(lo)
        while not (np.isfinite(a) and np.isfinite(b) and a * b < 0.0) and hi - lo < 1.0:
            lo, hi = lo * 0.999, hi * 1.001
            a, b = self.normal_jump(lo), self.normal_jump(hi)
        try:
            return brentq(self.normal_jump, lo, hi, xtol=1e-15, rtol=1e-15)
        except ValueError:  # the shear root vanished inside the bracket at full accuracy
            return None

    def roots_on(self, grid):
        """The roots ``s_wall`` of the jump conditions bracketed on a grid of wall values."""
        self.rtol = _CORNER_SCAN_RTOL
        values = [self.normal_jump(sw) for sw in grid]
        self._move_to_edges(grid, values)
        brackets = [(grid[i], grid[i + 1]) for i in range(len(grid) - 1)
                    if np.isfinite(values[i]) and np.isfinite(values[i + 1]) and values[i] * values[i + 1] < 0.0]
        self.rtol = _RTOL
        roots = []
        for lo, hi in brackets:
            root = self._polish(lo, hi)
            if root is not None:
                roots.append(root)
        return roots

    def shoot(self):
        """The root ``(s_wall, theta_line)`` nearest the weightless line angle, and whether it was
        shot from the line (:func:`_corner_root_by_line`)."""
        roots = self.roots_on(list(np.logspace(-2.0, 2.0, 21)))
        s_rough = math.cos(self.theta_w + self.phi) / math.cos(self.phi)
        # As phi_w nears phi the window of s_wall with a shear root narrows until the log grid's
        # 0.2-decade steps miss it (from phi_w = 28 deg at theta_w = 23, phi = 30), while the root
        # nears the envelope field of the fully rough wall (_rough_wall_envelope_corner), within
        # -2 % (theta_w = 13) to +39 % (theta_w = 40) of the regular rough value
        # cos(theta_w + phi)/cos(phi): then scans in 1 % steps from there, nearest first.
        for low, high in ((-0.05, 0.3), (0.3, 0.6)):
            if roots or not self.passive or s_rough <= 0.0:
                break
            roots = self.roots_on(list(s_rough * (1.0 + np.linspace(low, high, int(round(100 * (high - low))) + 1))))
        if not roots:
            return self._shoot_from_the_line(), True
        if len(roots) == 1:
            s_root = roots[0]
        else:
            s_root = min(roots, key=lambda sw: abs(self.line_for(sw)[0] - self.theta_line0))
        return (s_root, self.line_for(s_root)[0]), False

    def _shoot_from_the_line(self):
        """The root of :func:`_corner_root_by_line`, when the shooting from the wall finds none."""
        try:
            by_line = _corner_root_by_line(self.theta_wall, self.psi_wall, self.sin_phi, self.top_factor, self.psi_top,
                                           self.theta_char, self.theta_surface, self.theta_line0)
        except _Fold:
            raise ConvergenceError(
                "the free-surface corner field could not be found: shot from the line back to the wall, the "
                "residual of the wall's psi keeps its sign down to the top state's characteristic from the "
                "corner and vanishes only there, so the corner line degenerates to that characteristic "
                "(zero strength); the continuous corner field joined to the top region along it (wall "
                "state just past the top state's psi, below the wall friction of the corner fan) is not "
                "built", limit="filling_characteristic_corner") from None
        if by_line is None:
            raise ConvergenceError("the free-surface corner field could not be found (no root of the jump "
                                   "conditions)")
        return by_line

    def stored_root(self, stored):
        """``(s_wall, theta_line)`` of a root from the cache if it is a root at full accuracy, else ``None``.

        (A root shot from the line is stored with its line angle, and checked by both jumps there:
        the shear root next to the window's edge is not refound from the wall value alone.)
        """
        self.rtol = _RTOL
        if stored is not None and len(stored) == 1:
            check = self.normal_jump(stored[0])
            if np.isfinite(check) and abs(check) <= _CORNER_ROOT_CHECK:
                return stored[0], self.line_for(stored[0])[0]
        elif stored is not None and len(stored) == 2:
            if _corner_root_holds(self.integrate(*stored), stored[1], self.sin_phi, self.top_factor, self.psi_top):
                return stored
        return None


@functools.lru_cache(maxsize=64)
def free_surface_corner(theta_w, phi, psi_wall, state, line_angle_guess):
    """Solve the self-similar corner field of a free-surface hopper (see :class:`granflow.exact.CornerField`).

    Parameters
    ----------
    theta_w, phi : float
        Wall half-angle and friction angle (radians).
    psi_wall : float
        ``psi`` on the wall (from :func:`granflow.physics.wall_psi`, continuous with the top's).
    state : str
        ``passive``/``discharge`` or ``active``/``filling``.
    line_angle_guess : float
        The weightless line's polar angle about the corner: of the roots of the shooting (a
        scan of ``s_wall`` with the line angle where the shear jump vanishes, then the normal
        jump), the one nearest to it.

    A fully rough wall (passive state) is a singular ray of the ODE: no field regular there meets
    the top state (:func:`granflow.exact.rough_wall_corner_lines`), and the field returned is the
    one whose wall is the envelope of the arriving alpha lines
    (:func:`granflow.exact.rough_corner._rough_wall_envelope_corner`).

    Raises
    ------
    ConvergenceError
        If the shooting does not converge.
    """
    passive = normalise_state(state) == PASSIVE
    shooting = _CornerShooting(theta_w, phi, psi_wall, passive, line_angle_guess)
    if shooting.wall_is_characteristic():
        # A fully rough wall (phi_w >= phi) is itself a characteristic: the radial system is
        # singular on it and the shooting cannot start (every integration would stop at once).
        if passive:  # the envelope field, its root stored as the others' (checked before use)
            key = _corner_cache_key(theta_w, phi, psi_wall, state, line_angle_guess)
            stored = _corner_cache.get(key)
            if stored is None:
                progress.say(_SHOOTING.format(what="the corner field of the fully rough wall"))
            field = _rough_wall_envelope_corner(theta_w, phi, psi_wall, shooting.theta_line0, shooting.top_factor,
                                                shooting.psi_top, stored=stored)
            _corner_cache.put(key, field.s_wall, field.theta_line)
            return field
        raise CharacteristicCurveError("the free-surface corner field cannot start from the wall: the wall is a "
                                       "characteristic (a fully rough wall, phi_w >= phi)")
    # A root found before for the same inputs (by this same code: see _corner_cache) is used
    # once it is verified to be a root at full accuracy; anything else is shot again.
    key = _corner_cache_key(theta_w, phi, psi_wall, state, line_angle_guess)
    stored = _stored_corner_field(shooting, key)
    if stored is not None:
        return stored
    root = shooting.stored_root(_corner_cache.get(key))
    if root is None:
        progress.say(_SHOOTING.format(what="the free-surface corner field"))
        root, by_line = shooting.shoot()
        _corner_cache.put(key, *(root if by_line else root[:1]))
    s_wall, theta_line = root
    sol = shooting.integrate(s_wall, theta_line)
    samples = SampledSolution.of(sol, _corner_rhs, (shooting.sin_phi,))
    _field_cache.put(key, (s_wall, theta_line), samples.t, samples.y)
    return _corner_field(shooting, s_wall, theta_line, samples)


def _corner_field(shooting, s_wall, theta_line, samples):
    return CornerField(phi=shooting.phi, psi_wall=shooting.psi_wall, psi_top=shooting.psi_top,
                       top_factor=shooting.top_factor, theta_wall=shooting.theta_wall, theta_line=float(theta_line),
                       s_wall=float(s_wall), solution=samples)


def _stored_corner_field(shooting, key):
    """The corner field of the disk cache (:class:`granflow.exact.cache._FieldCache`) if it is this
    field at full accuracy: its samples a solution of the corner ODE (:meth:`SampledSolution.holds`)
    from the wall state to the line, where both jumps with the top state vanish
    (:data:`_CORNER_ROOT_CHECK`); else ``None``."""
    stored = _field_cache.get(key)
    if stored is None or len(stored[0]) != 2:
        return None
    (s_wall, theta_line), x, y = stored
    try:
        samples = SampledSolution(x, y, _corner_rhs, (shooting.sin_phi,))
    except (ValueError, IndexError, ZeroDivisionError):
        return None
    at_wall = samples.sol(shooting.theta_wall)
    ends = sorted((shooting.theta_wall, theta_line))
    if not (samples.t[0] == ends[0] and samples.t[-1] == ends[1] and abs(at_wall[0] - s_wall) <= 1e-14 * abs(s_wall)
            and abs(at_wall[1] - (shooting.psi_wall - shooting.theta_wall)) <= 1e-14 and samples.holds()):
        return None
    s, delta = samples.sol(theta_line)
    jumps = _corner_jumps(theta_line, s, delta + theta_line, shooting.sin_phi, shooting.top_factor, shooting.psi_top)
    if max(abs(jumps[0]), abs(jumps[1])) > _CORNER_ROOT_CHECK:
        return None
    return _corner_field(shooting, s_wall, theta_line, samples)
