"""The entry of the layer: :func:`solve_hopper`, from a problem to a result (stress, then the
velocity in discharge, then assembly), the radial top's single region, and the timer that
keeps numba's compilation out of ``runtime_s``."""

from __future__ import annotations

import math
import time

import numpy as np

from .. import exact
from ..errors import CharacteristicCurveError, ParameterError
from ..limits import check_memory
from ..net import CauchyData, LineBoundary, march
from ..physics import axis_psi, wall_psi
from ..problem import HopperProblem
from ..results import HopperResult
from .assemble import _assemble
from .geometry import MAX_GENERATIONS, _law
from .regions import _solve_flat_top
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
        elif problem.top == "flat":
            solution = _solve_flat_top(problem)
        else:  # pragma: no cover - HopperProblem validates `top`
            raise ParameterError("top", f"unknown top {problem.top!r}")
        if problem.passive:
            _solve_velocity(problem, solution)
    compile_s = compiling.duration if compiling.done else 0.0
    solution["compile_s"] = compile_s
    solution["runtime_s"] = time.perf_counter() - start - compile_s
    return _assemble(problem, solution)


def _kernel_compile_timer():
    """A context that measures the time numba spends compiling the kernels inside it (numba's
    ``numba:compile`` event, nested calls counted once: :class:`numba.core.event.TimingListener`),
    so that ``runtime_s`` is the solve alone; loading them from numba's disk cache fires no such
    event and stays in ``runtime_s``."""
    from numba.core import event

    return event.install_listener("numba:compile", event.TimingListener())


def _solve_radial_top(problem: HopperProblem) -> dict:
    """The verification problem: the Jenike radial field as Cauchy data on the arc r = R."""
    mat, geo = problem.material, problem.geometry
    if not problem.passive:
        raise ParameterError(
            "state", "the radial top exists for the discharge state only (no active radial field "
            "exists in a converging hopper); use --top flat for filling"
        )
    law = _law(problem)
    theta_w = geo.theta_w_rad
    field = exact.radial_field(theta_w, mat.phi_rad, geo.phi_w_rad, geometry=geo.kind)
    radius = 0.5 * geo.top_width / math.sin(theta_w)
    theta = np.linspace(0.0, theta_w, problem.resolution + 1)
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
    x_out = geo.x_outlet

    net = march(law, data.orientation, data.row(True, True), left=left, right=right,
                stop_below=x_out, max_generations=MAX_GENERATIONS, name="region 1")
    return {
        "law": law,
        "regions": [{"net": net, "left": left.name, "right": right.name, "top_corner_on_wall": True}],
        "wall_psi": psi_w,
        "radial": field,
        "radius": radius,
    }
