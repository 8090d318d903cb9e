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

    Parameters
    ----------
    message : str
        What failed.
    where : str, optional
        The region, node or point where it failed (appended to the message).
    point : tuple of float, optional
        ``(x, y)`` of the failure, when it has one.
    """

    def __init__(self, message: str, where: str | None = None, point=None):
        self.where = where
        self.point = None if point is None else (float(point[0]), float(point[1]))
        text = message
        if where:
            text += f" ({where})"
        if self.point is not None:
            text += f" at x={self.point[0]:.6g} m, y={self.point[1]:.6g} m"
        super().__init__(text)


class CharacteristicCurveError(NumericalError):
    """Initial or boundary data lie on a curve that is (partly) characteristic.

    Cauchy data on such a curve do not determine a solution: one family of characteristics
    runs along the curve instead of leaving it.
    """


class CrossingCharacteristicsError(NumericalError):
    """Two characteristics of one family cross: the net folds and the field is multivalued."""


class ConvergenceError(NumericalError):
    """An iteration (unit-process corrector, Newton, shooting) did not converge."""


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
