"""Physics layer: the cohesionless Coulomb material, with no knowledge of any mesh.

What a granular material at yield is, in the plane of the characteristics (the reference
paper's eqs. 3 and 5-16) and, for a conical hopper, with the Haar-von Karman hoop stress:

* :mod:`granflow.physics.states` -- the vocabulary: discharge / filling (internally
  ``passive`` / ``active``) and wedge / conical (internally ``plane`` / ``axisymmetric``);
* :mod:`granflow.physics.stress` -- ``eps``, the characteristic directions, stress from and to
  ``(p, psi)``, tractions;
* :mod:`granflow.physics.law` -- :class:`CoulombLaw`, the source terms of the compatibility
  relations and the parameters the compiled kernels read (:meth:`CoulombLaw.kernel_parameters`);
* :mod:`granflow.physics.axisymmetric` -- hoop source, hoop stress and rate, stress power;
* :mod:`granflow.physics.wall` -- the wall (:class:`Wall`, fully rough when ``phi_w >= phi``)
  and the axis: their ``psi`` and tractions;
* :mod:`granflow.physics.jumps` -- jump conditions, uniform jumps, line types, the corner
  criterion (fan or jump) and the vertex jump;
* :mod:`granflow.physics.transition` -- the switch at a silo's transition vertex (active bin
  over passive hopper): the switch line, the family of line-side states and its ends.

Conventions: ``x`` vertical upward (the axis of a cone), ``y`` horizontal (the distance from the
axis), gravity along ``-x``, stresses tension positive, angles in radians.  Every function is
vectorised (NumPy broadcasting) unless it says otherwise.

The layer imports nothing of granflow but :mod:`granflow.errors` (and NumPy and :mod:`math`):
every other layer may import it.
"""

from ..errors import NumericalError, ParameterError
from .axisymmetric import hoop_rate, hoop_source, hoop_stress, stress_power
from .jumps import (
    corner_transition,
    downstream_direction,
    jump_residuals,
    nearest_uniform_jump,
    ray_line_parameter,
    reduce_eta,
    type_margin,
    uniform_jump,
    vertex_jump,
)
from .law import CoulombLaw
from .states import ACTIVE, AXISYMMETRIC, PASSIVE, PLANE, normalise_geometry, normalise_state
from .stress import (
    characteristic_angles,
    eps_angle,
    nearest_mod_pi,
    p_psi_from_stress,
    stress_from_p_psi,
    traction,
)
from .transition import (
    LineStateVertex,
    SwitchLine,
    SwitchVertex,
    bin_wall_psi,
    entering_roots,
    fan_pressure_ratio,
    hopper_wall_normal,
    hopper_wall_psi,
    line_state_range,
    line_state_vertex,
    material_wedge,
    switch_line,
    switch_lines,
    switch_vertex,
    vertex_completion,
)
from .wall import Wall, axis_psi, effective_wall_friction, is_fully_rough, wall_psi, wall_tractions

__all__ = [
    "ACTIVE", "AXISYMMETRIC", "PASSIVE", "PLANE", "CoulombLaw", "LineStateVertex", "NumericalError", "ParameterError",
    "SwitchLine", "SwitchVertex", "Wall", "bin_wall_psi", "entering_roots", "fan_pressure_ratio", "hopper_wall_normal",
    "hopper_wall_psi", "line_state_range", "line_state_vertex", "material_wedge", "switch_line", "switch_lines",
    "switch_vertex", "vertex_completion",
    "axis_psi", "characteristic_angles", "corner_transition", "downstream_direction", "effective_wall_friction",
    "eps_angle", "hoop_rate", "hoop_source", "hoop_stress", "is_fully_rough", "jump_residuals",
    "nearest_mod_pi", "nearest_uniform_jump", "normalise_geometry", "normalise_state", "p_psi_from_stress",
    "ray_line_parameter", "reduce_eta", "stress_from_p_psi", "stress_power", "traction", "type_margin",
    "uniform_jump", "vertex_jump", "wall_psi", "wall_tractions",
]
