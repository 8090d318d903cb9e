"""Design methods to set beside the method of characteristics: hopper pressures and mass-flow limits.

* :mod:`granflow.design.en1991` -- the EN 1991-4 discharge pressure on the wall of a steep hopper
  (:func:`en1991_hopper_discharge_pressure`, :func:`en1991_discharge_ratio`,
  :func:`en1991_exponent`, :class:`HopperPressure`);
* :mod:`granflow.design.en1991_bin` -- the EN 1991-4 pressures on a bin's vertical wall
  (:func:`en1991_bin_pressure`, :class:`BinPressure`), the jump at the transition
  (:func:`en1991_transition_ratio`) and the whole wall of a silo, bin then hopper
  (:func:`en1991_silo_wall_pressure`, :class:`SiloWallPressure`);
* :mod:`granflow.design.slices` -- slice (Walker/Janssen-type) equilibrium of a hopper with
  ``p_n = F p_v`` (:func:`slice_vertical_pressure`, :func:`slice_exponent`) and of a bin
  (:func:`janssen_vertical_pressure`);
* :mod:`granflow.design.janssen` -- Janssen's bin pressures with the ratio of a yielding wall
  (:func:`wall_yield_ratio`, :func:`janssen_wall_stress`), the curve to set beside the method
  of characteristics in a bin;
* :mod:`granflow.design.massflow` -- Jenike's mass-flow limit of conical hoppers
  (``granflow massflow``) and the points of its design chart.

The names of :mod:`~granflow.design.en1991`, :mod:`~granflow.design.en1991_bin`,
:mod:`~granflow.design.slices` and :mod:`~granflow.design.janssen` are importable from
``granflow.design`` itself; those of the mass-flow limit from ``granflow.design.massflow``.

The layer: numbers only, no figures and no files.  It may import numpy, :mod:`granflow.errors`,
:mod:`granflow.problem` (the range checks of the inputs) and :mod:`granflow.exact` (the radial
fields behind the mass-flow limit); never matplotlib, the solver (:mod:`granflow.silo`), the
results and their presentation, or the interface.  The charts are drawn by
:mod:`granflow.plotting`.
"""

from .en1991 import (HopperPressure, _check_angles, en1991_discharge_ratio, en1991_exponent,  # noqa: F401
                     en1991_hopper_discharge_pressure)
from .en1991_bin import (BinPressure, SiloWallPressure, en1991_bin_pressure, en1991_discharge_factors,
                         en1991_lateral_pressure_ratio, en1991_silo_wall_pressure, en1991_transition_ratio)
from .janssen import JanssenPressure, janssen_asymptote, janssen_wall_stress, wall_yield_ratio
from .slices import (SHAPE_FACTOR, _check_shape, hydraulic_radius, janssen_vertical_pressure,  # noqa: F401
                     slice_exponent, slice_vertical_pressure)

__all__ = ["BinPressure", "HopperPressure", "JanssenPressure", "SHAPE_FACTOR", "SiloWallPressure",
           "en1991_bin_pressure", "en1991_discharge_factors", "en1991_discharge_ratio", "en1991_exponent",
           "en1991_hopper_discharge_pressure", "en1991_lateral_pressure_ratio", "en1991_silo_wall_pressure",
           "en1991_transition_ratio", "hydraulic_radius", "janssen_asymptote", "janssen_vertical_pressure",
           "janssen_wall_stress", "slice_exponent", "slice_vertical_pressure", "wall_yield_ratio"]
