"""The entry of the layer: :func:`solve_hopper`, from a problem to a result (stress, then the
velocity in discharge, then assembly), the radial top's single region, and the timer that
keeps numba's compilation out of ``runtime_s``."""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from .. import exact
from ..errors import CharacteristicCurveError, CrossingCharacteristicsError, ParameterError
from ..limits import check_memory
from ..net import CauchyData, LineBoundary, march
from ..physics import axis_psi, wall_psi
from ..problem import HopperProblem
from ..results import HopperResult
from .assemble import _assemble
from .geometry import MAX_GENERATIONS, _law
from .regions import _solve_flat_top
from .solution import Region, Solution
from .velocity_stage import _solve_velocity


def solve_hopper(problem: HopperProblem | None = None, **inputs) -> HopperResult:
    """Solve a hopper problem (one call from problem to result).

    Parameters
    ----------
    problem : HopperProblem, optional
        The problem; if omitted it is built from ``inputs`` (``theta_w=...``, ``phi=...`` ...,
        the names of :meth:`HopperProblem.inputs`).

    Returns
    -------
    HopperResult

    Raises
    ------
    ParameterError
        Invalid input, no solution of the requested kind exists (e.g. no radial field), or the
        net would not fit in the memory available (``resolution``, :func:`granflow.limits.check_memory`).
    NumericalError
        A region could not be built (characteristic data, folding net, no convergence), or, in
        a flat-top cone, the first line cannot be continued toward the axis (docs/conical.md).
    """
    if problem is None:
        problem = HopperProblem.from_inputs(**inputs)
    elif inputs:
        raise TypeError("give either a problem or keyword inputs, not both")
    check_memory(problem)  # a net that cannot fit in memory fails here, not after filling it
    start = time.perf_counter()
    with _kernel_compile_timer() as compiling:
        if problem.top == "radial":
            solution = _solve_radial_top(problem)
        elif problem.top in ("flat", "deep"):  # (the deep top: a silo's, solved as its flat top is)
            solution = _solve_flat_top(problem)
        else:  # pragma: no cover - HopperProblem validates `top`
            raise ParameterError("top", f"unknown top {problem.top!r}")
        if problem.passive:
            solution = _solve_velocity(problem, solution)
    compile_s = compiling.duration if compiling.done else 0.0
    solution = replace(solution, compile_s=compile_s, runtime_s=time.perf_counter() - start - compile_s)
    return _assemble(problem, solution)


def _kernel_compile_timer():
    """A context that measures the time numba spends compiling the kernels inside it (numba's
    ``numba:compile`` event, nested calls counted once: :class:`numba.core.event.TimingListener`),
    so that ``runtime_s`` is the solve alone; loading them from numba's disk cache fires no such
    event and stays in ``runtime_s``.  With the kernels built ahead of time nothing is compiled
    and numba is not imported: a timer that saw nothing (:class:`_NoCompile`)."""
    from ..net import kernels

    if kernels.backend() == "aot":
        return _NoCompile()
    from numba.core import event

    return event.install_listener("numba:compile", event.TimingListener())


class _NoCompile:
    """The compile timer of the ahead-of-time kernels: ``done`` false, ``duration`` 0."""

    done, duration = False, 0.0

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


#: The radial top's net is marched again from an arc twice as fine after a fold (see
#: :func:`_solve_radial_top`), up to this many arc intervals.
MAX_ARC_INTERVALS = 192


def _solve_radial_top(problem: HopperProblem) -> Solution:
    """The verification problem: the Jenike radial field as Cauchy data on the arc r = R.

    Toward the apex the Cauchy problem amplifies any departure from the radial field: a smooth
    perturbation of the arc's data of 1e-7 grows to 1.5e-4 of ``p`` at the outlet at phi = 20,
    ``phi_w`` = 15, theta_w = 10 (about ``r^-3``; ``r^-1`` at the default angles), whatever the
    net, so the march's error, of second order, is amplified so too.  Near the limit the beta
    lines leaving the arc's last intervals graze it and their reflections form a bundle some 30
    times closer than the lines beside it; where the amplified error exceeds the bundle's
    narrowest gap two lines of one family cross (the deficit of that gap grows by a factor of
    2.5-3 per reflection cycle at every resolution).  The net is then marched again from an arc
    twice as fine (its error 4 times smaller), up to :data:`MAX_ARC_INTERVALS` intervals;
    ``arc_refinement`` records how many times finer than the resolution the arc was.
    """
    mat, geo = problem.material, problem.geometry
    if not problem.passive:
        raise ParameterError(
            "state", "the radial top exists for the discharge state only (no active radial field "
            "exists in a converging hopper); use --top flat for filling"
        )
    law = _law(problem)
    field = exact.radial_field(geo.theta_w_rad, mat.phi_rad, geo.phi_w_rad, geometry=geo.kind)
    radius = 0.5 * geo.top_width / math.sin(geo.theta_w_rad)
    refine = 1
    while True:
        try:
            region, psi_w = _radial_top_region(problem, law, field, radius, problem.resolution * refine)
            break
        except CrossingCharacteristicsError:
            if 2 * refine * problem.resolution > MAX_ARC_INTERVALS:
                raise
            refine *= 2
    return Solution(law, (region,), wall_psi=psi_w, radial=field, radius=radius, arc_refinement=refine)


