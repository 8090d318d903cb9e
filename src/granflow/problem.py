"""Problem layer: immutable descriptions of what is to be solved.

Angles are given in degrees here (as users give them) and converted once, in the properties
ending in ``_rad``.  Every constructor validates its input and raises
:class:`~granflow.errors.ParameterError` naming the parameter (with the spelling of the TOML
key / command-line option) and its valid range.  Change a problem with
:func:`dataclasses.replace`.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass, field

import numpy as np

from ._ranges import DEFAULT_RESOLUTION, MAX_RESOLUTION, MIN_RESOLUTION
from .errors import ParameterError
from .physics import normalise_state

TOPS = ("flat", "radial", "deep")
#: The bin's stress state in discharge (the filling state is active in bin and hopper).
BIN_STATES = ("active", "passive")
#: Upper bounds of the dimensional inputs: far beyond any silo, and below magnitudes whose
#: products overflow (``--surcharge 1e308`` gave NaN in the first node).  Surcharge: 100 MPa
#: crushes every bulk solid; density: above the densest element (osmium, 22 590 kg/m^3); g:
#: 1000 g, beyond the largest geotechnical centrifuges (a few hundred g); inlet velocity: the
#: model is quasi-static (discharge speeds are mm/s to m/s); widths: 1 km.
MAX_SURCHARGE = 1e8
MAX_DENSITY = 30_000.0
MAX_G = 10_000.0
MAX_INLET_VELOCITY = 100.0
MAX_WIDTH = 1000.0
#: The inlet velocity of the filling state, which computes no velocity: the only value accepted
#: there, so that ``summary.json`` never records a velocity that had no effect.
DEFAULT_INLET_VELOCITY = 0.1
#: Hopper geometries: a plane (wedge) hopper or an axisymmetric (conical) one.
GEOMETRIES = ("wedge", "conical")


def _check_range(name, value, low, high, unit="degrees", low_open=True, high_open=True):
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise ParameterError(name, f"must be a finite number, got {value!r}")
    ok_low = value > low if low_open else value >= low
    ok_high = value < high if high_open else value <= high
    if not (ok_low and ok_high):
        lb = "(" if low_open else "["
        rb = ")" if high_open else "]"
        raise ParameterError(name, f"must lie in {lb}{low:g}, {high:g}{rb} {unit}, got {value:g}")


@dataclass(frozen=True)
class Material:
    """A cohesionless Coulomb bulk solid.

    Parameters
    ----------
    phi : float
        Angle of internal friction, degrees, in (0, 90).
    density : float
        Bulk density, kg/m^3, in [0, 30000] (1500 is typical of sand, cement or dense grain).
    g : float
        Gravitational acceleration, m/s^2, in [0, 10000].
    """

    phi: float = 30.0
    density: float = 1500.0
    g: float = 9.81

    def __post_init__(self):
        _check_range("phi", self.phi, 0.0, 90.0)
        _check_range("density", self.density, 0.0, MAX_DENSITY, unit="kg/m^3", low_open=False, high_open=False)
        _check_range("g", self.g, 0.0, MAX_G, unit="m/s^2", low_open=False, high_open=False)

    @property
    def phi_rad(self) -> float:
        return math.radians(self.phi)

    @property
    def unit_weight(self) -> float:
        """``rho g``, N/m^3."""
        return self.density * self.g


@dataclass(frozen=True)
class WallSegment:
    """A straight piece of the right wall (a cone's meridian), from its upper end ``top`` down to
    its lower end ``bottom`` (``(x, y)`` in m, ``x`` up from the apex, ``y`` from the axis), with
    the wall friction angle ``phi_w`` (degrees).  A hopper's wall is inclined (its line passes
    through the apex); a bin's is vertical.  ``angle`` (radians), if given, is the half-angle the
    ends were computed from (kept exact instead of recomputed from them)."""

    top: tuple
    bottom: tuple
    phi_w: float
    angle: float | None = None

    @property
    def half_angle(self) -> float:
        """Angle between the segment and the axis, radians (``theta_w`` of a hopper, 0 for a bin)."""
        if self.angle is not None:
            return self.angle
        return math.atan2(self.top[1] - self.bottom[1], self.top[0] - self.bottom[0])

    @property
    def phi_w_rad(self) -> float:
        return math.radians(self.phi_w)

    @property
    def up(self) -> tuple:
        """Unit vector along the segment, upward."""
        return (math.cos(self.half_angle), math.sin(self.half_angle))

    @property
    def outward_normal(self) -> float:
        """Angle from ``x`` of the normal pointing out of the material (into the wall)."""
        return self.half_angle + 0.5 * math.pi

    @property
    def line(self) -> tuple:
        """``(point, direction)`` of the segment's line: through the apex for an inclined segment
        (where the line meets the axis), through its lower end for a vertical one."""
        angle = self.half_angle
        if angle == 0.0:
            return (self.bottom, self.up)
        return ((self.bottom[0] - self.bottom[1] / math.tan(angle), 0.0), self.up)

    def y_at(self, x):
        """``y`` of the segment's line at height ``x`` (beyond its ends as well)."""
        (px, py), (dx, dy) = self.line
        return py + (x - px) * dy / dx


