"""Orchestration: from a :class:`~granflow.problem.HopperProblem` to a :class:`~granflow.results.HopperResult`.

The half hopper (right wall and axis) is solved; the problem is symmetric.  A wedge is plane
strain; a cone (``geometry = "conical"``) is its meridian half, solved with the axisymmetric
law (:class:`~granflow.physics.CoulombLaw` with the Haar-von Karman hoop terms) and the
axisymmetric velocity march, by the same orchestration.  The regions are built by
:func:`granflow.net.march` with the boundaries the problem demands (the free-surface corner
region of a (nearly) fully rough wedge wall by :func:`granflow.net.corner.corner_region_net`,
traced in its exact corner field); nothing here computes a node itself.

The layer's modules, from the entry down:

- :mod:`.solve`: :func:`solve_hopper`, the radial top, the compile timer;
- :mod:`.regions`: the flat-top region loop (the top region, then one region per vertex);
- :mod:`.vertices`: the vertex seeds, the top corner's fan, the fully rough wall's Goursat
  region, the weak vertex (a weak line replaced by its characteristic);
- :mod:`.velocity_stage`: the double-shearing velocity of the regions (discharge);
- :mod:`.assemble`: the result (kept nodes, wall table, line arrays, summary);
- :mod:`.diagnosis`: the march of a line region and the conical failure it explains;
- :mod:`.geometry`: the law of a problem and the half hopper's boundaries.

What it may import: the physics and problem (:mod:`granflow.physics`, :mod:`granflow.exact`,
:mod:`granflow.problem`), the numerics (:mod:`granflow.net` and its modules, :mod:`granflow.net.velocity`),
:mod:`granflow.limits` (the memory check before a net is filled),
:mod:`granflow.errors`, :mod:`granflow.results` and :mod:`granflow.checks` (the result and the
summary's integrals).  Never the interface or the presentation (:mod:`granflow.cli`,
:mod:`granflow.sweep`, :mod:`granflow.plotting`, :mod:`granflow.report`,
:mod:`granflow.export`): they import this layer, not the other way round.
"""

from .solve import solve_hopper

__all__ = ["solve_hopper"]
