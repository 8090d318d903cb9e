"""The march of a region below a line (with the check that it reaches the outlet), and the diagnosis of a conical run whose line from the
wall cannot be continued toward the axis (docs/conical.md)."""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConvergenceError, NumericalError
from ..net.interpolate import TriangulatedField
from ..net import DiscontinuityBoundary, march
from .geometry import MAX_GENERATIONS


def _march_line_region(law, orientation, row, left, right, hopper, name, wall_line, limit=None,
                      keep_before_fold=False):
    """:func:`granflow.net.march` of a region down to the outlet; in a cone, a failure of the
    region below a line from the wall (``wall_line``) is explained by :func:`_conical_axis_failure`
    where that applies; any other failure is marked as the physical limit ``limit`` if given.
    ``keep_before_fold``: see :func:`granflow.net.march` (for a region that no finer seed can
    help: the Goursat region of a fully rough wall)."""
    try:
        net = march(law, orientation, row, left=left, right=right, stop_below=hopper.x_out,
                    max_generations=MAX_GENERATIONS, name=name, keep_before_fold=keep_before_fold)
        _check_outlet_reached(net, left, right, hopper, name)
        return net
    except NumericalError as exc:
        failure = _conical_axis_failure(wall_line, exc, law.phi) if law.axisymmetric and wall_line else None
        if failure is not None:
            raise failure from exc
        if limit is not None:
            raise exc.at_limit(limit)
        folded = _folded_upstream(left, right, exc)
        if folded is not None:
            raise folded from exc
        raise


def _folded_upstream(left, right, exc):
    """The error of a line that leaves an upstream net whose march stopped at a fold below its
    own line's end (``keep_before_fold``), or ``None``."""
    line = left if isinstance(left, DiscontinuityBoundary) else right
    plus = getattr(line, "plus", None)
    folded = getattr(plus, "folded_at", None)
    if folded is None or not isinstance(line, DiscontinuityBoundary):
        return None
    where, point = folded
    error = type(exc)(f"{exc}: the net of {plus.name} ends where its characteristics cross ({where}, "
                      f"at x={point[0]:.6g} m, y={point[1]:.6g} m), before {line.name} is complete")
    error.where, error.point = exc.where, exc.point  # (the message already says both)
    return error


#: points on the outlet between a line's end and the region's other boundary that must lie in its net
OUTLET_CHECK_POINTS = 64


def _check_outlet_reached(net, left, right, hopper, name):
    """Raise :class:`ConvergenceError` if the net of a region whose line ends on the outlet does
    not reach the outlet between the line's end and the region's other boundary (wall or axis).

    A line that meets the outlet goes on below it (so that the net covers the outlet level up
    to the line); where it cannot (a line within a fraction of a degree of a characteristic,
    whose neighbouring nodes lie within 1e-4 of a cell of it), the net beyond the characteristic
    that arrives at the line's last node leaves a sliver above the outlet uncovered.  Found
    here, the region is a failure of its own (marched again on a finer seed by the caller),
    not a gap found later where the outlet's force and flux are integrated.
    """
    line = left if isinstance(left, DiscontinuityBoundary) else right
    other = right if line is left else left
    if not isinstance(line, DiscontinuityBoundary) or line.end_on != "outlet" or not hopper.ends_at_outlet:
        return  # (a bin solved alone ends at the transition's height: nothing is integrated there)
    end = line.nodes[-1]
    y_other = hopper.x_out * hopper.tan_w if getattr(other, "name", "") == "wall" else 0.0
    ys = np.linspace(end["y"], y_other, OUTLET_CHECK_POINTS + 1)[1:-1]
    try:
        TriangulatedField(net, name=name).many(np.full_like(ys, hopper.x_out), ys)
    except NumericalError as exc:
        raise ConvergenceError(f"{line.name} cannot be continued past the outlet, and the net of {name} does not "
                               "reach the outlet next to its end", name, exc.point) from exc
    finally:
        net.release()


