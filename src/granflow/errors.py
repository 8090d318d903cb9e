"""Exceptions raised by granflow.

Two kinds of failure are kept apart because users react to them differently:

* :class:`ParameterError` -- the input is outside the range where the problem is defined
  (the command line exits with status 2);
* :class:`NumericalError` and its subclasses -- the input is valid but the computation could
  not be completed (the command line exits with status 1).  Each carries the place where it
  happened so that a user can see *where* a net folded or a Newton iteration failed.
"""

from __future__ import annotations


class GranflowError(Exception):
    """Base class of every error granflow raises on purpose."""


class ParameterError(GranflowError, ValueError):
    """An input parameter is outside its valid range.

    Parameters
    ----------
    name : str
        The parameter, as the user spells it (``theta_w``, ``--outlet-width`` ...).
    message : str
        What is wrong and what the valid range is.
    """

    def __init__(self, name: str, message: str):
        self.name = name
        #: the message without the parameter's name in front
        self.detail = message
        super().__init__(f"{name}: {message}")


class NumericalError(GranflowError, RuntimeError):
    """The computation failed for valid input.

    Two kinds are told apart by :attr:`limit`.  A failure with a ``limit`` is a named physical
    limit: the continuum problem has no solution of the implemented structure for these inputs
    (each is listed in :data:`PHYSICAL_LIMITS` and in docs/solvable_domain.md).  A failure
    without one, for input inside the solvable domain, is a failure of the solver.

    Parameters
    ----------
    message : str
        What failed, with the solver's detail (the exception's ``str``).
    where : str, optional
        The region, node or point where it failed (appended to the message).
    point : tuple of float, optional
        ``(x, y)`` of the failure, when it has one.
    limit : str, optional
        The key in :data:`PHYSICAL_LIMITS` of the physical limit reached.
    """

    #: What failed, in the words of a silo designer (the first part of :meth:`explain`).
    plain = "the stress field could not be computed"

    def __init__(self, message: str, where: str | None = None, point=None, limit: str | None = None):
        if limit is not None and limit not in PHYSICAL_LIMITS:
            raise KeyError(f"unknown physical limit {limit!r}")
        self.where = where
        self.point = None if point is None else (float(point[0]), float(point[1]))
        self.limit = limit
        text = message
        if where:
            text += f" ({where})"
        if self.point is not None:
            text += f" at x={self.point[0]:.6g} m, y={self.point[1]:.6g} m"
        super().__init__(text)

    #: Set by the command line from :func:`granflow.limits.documented_domain`: ``""`` inside the
    #: solvable domain, else why the inputs lie outside it; ``None`` when not decided.
    outside_domain: str | None = None

    def at_limit(self, limit: str) -> "NumericalError":
        """This error, marked as the physical limit ``limit`` (a key of :data:`PHYSICAL_LIMITS`)."""
        if limit not in PHYSICAL_LIMITS:
            raise KeyError(f"unknown physical limit {limit!r}")
        self.limit = limit
        return self

    def explain(self) -> str:
        """One line for a designer: what failed, where (height above the apex and distance
        from the axis) and what can be changed.  The solver's detail stays in ``str(self)``."""
        place = ""
        if self.point is not None:
            place = f" at {self.point[0]:.3g} m above the apex, {abs(self.point[1]):.3g} m from the axis"
        if self.limit is not None:
            what, change = PHYSICAL_LIMITS[self.limit]
            return f"{what}{place}. {change}"
        outside = getattr(self, "outside_domain", None)
        if outside is None:  # not decided (the Python API): say what each answer means
            return (f"{self.plain}{place}. Inside the solvable domain (docs/solvable_domain.md) this is a "
                    "solver failure: please report it with the command line")
        if outside:
            return (f"{self.plain}{place}. These inputs lie outside the solvable domain of "
                    f"docs/solvable_domain.md: {outside}")
        return (f"{self.plain}{place}. These inputs lie inside the solvable domain, so this is a solver "
                "failure: please report it with the command line")