def _radial_top_region(problem, law, field, radius, intervals):
    """The radial top's single region marched from the arc of ``intervals`` intervals, and the
    wall's ``psi``."""
    mat, geo = problem.material, problem.geometry
    theta_w = geo.theta_w_rad
    theta = _arc_angles(field, law.eps, intervals)
    s, psi = field.s(theta), field.psi(theta)
    x, y = radius * np.cos(theta), radius * np.sin(theta)
    x[-1], y[-1] = geo.x_top, 0.5 * geo.top_width  # the top corner, exactly on the wall
    psi_w = float(wall_psi(geo.wall_outward_normal, mat.phi_rad, geo.phi_w_rad, problem.state, psi[-1]))
    psi_a = axis_psi(problem.state, psi[0])
    # The ends of the arc lie on the axis and the wall: their psi is the boundary's own.
    psi[0], psi[-1] = psi_a, psi_w
    try:
        data = CauchyData(law, x, y, mat.unit_weight * radius * s, psi, downstream=(-1.0, 0.0),
                          where="top arc, region 1", tangent=(-np.sin(theta), np.cos(theta)))
    except CharacteristicCurveError as exc:
        raise exc.at_limit("radial_top_characteristic")
    axis = LineBoundary((0.0, 0.0), (1.0, 0.0), psi_a, name="axis")
    wall = LineBoundary((0.0, 0.0), (math.cos(theta_w), math.sin(theta_w)), psi_w, name="wall")
    left, right = (wall, axis) if data.reversed else (axis, wall)
    net = march(law, data.orientation, data.row(True, True), left=left, right=right,
                stop_below=geo.x_outlet, max_generations=MAX_GENERATIONS, name="region 1")
    return Region(net, left.name, right.name, data.orientation, "radial"), psi_w


#: Samples of ``theta`` on which the density of the arc's points is integrated (the radial field's
#: ``psi`` is smooth; the points are then placed by linear interpolation of the cumulative density).
_ARC_SAMPLES = 2001


def _arc_angles(field, eps, intervals):
    """The angles ``0 = theta_0 < ... < theta_n = theta_w`` of the radial top's data points.

    In the radial field every characteristic is self-similar, ``r = c f(theta)`` (Jenike 1961:
    ``psi`` depends on ``theta`` alone), so a line of either family is labelled by ``ln c`` and
    ``d ln c / d theta = tan(gamma)`` on the arc, ``gamma`` the angle between the arc and the
    characteristic (``pi/2 - |psi -+ eps - theta|``).  An arc interval ``d theta`` sends into the
    net one line of each family, ``tan(gamma) d theta`` apart in ``ln c``; the reflections at the
    axis and the wall keep these labels, so the spacing of the lines on the arc is the spacing
    of the net at every depth.  The points are placed so that the family crossing the arc more
    steeply (the larger ``tan(gamma)``, whose lines are the sparser) leaves it evenly spaced:
    ``d theta`` proportional to ``1 / max(tan(gamma_alpha), tan(gamma_beta))``.  Near the wall
    that is the alpha family, ``tan(gamma)`` about 3 times its value on the axis when the wall
    friction nears the radial top's limit (where the beta lines leaving the last intervals
    graze the arc, ``gamma_beta -> 0``): the points are denser there, the coarsest cells of the
    net, next to the wall, finer, and the error that crossed the narrowest gap of the beta
    bundle from those intervals (the fold of docs/solvable_domain.md) smaller.  Far from the
    limit the density is nearly uniform (uniform at ``phi_w = 0``).
    """
    theta = np.linspace(0.0, field.theta_w, _ARC_SAMPLES)
    delta = field.psi(theta) - theta  # psi - theta: the major principal direction from the ray
    # tan(gamma) = |cot(angle from the ray)| for each family (directions psi - eps, psi + eps),
    # finite where a characteristic is radial (a fully rough wall: the arc is then characteristic
    # at the wall, which CauchyData reports)
    density = np.maximum(*(np.abs(np.cos(a)) / np.maximum(np.abs(np.sin(a)), 1e-12)
                           for a in (delta - eps, delta + eps)))
    cumulative = np.concatenate(([0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * np.diff(theta))))
    angles = np.interp(np.linspace(0.0, cumulative[-1], intervals + 1), cumulative, theta)
    angles[0], angles[-1] = 0.0, field.theta_w
    return angles