def _conical_axis_failure(line, cause, phi):
    """The error of a conical run whose line from the wall cannot be continued toward the axis.

    The line leaves the top corner as in the wedge, with the region below it (the wall region)
    on its minus side.  Near the point where it would meet the axis, that region's state has
    ``psi != 0`` (it is not the axis state), so its hoop terms ``~ p sin(psi) / y`` are not the
    axis's ``0/0`` but a finite number over ``y``: integrated along the characteristics that
    reach the line there (``int ds / y`` grows like ``ln(1/y)``) they lower ``p-`` against the
    Rankine state above the line.  A stress discontinuity cannot carry a ratio
    ``p- / p+`` below ``(1 - sin phi)/(1 + sin phi)``: that bound is reached when the line is a
    principal plane of both states (``psi`` jumps by 90 degrees; under the Rankine region, a
    horizontal line).  The line turns horizontal there, at a distance from the axis that
    converges under refinement (:func:`_line_turn_point`).  Past it the line can only go on along
    the other branch of the jump conditions (its jump beyond 90 degrees, the line turning back up
    toward the Rankine region), and it fails about 0.01 m further on.  The error says so and where (its ``point`` is the turn point, or the last line node if
    the line did not turn), with the cause.  A failure while the line is still far from the axis
    (beyond a quarter of its start's distance, and no turn) is not this one: ``None``, and the
    caller re-raises the region's own error.  In the filling state
    the line does reach the axis, but the region's net beyond it fails next to the axis for the
    same reason (hoop terms ~1/y of a state that is not the axis state).
    """
    last = line.nodes[-1]
    jump = math.degrees(last["psi_minus"] - last["psi_plus"])
    if line.end_on == "axis":
        # (the filling state: the line reaches the axis, and the region's net beyond it fails there)
        text = (f"conical hopper: {line.name} reaches the axis at x={last['x']:.4g} m (psi- - psi+ = "
                f"{jump:.1f} deg), but the region below it cannot be completed next to the axis: its psi "
                f"there is not the axis value, so its hoop-stress terms (~1/y) are singular, and the wedge's "
                f"structure of lines reflecting at the axis does not carry over to the cone (docs/conical.md); "
                f"cause: {cause}")
        return NumericalError(text, limit="cone_axis_region")
    turn = _line_turn_point(line)
    if turn is None and last["y"] > 0.25 * line.nodes[0]["y"]:
        return None  # not near the axis: the failure is the region's own (the caller re-raises it)
    if turn is None:
        text = (f"conical hopper: {line.name} cannot be continued toward the axis; near the axis the hoop-stress "
                f"terms (~1/y) of the region below it, whose psi is not the axis value, turn its minus-side "
                f"state (psi- - psi+ = {jump:.1f} deg at its last node, {len(line.nodes)} nodes), and the "
                f"wedge's structure of lines reflecting at the axis does not carry over to the cone "
                f"(docs/conical.md); cause: {cause}")
        return NumericalError(text, line.name, (last["x"], last["y"]), limit="cone_largest_jump")
    bound = (1.0 - math.sin(phi)) / (1.0 + math.sin(phi))
    near_axis = turn["y"] < 0.25 * line.nodes[0]["y"]
    where = ("; the wedge's lines reflecting at the axis have no conical counterpart" if near_axis else
             " (its jump was close to that bound from the vertex on)")
    text = (f"conical hopper: {line.name} cannot be continued toward the axis: the hoop-stress terms (~1/y) of "
            f"the region below it (psi not the axis value) lower p- until the jump is the largest a "
            f"discontinuity can carry (p-/p+ = (1 - sin phi)/(1 + sin phi) = {bound:.3f}, psi jumping 90 deg, "
            f"the line horizontal), {turn['y']:.3g} m from the axis{where} (docs/conical.md); "
            f"cause: {cause}")
    error = NumericalError(text, f"{line.name} turns horizontal", (turn["x"], turn["y"]), limit="cone_largest_jump")
    error.line_turn = turn
    return error


def _line_turn_point(line):
    """Where a line's ``psi`` jump passes 90 degrees (the line a principal plane of both states).

    Linear interpolation between the two line nodes on either side (extrapolation from the last
    two if the line failed within 15 degrees of the turn); ``None`` if it does not get there.
    Returns ``{"x", "y", "ratio"}``, ``ratio`` the smallest ``p-/p+`` up to there.
    """
    nodes = line.nodes
    jump = np.abs(np.array([n["psi_minus"] - n["psi_plus"] for n in nodes]))
    over = np.nonzero(jump >= 0.5 * math.pi)[0]
    if over.size:
        i = int(over[0])
    elif len(nodes) >= 2 and jump[-1] > math.radians(75.0) and jump[-1] > jump[-2]:
        i = len(nodes) - 1  # the line failed just before the turn: extrapolate from its last two nodes
    else:
        return None
    if i == 0:
        return None
    a, b = jump[i - 1], jump[i]
    t = (0.5 * math.pi - a) / (b - a)
    ratio = min(n["p_minus"] / n["p_plus"] for n in nodes[:i + 1])
    return {"x": nodes[i - 1]["x"] + t * (nodes[i]["x"] - nodes[i - 1]["x"]),
            "y": nodes[i - 1]["y"] + t * (nodes[i]["y"] - nodes[i - 1]["y"]), "ratio": ratio}