@dataclass(frozen=True)
class Container:
    """The container as data: the right wall as straight segments from the top corner down to the
    outlet (a hopper: one inclined segment; a bin above it adds a vertical one), the flat top at
    the first segment's upper end and the outlet section at the last one's lower end.  The
    solver takes the top corner, the wall's states and the vertices between segments from here."""

    segments: tuple
    axisymmetric: bool = False

    def __post_init__(self):
        if not self.segments:
            raise ParameterError("segments", "a container needs at least one wall segment")
        for upper, lower in zip(self.segments, self.segments[1:]):
            if tuple(upper.bottom) != tuple(lower.top):
                raise ParameterError("segments", f"wall segments must join: {upper.bottom} is not {lower.top}")

    @property
    def top_corner(self) -> tuple:
        return tuple(self.segments[0].top)

    @property
    def outlet_corner(self) -> tuple:
        return tuple(self.segments[-1].bottom)

    @property
    def x_top(self) -> float:
        return float(self.segments[0].top[0])

    @property
    def x_outlet(self) -> float:
        return float(self.segments[-1].bottom[0])

    @property
    def joints(self) -> tuple:
        """The wall vertices between segments, from the top down (none for a hopper alone)."""
        return tuple(tuple(s.bottom) for s in self.segments[:-1])

    def segment_at(self, x) -> WallSegment:
        """The segment at height ``x`` (the first or last one beyond the wall's ends)."""
        for segment in self.segments:
            if x >= segment.bottom[0]:
                return segment
        return self.segments[-1]

    def segment_index(self, x) -> np.ndarray:
        """The index of the segment at each height ``x`` (an array; a joint belongs to the
        segment above it, heights beyond the wall's ends to the first or last segment)."""
        x = np.asarray(x, dtype=float)
        index = np.full(x.shape, len(self.segments) - 1, dtype=np.int64)
        for i in range(len(self.segments) - 2, -1, -1):
            index[x >= self.segments[i].bottom[0]] = i
        return index

    def row_angles(self, x) -> np.ndarray:
        """The angle from the vertical of the wall (radians) at each row of a wall table (``x``
        from the top down): each row on its segment (:meth:`segment_index`); at a joint, where the
        table has a row for each side, the first row on the upper segment, the others on the lower."""
        x = np.asarray(x, dtype=float)
        index = self.segment_index(x)
        for i, joint in enumerate(self.joints):
            at = np.flatnonzero(x == joint[0])
            index[at[1:]] = i + 1
        return np.array([segment.half_angle for segment in self.segments])[index]

    def arc_length(self, x, y):
        """Distance along the wall from the top corner to the wall points ``(x, y)``, m (arrays;
        each point measured on the segment at its height, :meth:`segment_index`)."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        index = self.segment_index(x)
        s = np.empty(np.broadcast(x, y).shape)
        before = 0.0
        for i, segment in enumerate(self.segments):
            on = index == i
            s[on] = before + np.hypot(x[on] - segment.top[0], y[on] - segment.top[1])
            before += math.hypot(segment.top[0] - segment.bottom[0], segment.top[1] - segment.bottom[1])
        return s

    def wall_y(self, x):
        """The wall's ``y`` at heights ``x`` (an array; each segment's line continued beyond the
        wall's ends)."""
        x = np.asarray(x, dtype=float)
        y = self.segments[-1].y_at(x)
        for segment in reversed(self.segments[:-1]):
            y = np.where(x >= segment.bottom[0], segment.y_at(x), y)
        return y