#: The physical limits a valid case can reach: key -> (what happens, what the user can change).
#: Each is a place where the continuum problem has no solution of the implemented structure;
#: the table of docs/solvable_domain.md names the same keys.
PHYSICAL_LIMITS = {
    "radial_top_characteristic": (
        "the radial top cannot carry the radial field here: the top arc is a stress characteristic "
        "near the wall (the wall friction is too high for the radial top)",
        "Use --top flat, or a wall friction below the limit (about 19 deg at phi = 30 deg)"),
    "deep_top_characteristic": (
        "the deep top cannot carry the bin's depth-invariant field here: its passive state makes the "
        "horizontal top a stress characteristic near the wall (the wall friction is too high for the "
        "passive deep top)",
        "Use a wall friction below the limit (about 19 deg at phi = 30 deg), --state filling, or --top flat"),
    "no_admissible_line": (
        "no stress discontinuity that the material admits can leave this corner: the states on "
        "its two sides cannot be joined",
        "The hopper is too flat or the wall too rough for this structure: try a steeper hopper "
        "(smaller --theta-w) or less wall friction"),
    "cone_largest_jump": (
        "conical hopper: the first stress discontinuity reaches the largest jump a discontinuity "
        "can carry before it reaches the axis, so the wedge's pattern of lines has no conical "
        "counterpart here",
        "Use --top radial for the cone's radial field, or a wedge (--geometry wedge)"),
    "cone_axis_region": (
        "conical hopper: a stress discontinuity reaches the axis, but the region below it cannot be "
        "completed next to the axis (its hoop stress is singular there), so the wedge's pattern of "
        "lines has no conical counterpart here",
        "Use a wedge (--geometry wedge), or --top radial for the cone's radial field"),
    "filling_characteristic_corner": (
        "filling under a free surface: the wall state lies just past the top state, where the "
        "discontinuity from the top corner has shrunk to a characteristic (zero strength); the "
        "continuous corner field this needs is not built",
        "A wall friction outside this narrow band (about 28.6-28.86 deg at theta_w = 23, phi = 30), or a "
        "small surcharge, solves"),
    "cone_rough_filling_envelope": (
        "conical hopper, fully rough wall, filling: the wall is the envelope of the stress "
        "characteristics leaving it, and below this height they stop curving into the material, so "
        "the wall's rough state cannot be carried further down",
        "A wall friction below phi, a higher outlet, or a wedge solves"),
    "cone_rough_free_surface": (
        "conical hopper with a fully rough wall under a free surface: the corner region folds in "
        "the thin layer next to the wall",
        "Give a small surcharge, a wall friction below phi, or use a wedge"),
}


class CharacteristicCurveError(NumericalError):
    """Initial or boundary data lie on a curve that is (partly) characteristic.

    Cauchy data on such a curve do not determine a solution: one family of characteristics
    runs along the curve instead of leaving it.
    """

    plain = "a boundary or a stress discontinuity runs along a stress characteristic, so it does not determine the stress field"


class CrossingCharacteristicsError(NumericalError):
    """Two characteristics of one family cross: the net folds and the field is multivalued."""

    plain = "the stress characteristics fold (the computed field would take two values at one point)"


class ConvergenceError(NumericalError):
    """An iteration (unit-process corrector, Newton, shooting) did not converge."""

    plain = "an iteration of the solver did not converge"


class BinStop(NumericalError):
    """A silo solved down to its transition only: the bin's field is computed, the hopper's below
    it is not (the subclasses say why).  :attr:`transition` is the summary's ``transition`` entry,
    :attr:`bin_wall` the bin's wall table down to the transition, :attr:`inputs` the run's."""

    plain = "the silo's bin is computed, the hopper below it is not"

    def __init__(self, transition: dict, point, bin_wall: dict | None = None, inputs: dict | None = None):
        super().__init__(self.plain, "transition", point)
        self.transition = transition
        #: the bin's wall table from its top corner down to the transition (``x, y, s, sigma_n,
        #: tau``, arrays; at every jump two rows), the last row at the transition itself
        self.bin_wall = bin_wall
        #: the run's inputs (:meth:`granflow.problem.HopperProblem.inputs`)
        self.inputs = inputs

    def explain(self) -> str:
        return f"{self.plain} (the transition is {self.point[0]:.3g} m above the apex)"


class TransitionSwitchError(BinStop):
    """Discharge of a silo with an active bin over the passive hopper (``bin_state = active``):
    the bin and the values the jump conditions fix at the transition are computed
    (:attr:`transition`, the summary's ``transition`` entry), the hopper's field below the switch
    is not: the switch line's shape is not determined by the static problem (docs/silo.md)."""

    plain = ("active bin over a passive hopper: the bin and the transition values are computed, but the "
             "hopper's field below the switch of state is not built (the switch line's shape is an open "
             "question, docs/silo.md); --bin-state passive --top deep solves the passive silo under the bin's exact "
             "deep field, --state filling the filling silo")


class CrossingLinesError(BinStop):
    """Discharge of a passive bin under a flat top (``bin_state = passive``): the bin's lines,
    zigzagging from its top corner between the wall and the axis, are computed down to the
    transition (:attr:`bin_wall`: the saw-tooth wall stress), but the line that the transition
    starts would cross one of them, and crossing discontinuities are not built (docs/silo.md)."""

    plain = ("passive bin under a flat top: the bin's discontinuities and wall stress are computed down to the "
             "transition, but the line from the transition would cross one of them, and crossing "
             "discontinuities are not built (docs/silo.md); --top deep solves the passive silo under the bin's "
             "exact deep field, --state filling the filling silo")


class NoSolutionError(ParameterError):
    """No solution of the requested kind exists for these parameters (e.g. no radial field)."""

    def __init__(self, name: str, message: str):
        super().__init__(name, message)


class ConfigError(ParameterError):
    """A configuration file or a sweep cannot be used: unreadable, not TOML, an unknown key, a
    value of the wrong type or bad sweep syntax.  The message is the whole line (it names the
    file or key itself)."""

    def __init__(self, message: str, name: str = "config"):
        self.name = name
        self.detail = message
        GranflowError.__init__(self, message)
