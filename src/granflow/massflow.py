"""Deprecated: the mass-flow limit moved to :mod:`granflow.design.massflow`, its chart to
:mod:`granflow.plotting` (kept for one release).

``granflow.massflow.critical_half_angle`` and the other names are those of
:mod:`granflow.design.massflow`; ``plot_chart`` and ``write_chart`` are
:func:`granflow.plotting.plot_massflow_chart` and :func:`granflow.plotting.write_massflow_chart`.
Re-exported constants are copies: setting one here changes nothing (set it on
:mod:`granflow.design.massflow`).
"""

from __future__ import annotations

import warnings

from .design.massflow import (CHART_PHIS, CHART_STEP, CHART_TOL, NEAR_SINGULAR_MARGIN, WEDGE_MESSAGE,  # noqa: F401
                              _check_angles, approximate_half_angle, boundary_curve, critical_half_angle,
                              near_singular)
from .plotting import plot_massflow_chart as plot_chart  # noqa: F401
from .plotting import write_massflow_chart as write_chart  # noqa: F401

__all__ = ["critical_half_angle", "near_singular", "approximate_half_angle", "boundary_curve", "plot_chart",
           "write_chart"]

warnings.warn("granflow.massflow is deprecated and will be removed in the next release: use granflow.design.massflow "
              "(and granflow.plotting.plot_massflow_chart, write_massflow_chart for the chart)", DeprecationWarning,
              stacklevel=2)