@dataclass(frozen=True)
class Hopper:
    """A symmetric hopper with straight walls meeting at the apex below the outlet: a wedge or a cone
    (``kind``; ``WedgeHopper`` is the deprecated name of this class, kept for one release).

    ``x`` is measured upward from the apex, ``y`` from the axis; the right wall (the cone's
    meridian) is ``y = x tan(theta_w)``.

    Parameters
    ----------
    theta_w : float
        Half-angle between wall and vertical, degrees, in (0, 90).
    phi_w : float
        Wall friction angle, degrees, >= 0 and < 90 (``phi_w >= phi`` is a fully rough wall).
    top_width, outlet_width : float
        Full widths at the top and at the outlet, m; ``0 < outlet_width < top_width <= 1000``.  For a
        cone, the diameters.
    kind : str
        ``"wedge"`` (plane strain, default) or ``"conical"`` (axisymmetric about ``x``, Haar-von
        Karman hoop stress).  The input key and command-line option is ``geometry``.
    bin_height : float
        Height of a bin of vertical walls standing on the hopper, m, in [0, 1000] (0, the
        default: the hopper alone).  The bin's width is ``top_width`` and its walls have the
        hopper's ``phi_w``; it spans ``x_top < x <= x_top + bin_height`` (a cylinder above a cone).
    """

    theta_w: float = 23.0
    phi_w: float = 11.5
    top_width: float = 2.0
    outlet_width: float = 0.2
    kind: str = "wedge"
    bin_height: float = 0.0

    def __post_init__(self):
        if self.kind not in GEOMETRIES:
            raise ParameterError("geometry", f"must be one of {', '.join(GEOMETRIES)}, got {self.kind!r}")
        _check_range("theta_w", self.theta_w, 0.0, 90.0)
        _check_range("phi_w", self.phi_w, 0.0, 90.0, low_open=False)
        _check_range("top_width", self.top_width, 0.0, MAX_WIDTH, unit="m", high_open=False)
        _check_range("outlet_width", self.outlet_width, 0.0, MAX_WIDTH, unit="m", high_open=False)
        _check_range("bin_height", self.bin_height, 0.0, MAX_WIDTH, unit="m", low_open=False, high_open=False)
        if not self.outlet_width < self.top_width:
            raise ParameterError(
                "outlet_width",
                f"must be narrower than top_width ({self.top_width:g} m), got {self.outlet_width:g} m",
            )

    @property
    def conical(self) -> bool:
        """True for the axisymmetric (conical) hopper."""
        return self.kind == "conical"

    @property
    def theta_w_rad(self) -> float:
        return math.radians(self.theta_w)

    @property
    def phi_w_rad(self) -> float:
        return math.radians(self.phi_w)

    @property
    def x_top(self) -> float:
        """Height of the hopper's top corners above the apex (the transition of a silo), m."""
        return 0.5 * self.top_width / math.tan(self.theta_w_rad)

    @property
    def x_outlet(self) -> float:
        """Height of the outlet section above the apex, m."""
        return 0.5 * self.outlet_width / math.tan(self.theta_w_rad)

    @property
    def wall_outward_normal(self) -> float:
        """Angle from x of the right wall's normal pointing out of the material (into the wall)."""
        return self.theta_w_rad + 0.5 * math.pi

    @property
    def has_bin(self) -> bool:
        """True for a silo: a bin of vertical walls above the hopper."""
        return self.bin_height > 0.0

    @property
    def x_material_top(self) -> float:
        """Height of the top surface above the apex, m: the bin's top, or the hopper's."""
        return self.x_top + self.bin_height

    @property
    def container(self) -> Container:
        """The hopper as a :class:`Container`: one inclined wall segment from the top corner to the
        outlet, below a vertical one for a bin (``bin_height > 0``)."""
        half = 0.5 * self.top_width
        segment = WallSegment((self.x_top, half), (self.x_outlet, 0.5 * self.outlet_width),
                              self.phi_w, self.theta_w_rad)
        if not self.has_bin:
            return Container((segment,), self.conical)
        wall = WallSegment((self.x_top + self.bin_height, half), (self.x_top, half), self.phi_w, 0.0)
        return Container((wall, segment), self.conical)


