"""The vocabulary of the physics layer: stress states and geometries, and their accepted spellings.

The user-facing words are ``discharge`` / ``filling`` (the stress state) and ``wedge`` / ``conical``
(the geometry).  Internally the layer keeps the classical names of soil mechanics: the constant
:data:`PASSIVE` (``"passive"``) is the state of **discharge** (converging flow, horizontal compression
dominant) and :data:`ACTIVE` (``"active"``) the state of **filling**; :data:`PLANE` (``"plane"``) is the
**wedge** (plane strain) and :data:`AXISYMMETRIC` (``"axisymmetric"``) the **conical** hopper.  Both
spellings are accepted everywhere, case-insensitively.
"""

from __future__ import annotations

from ..errors import ParameterError

#: The state of discharge (the user word); passive in soil mechanics.
PASSIVE = "passive"
#: The state of filling (the user word); active in soil mechanics.
ACTIVE = "active"
_STATE_ALIASES = {"passive": PASSIVE, "discharge": PASSIVE, "active": ACTIVE, "filling": ACTIVE}
#: The wedge (the user word): plane strain.
PLANE = "plane"
#: The conical hopper (the user word): axisymmetric.
AXISYMMETRIC = "axisymmetric"
_GEOMETRY_ALIASES = {"plane": PLANE, "wedge": PLANE, "axisymmetric": AXISYMMETRIC, "conical": AXISYMMETRIC,
                     "cone": AXISYMMETRIC}


def _alias(table, name, what, value, choices):
    """``table[value]`` (case-insensitive), else a ParameterError for ``name`` listing ``choices``."""
    try:
        return table[str(value).lower()]
    except KeyError:
        raise ParameterError(name, f"unknown {what} {value!r}; use {choices}") from None

def normalise_state(state: str) -> str:
    """Return ``"passive"`` or ``"active"`` for the accepted spellings of a stress state.

    ``discharge`` is the passive state (converging flow, horizontal compression dominant) and
    ``filling`` the active one.
    """
    return _alias(_STATE_ALIASES, "state", "stress state", state, "discharge (passive) or filling (active)")

def normalise_geometry(geometry: str) -> str:
    """Return ``"plane"`` or ``"axisymmetric"`` for the accepted spellings of a geometry.

    ``wedge`` is plane strain, ``conical`` (or ``cone``) axisymmetric.
    """
    return _alias(_GEOMETRY_ALIASES, "geometry", "geometry", geometry, "wedge (plane) or conical (axisymmetric)")
