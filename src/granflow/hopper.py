"""Deprecated: the orchestration moved to :mod:`granflow.silo` (kept for one release).

``granflow.hopper.solve_hopper`` is :func:`granflow.silo.solve_hopper` (and
``granflow.solve_hopper``); the other names are re-exported from the modules of
:mod:`granflow.silo` where they now live.  Re-exported constants are copies: setting one here
does not change the solver (set it on its module, e.g. ``granflow.silo.vertices.MAX_SEED_INTERVALS``).
"""

from __future__ import annotations

import warnings

from .silo.assemble import (BOUNDARY_CODES, _above, _assemble, _cut_at_outlet, _first_wall_node_below,  # noqa: F401
                            _line_graph, _line_type_margins, _line_velocity_summary, _mean_over_wall, _wall_forces,
                            _wall_teeth)
from .silo.diagnosis import _conical_axis_failure, _line_turn_point, _march_line_region  # noqa: F401
from .silo.geometry import MAX_GENERATIONS, _Hopper, _law  # noqa: F401
from .silo.regions import (MAX_REGIONS, MAX_SEED_CLOSER, SEED_CLOSER, TRACE_GRAZING_DEG, TRACE_REFINE,  # noqa: F401
                           WEAK_JUMP_DEG, _friction_admits, _grazing_angle, _solve_flat_top, _top_state_to_wall)
from .silo.solve import _kernel_compile_timer, _solve_radial_top, solve_hopper  # noqa: F401
from .silo.velocity_stage import _slip, _solve_velocity  # noqa: F401
from .silo.vertices import (CORNER_SEED_DISTANCE, MAX_SEED_INTERVALS, SEED_DISTANCE,  # noqa: F401
                            _first_line_node, _principal_seed, _refine_after, _resample_edge, _rough_wall_region,
                            _seed, _seed_fractions, _top_corner_fan, _vertex_seed, _weak_vertex_region)

__all__ = ["solve_hopper", "BOUNDARY_CODES"]

warnings.warn("granflow.hopper is deprecated and will be removed in the next release: use granflow.solve_hopper "
              "or the modules of granflow.silo", DeprecationWarning, stacklevel=2)