class WedgeHopper(Hopper):
    """Deprecated name of :class:`Hopper` (it is a wedge or a cone, by ``kind``), kept for one
    release: constructing one warns ``DeprecationWarning`` and gives a :class:`Hopper`'s fields."""

    def __post_init__(self):
        warnings.warn("granflow.WedgeHopper is deprecated and will be removed in the next release: use "
                      "granflow.Hopper (a wedge or a cone, by kind)", DeprecationWarning, stacklevel=3)
        super().__post_init__()


@dataclass(frozen=True)
class HopperProblem:
    """The hopper problem: material, geometry, top boundary, state and discretisation.

    Parameters
    ----------
    material : Material
    geometry : Hopper
    top : str
        ``flat`` (default): a horizontal top surface at the height of the top corners carrying
        ``surcharge``; ``radial``: a top arc ``r = R`` through the top corners carrying the
        Jenike radial stress field as Cauchy data (the verification problem, discharge only);
        ``deep``: the exact depth-invariant field of the bin (:func:`granflow.exact.deep_bin_field`)
        as Cauchy data on the top of the bin (the verification problem of a silo; needs a bin).
    state : str
        ``discharge`` (passive) or ``filling`` (active).
    bin_state : str
        The bin's state in discharge (with a bin): ``active`` (default: an active bin over the
        passive hopper, the switch at the transition) or ``passive`` (passive in both).  The
        filling state is active in both and takes the default only.
    surcharge : float
        Vertical pressure on a flat top surface, Pa, in [0, 1e8]; 0 with the radial top.
    resolution : int
        Number of intervals along the initial data line; node spacing is proportional to
        ``1/resolution`` (default ``DEFAULT_RESOLUTION``).
    inlet_velocity : float
        Speed of descent of the material at the top, m/s, in (0, 100] (discharge; the velocity
        field is linear in it).  The filling state computes no velocity and takes only the
        default, ``DEFAULT_INLET_VELOCITY``.
    """

    material: Material = field(default_factory=Material)
    geometry: Hopper = field(default_factory=Hopper)
    top: str = "flat"
    state: str = "discharge"
    surcharge: float = 0.0
    resolution: int = DEFAULT_RESOLUTION
    inlet_velocity: float = DEFAULT_INLET_VELOCITY
    bin_state: str = "active"

    def __post_init__(self):
        if self.top not in TOPS:
            raise ParameterError("top", f"must be one of {', '.join(TOPS)}, got {self.top!r}")
        normalise_state(self.state)
        if self.bin_state not in BIN_STATES:
            raise ParameterError("bin_state", f"must be one of {', '.join(BIN_STATES)}, got {self.bin_state!r}")
        _check_range("surcharge", self.surcharge, 0.0, MAX_SURCHARGE, unit="Pa", low_open=False, high_open=False)
        _check_range("inlet_velocity", self.inlet_velocity, 0.0, MAX_INLET_VELOCITY, unit="m/s", high_open=False)
        if (not isinstance(self.resolution, int) or isinstance(self.resolution, bool)
                or not MIN_RESOLUTION <= self.resolution <= MAX_RESOLUTION):
            raise ParameterError(
                "resolution",
                f"must be an integer in [{MIN_RESOLUTION}, {MAX_RESOLUTION}], got {self.resolution!r}",
            )
        self._check_inputs_take_effect()

    def _check_inputs_take_effect(self):
        """Refuse inputs the chosen problem would ignore (``summary.json`` records every input,
        so an ignored one would be a false record)."""
        if self.top == "radial":
            if not self.passive:
                raise ParameterError("state", "the radial top exists for the discharge state only (no radial "
                                     "field of the filling state exists in a converging hopper); use --top flat for filling")
            if self.surcharge != 0.0:
                raise ParameterError("surcharge", f"must be 0 with --top radial (the radial top carries the radial "
                                     f"field, not a surcharge), got {self.surcharge:g} Pa; use --top flat for a "
                                     "surcharge")
            if self.material.unit_weight == 0.0:
                raise ParameterError("density", "the radial top's field p = rho g r s(theta) vanishes without weight: "
                                     "density and g must be > 0 with --top radial")
        self._check_bin_inputs()
        if not self.passive and self.inlet_velocity != DEFAULT_INLET_VELOCITY:
            raise ParameterError("inlet_velocity", f"the filling state is at rest (no velocity is computed): leave "
                                 f"inlet_velocity at its default {DEFAULT_INLET_VELOCITY:g} m/s, got "
                                 f"{self.inlet_velocity:g} m/s")

    def _check_bin_inputs(self):
        geo = self.geometry
        if self.top == "radial" and geo.has_bin:
            raise ParameterError("top", "the radial top is the hopper's own top: with --bin-height > 0 use --top flat "
                                 "or --top deep")
        if self.top == "deep":
            if not geo.has_bin:
                raise ParameterError("top", "the deep top is the top of a bin: give --bin-height > 0")
            if self.surcharge != 0.0:
                raise ParameterError("surcharge", f"must be 0 with --top deep (the deep top carries the bin's exact "
                                     f"field, not a surcharge), got {self.surcharge:g} Pa")
            if self.material.unit_weight == 0.0:
                raise ParameterError("density", "the deep bin field is carried by weight: density and g must be > 0 "
                                     "with --top deep")
            if geo.phi_w == 0.0:
                raise ParameterError("phi_w", "must be > 0 with --top deep (a frictionless bin wall carries no "
                                     "weight: the deep field's pressure is infinite), in (0, 90) degrees")
        if self.bin_state != "active":
            if not geo.has_bin:
                raise ParameterError("bin_state", "applies to a bin: give --bin-height > 0, or leave bin_state at "
                                     "its default 'active'")
            if not self.passive:
                raise ParameterError("bin_state", "the filling state is active in bin and hopper: leave bin_state "
                                     "at its default 'active'")

    @property
    def passive(self) -> bool:
        return normalise_state(self.state) == "passive"

    @property
    def bin_passive(self) -> bool:
        """True if the bin is in the passive state (discharge with ``bin_state = passive``)."""
        return self.passive and self.bin_state == "passive"

    @property
    def switch(self) -> bool:
        """True for an active bin over a passive hopper (discharge of a silo, ``bin_state = active``)."""
        return self.geometry.has_bin and self.passive and self.bin_state == "active"

    def inputs(self) -> dict:
        """The effective inputs as a flat dict keyed like the command-line options."""
        out = {}
        out.update(asdict(self.material))
        out.update(asdict(self.geometry))
        out["geometry"] = out.pop("kind")
        out.update(top=self.top, state=self.state, surcharge=self.surcharge, resolution=self.resolution,
                   inlet_velocity=self.inlet_velocity, bin_state=self.bin_state)
        return out

    @classmethod
    def from_inputs(cls, **kw) -> "HopperProblem":
        """Build a problem from flat keyword inputs (the names of :meth:`inputs`)."""
        material_keys = {"phi", "density", "g"}
        geometry_keys = {"theta_w", "phi_w", "top_width", "outlet_width", "bin_height"}
        own_keys = {"top", "state", "surcharge", "resolution", "inlet_velocity", "bin_state"}
        unknown = set(kw) - material_keys - geometry_keys - own_keys - {"geometry"}
        if unknown:
            raise ParameterError(sorted(unknown)[0], "unknown input")
        material = Material(**{k: kw[k] for k in material_keys if k in kw})
        shape = {"kind": kw["geometry"]} if "geometry" in kw else {}
        geometry = Hopper(**{k: kw[k] for k in geometry_keys if k in kw}, **shape)
        return cls(material=material, geometry=geometry, **{k: kw[k] for k in own_keys if k in kw})
