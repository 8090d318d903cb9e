"""Problem layer: immutable descriptions of what is to be solved.

Angles are given in degrees here (as users give them) and converted once, in the properties
ending in ``_rad``.  Every constructor validates its input and raises
:class:`~granflow.errors.ParameterError` naming the parameter (with the spelling of the TOML
key / command-line option) and its valid range.  Change a problem with
:func:`dataclasses.replace`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from .errors import ParameterError
from .physics import normalise_state

DEFAULT_RESOLUTION = 24
MIN_RESOLUTION = 4
MAX_RESOLUTION = 4096
TOPS = ("flat", "radial")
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
class WedgeHopper:
    """A symmetric hopper with straight walls meeting at the apex below the outlet: a wedge or a cone.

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
    """

    theta_w: float = 23.0
    phi_w: float = 11.5
    top_width: float = 2.0
    outlet_width: float = 0.2
    kind: str = "wedge"

    def __post_init__(self):
        if self.kind not in GEOMETRIES:
            raise ParameterError("geometry", f"must be one of {', '.join(GEOMETRIES)}, got {self.kind!r}")
        _check_range("theta_w", self.theta_w, 0.0, 90.0)
        _check_range("phi_w", self.phi_w, 0.0, 90.0, low_open=False)
        _check_range("top_width", self.top_width, 0.0, MAX_WIDTH, unit="m", high_open=False)
        _check_range("outlet_width", self.outlet_width, 0.0, MAX_WIDTH, unit="m", high_open=False)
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
        """Height of the top corners above the apex, m."""
        return 0.5 * self.top_width / math.tan(self.theta_w_rad)

    @property
    def x_outlet(self) -> float:
        """Height of the outlet section above the apex, m."""
        return 0.5 * self.outlet_width / math.tan(self.theta_w_rad)

    @property
    def wall_outward_normal(self) -> float:
        """Angle from x of the right wall's normal pointing out of the material (into the wall)."""
        return self.theta_w_rad + 0.5 * math.pi


@dataclass(frozen=True)
class HopperProblem:
    """The hopper problem: material, geometry, top boundary, state and discretisation.

    Parameters
    ----------
    material : Material
    geometry : WedgeHopper
    top : str
        ``flat`` (default): a horizontal top surface at the height of the top corners carrying
        ``surcharge``; ``radial``: a top arc ``r = R`` through the top corners carrying the
        Jenike radial stress field as Cauchy data (the verification problem, discharge only).
    state : str
        ``discharge`` (passive) or ``filling`` (active).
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
    geometry: WedgeHopper = field(default_factory=WedgeHopper)
    top: str = "flat"
    state: str = "discharge"
    surcharge: float = 0.0
    resolution: int = DEFAULT_RESOLUTION
    inlet_velocity: float = DEFAULT_INLET_VELOCITY

    def __post_init__(self):
        if self.top not in TOPS:
            raise ParameterError("top", f"must be one of {', '.join(TOPS)}, got {self.top!r}")
        normalise_state(self.state)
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
                raise ParameterError("state", "the radial top exists for the discharge state only (no active "
                                     "radial field exists in a converging hopper); use --top flat for filling")
            if self.surcharge != 0.0:
                raise ParameterError("surcharge", f"must be 0 with --top radial (the radial top carries the radial "
                                     f"field, not a surcharge), got {self.surcharge:g} Pa; use --top flat for a "
                                     "surcharge")
            if self.material.unit_weight == 0.0:
                raise ParameterError("density", "the radial top's field p = rho g r s(theta) vanishes without weight: "
                                     "density and g must be > 0 with --top radial")
        if not self.passive and self.inlet_velocity != DEFAULT_INLET_VELOCITY:
            raise ParameterError("inlet_velocity", f"the filling state is at rest (no velocity is computed): leave "
                                 f"inlet_velocity at its default {DEFAULT_INLET_VELOCITY:g} m/s, got "
                                 f"{self.inlet_velocity:g} m/s")

    @property
    def passive(self) -> bool:
        return normalise_state(self.state) == "passive"

    def inputs(self) -> dict:
        """The effective inputs as a flat dict keyed like the command-line options."""
        out = {}
        out.update(asdict(self.material))
        out.update(asdict(self.geometry))
        out["geometry"] = out.pop("kind")
        out.update(top=self.top, state=self.state, surcharge=self.surcharge, resolution=self.resolution,
                   inlet_velocity=self.inlet_velocity)
        return out

    @classmethod
    def from_inputs(cls, **kw) -> "HopperProblem":
        """Build a problem from flat keyword inputs (the names of :meth:`inputs`)."""
        material_keys = {"phi", "density", "g"}
        geometry_keys = {"theta_w", "phi_w", "top_width", "outlet_width"}
        own_keys = {"top", "state", "surcharge", "resolution", "inlet_velocity"}
        unknown = set(kw) - material_keys - geometry_keys - own_keys - {"geometry"}
        if unknown:
            raise ParameterError(sorted(unknown)[0], "unknown input")
        material = Material(**{k: kw[k] for k in material_keys if k in kw})
        shape = {"kind": kw["geometry"]} if "geometry" in kw else {}
        geometry = WedgeHopper(**{k: kw[k] for k in geometry_keys if k in kw}, **shape)
        return cls(material=material, geometry=geometry, **{k: kw[k] for k in own_keys if k in kw})
