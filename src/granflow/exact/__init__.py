"""Exact and semi-exact reference solutions: Rankine, Prandtl, Lancellotta, Jenike, the corner fields.

Conventions are those of :mod:`granflow.physics`: ``x`` vertical upward, ``y`` horizontal, gravity
along ``-x``, stresses tension positive, ``sxx = -p + q cos 2psi``, ``syy = -p - q cos 2psi``,
``sxy = q sin 2psi`` with ``q = p sin(phi)`` and ``psi`` the direction of the algebraically largest
(least compressive) principal stress.  All angles are in radians.

The layer's modules, by concept:

- :mod:`.uniform`: fields of uniform states -- :func:`rankine_p`, :func:`rankine_psi` (the Rankine
  states below a flat, loaded top surface), :func:`prandtl_nq` (Prandtl's bearing-capacity factor
  of a weightless half-space), :func:`lancellotta_kp` and :func:`lancellotta_ka` (passive and active earth pressure on a rough vertical
  wall, Lancellotta 2002) and :func:`lancellotta_jumps_kp`, :func:`weightless_hopper` (the
  weightless zigzag hopper of straight lines);
- :mod:`.ode`: the equilibrium ODE of the self-similar fields ``p = rho g r s(theta)`` and its
  integration (the equations are in its docstring);
- :mod:`.shooting`: the shooting of the radial field on ``1/s(0)``;
- :mod:`.radial`: :func:`radial_field`, :class:`RadialField` -- Jenike's radial stress field in a
  converging wedge (plane strain) or cone (axisymmetric, Haar-von Karman hoop stress), with its
  radial velocity field;
- :mod:`.deep_bin`: :func:`deep_bin_field`, :class:`DeepBinField` -- the exact depth-invariant
  (Janssen deep) stress field of a vertical bin, plane or cylindrical, in either state, and
  :func:`deep_bin_wall_friction_limit`;
- :mod:`.critical`: :func:`conical_critical_half_angle`, the largest cone half-angle with a radial
  field (and that of a fully rough cone);
- :mod:`.corner_field`: :class:`CornerField`, the self-similar field at the top corner of a hopper
  with a free surface, and its jump conditions with the top state;
- :mod:`.corner`: :func:`free_surface_corner`, the shooting of that field;
- :mod:`.rough_corner`: the corner fields of a fully rough wall (:class:`RoughCornerFamily`,
  :func:`rough_wall_corner_family`, :func:`rough_wall_corner_lines`, the envelope corner field);
- :mod:`.simple_wave`: :class:`SimpleWave`, the weightless simple wave next to a wall bending
  smoothly into the material, the cusp of its characteristics' envelope (where a discontinuity
  starts) and the jump of a sharp corner of the same turn;
- :mod:`.cache`: the free-surface corner roots kept on disk between processes, the only module
  here that reads or writes files;
- :mod:`._common`: scipy imported on first use, the argument checks.

What it may import: numpy, scipy (``scipy.integrate`` and ``scipy.optimize`` only on first use,
so that ``import granflow`` does not import them), :mod:`granflow.physics`,
:mod:`granflow.errors`, and for the cache :mod:`granflow._files` and :mod:`granflow._version`.
Never the numerics, the orchestration, the results or the interface (:mod:`granflow.net`,
:mod:`granflow.silo`, :mod:`granflow.results`, :mod:`granflow.cli`, :mod:`granflow.sweep`,
:mod:`granflow.plotting`, :mod:`granflow.report`, :mod:`granflow.export`): they import this
layer.  Every name is importable from :mod:`granflow.exact` itself.
"""

from .cache import _RootCache
from .corner import _corner_minus_state, _corner_root_by_line, free_surface_corner
from .corner_field import CornerField, _corner_jumps, _corner_rhs
from .critical import conical_critical_half_angle
from .deep_bin import DeepBinField, deep_bin_field, deep_bin_wall_friction_limit
from .radial import RadialField, radial_field
from .rough_corner import (
    ROUGH_CORNER_LOG_B,
    RoughCornerFamily,
    _corner_field_vector,
    _rough_wall_envelope_corner,
    rough_wall_corner_family,
    rough_wall_corner_lines,
)
from .simple_wave import SimpleWave
from .uniform import (
    lancellotta_jumps_kp,
    lancellotta_ka,
    lancellotta_kp,
    prandtl_nq,
    rankine_p,
    rankine_psi,
    weightless_hopper,
)

__all__ = [
    "rankine_p",
    "rankine_psi",
    "prandtl_nq",
    "lancellotta_ka",
    "lancellotta_kp",
    "RadialField",
    "radial_field",
    "conical_critical_half_angle",
    "DeepBinField",
    "deep_bin_field",
    "deep_bin_wall_friction_limit",
    "SimpleWave",
]
