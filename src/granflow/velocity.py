"""Deprecated: the velocity march moved to :mod:`granflow.net.velocity` (kept for one release).

Every name is re-exported from there.
"""

from __future__ import annotations

import warnings

from .net.velocity import (JumpBoundary, SlipBoundary, characteristic_residuals, double_shearing_residuals, march_velocity, node_gradient, psi_gradient)  # noqa: F401

warnings.warn("granflow.velocity is deprecated and will be removed in the next release: use granflow.net.velocity",
              DeprecationWarning, stacklevel=2)
