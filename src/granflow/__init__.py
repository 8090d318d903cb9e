"""granflow: quasi-static granular flow in silos by the method of characteristics.

Layers (see docs/architecture.md):

* :mod:`granflow.physics` -- the Coulomb material: stress from ``(p, psi)`` and back,
  characteristic directions, compatibility source terms (plane, or axisymmetric with the
  Haar-von Karman hoop terms), wall and axis conditions, jump conditions.  Pure vectorised
  functions, no mesh.
* :mod:`granflow.problem` -- immutable problem data (material, geometry, state, resolution).
* :mod:`granflow.unitprocess` and :mod:`granflow.net` -- the numerics: unit processes and the
  generation-by-generation march of one region of the characteristic net.
* :mod:`granflow.silo` -- orchestration of the regions of a hopper (entry, region loop, vertices,
  velocity stage, assembly, failure diagnosis); :func:`solve_hopper`.  (:mod:`granflow.hopper`:
  its deprecated aliases, for one release.)
* :mod:`granflow.results` -- the result object and its results folder; :func:`load`.
* :mod:`granflow.exact` -- exact and semi-exact solutions (Rankine, Prandtl, Jenike radial stress
  and velocity fields of wedges and cones); :mod:`granflow.massflow` -- Jenike's conical
  mass-flow limit.
* :mod:`granflow.verify`, :mod:`granflow.bench`, :mod:`granflow.cli` -- checks, benchmark, CLI.
"""

from ._version import __version__

__all__ = ["__version__", "solve_hopper", "load", "HopperProblem", "Material", "WedgeHopper"]


def __getattr__(name):
    # Lazy: `import granflow` (and so `granflow --help`) must not pull in scipy.
    if name == "solve_hopper":
        from .silo import solve_hopper

        return solve_hopper
    if name == "load":
        from .results import load

        return load
    if name in ("HopperProblem", "Material", "WedgeHopper"):
        from . import problem

        return getattr(problem, name)
    raise AttributeError(f"module 'granflow' has no attribute {name!r}")
