"""granflow: quasi-static granular flow in silos by the method of characteristics.

Layers (see docs/architecture.md):

* :mod:`granflow.physics` -- the Coulomb material: stress from ``(p, psi)`` and back,
  characteristic directions, compatibility source terms (wedge, or conical with the
  Haar-von Karman hoop terms), wall and axis conditions, jump conditions.  Pure vectorised
  functions, no mesh; a module by concept (states, stress, law, axisymmetric, wall, jumps).
* :mod:`granflow.problem` -- immutable problem data (material, geometry, state, resolution).
* :mod:`granflow.net` -- the numerics: unit processes, the generation-by-generation march of
  one region of the characteristic net (compiled kernels), its boundaries and its reader.
* :mod:`granflow.silo` -- orchestration of the regions of a hopper (entry, region loop, vertices,
  velocity stage, assembly, failure diagnosis); :func:`solve_hopper`.  (:mod:`granflow.hopper`:
  its deprecated aliases, for one release.)
* :mod:`granflow.results` -- the result object and :func:`load`, below their presentation
  (:mod:`granflow.export`, :mod:`granflow.plotting`, :mod:`granflow.report`);
  :mod:`granflow.run` -- :func:`save`, which writes a results folder, and ``run_case``, one
  solve and save (``granflow hopper`` and every case of a sweep).
* :mod:`granflow.exact` -- exact and semi-exact solutions (Rankine, Prandtl, Jenike radial stress
  and velocity fields of wedges and cones).
* :mod:`granflow.design` -- EN 1991-4 and slice-equilibrium hopper pressures, Jenike's conical
  mass-flow limit (:mod:`granflow.design.massflow`; :mod:`granflow.massflow`: its deprecated
  aliases, for one release).
* :mod:`granflow.verify`, :mod:`granflow.bench`, :mod:`granflow.cli` -- checks, benchmark, CLI.
"""

from ._version import __version__

__all__ = ["__version__", "solve_hopper", "save", "load", "HopperProblem", "Material", "Hopper", "WedgeHopper"]


def __getattr__(name):
    # Lazy: `import granflow` (and so `granflow --help`) must not pull in scipy.
    if name == "solve_hopper":
        from .silo import solve_hopper

        return solve_hopper
    if name == "save":
        from .run import save

        return save
    if name == "load":
        from .results import load

        return load
    if name in ("HopperProblem", "Material", "Hopper", "WedgeHopper"):
        from . import problem

        return getattr(problem, name)
    raise AttributeError(f"module 'granflow' has no attribute {name!r}")
