"""The plane (wedge) code paths give the same numbers after the axisymmetric extension (issue 7).

The literals below were computed with main at 417ec45 (the compiled core, before any conical
change was merged) by ``granflow.solve_hopper(resolution=12)`` and the two variants named in
each test.  The branch's plane results must be the same: the axisymmetric extension only adds
hoop coefficients, which are zero in plane strain (``CoulombLaw.kernel_parameters``).

The tolerance, 1e-9 relative (``REL``), records behaviour, not the last bits.  The net's
discretisation error at these resolutions is 1e-3 to 1e-5 (the line ends move by 1e-3 relative
between seeds at resolution 12; the vertical balance is 2.6e-4), so any change of the algorithm,
a unit process, a seed or a boundary condition moves these numbers by far more than 1e-9, while a
different machine with the same package versions moves them by round-off only: sums reassociated
(numba's and numpy's vectorised reductions depend on the CPU's SIMD width), fused multiply-adds,
another BLAS or libm.  That round-off is amplified through hundreds of generations of the march:
``outlet_force`` differed by 3.8e-12 relative on another machine, beyond the 1e-12 this file
first used.

The default flat-top case (free surface) was re-recorded once, deliberately, when the corner
region of a free-surface top corner moved from the straight seed to the curved seed along the
corner field's principal direction (``granflow.silo.vertices._principal_seed``): the seed's points moved, so
the default's numbers moved by the net's discretisation error (wall_sigma_n_max 25124.12 ->
25137.24, line ends by up to 1e-3 relative at resolution 12; the two seeds agree to 1e-4 at
resolution 48).  These numbers are sensitive to the corner root's last bits: a root 1e-15
different moves the lowest regions' nodes by 1e-9 and two nodes across the outlet section, so
the corner root must come from the same scan (it does: :func:`granflow.exact.free_surface_corner`
scans the same log grid first).  The radial-top and the surcharged filling cases start no corner field and are the
417ec45 numbers still.

All three were re-recorded once more, deliberately (issue 12), for two changes that move the
nets by their discretisation error: every march now ends after the second consecutive row below
the outlet instead of the first (a wall or axis has a node every other generation, and one row
below left a strip beside it above the outlet uncovered: the radial top's 2963 nodes are 2975,
its wall values the same to 1e-12, the outlet force, read on the longer net, 385.38125 -> 385.38005), and a vertex
seed's points are spaced uniformly in the log of their characteristics' traces on the boundary
and the line (``granflow.silo.vertices._seed_fractions``; the top corner's seed keeps uniform points) instead
of uniformly along the seed.  Old and new, resolution 12 and 48: default wall_sigma_n_max
25137.24 / 25138.84 and 25153.21 / 25153.25 (differences 6.4e-5 and 1.5e-6 relative, against
6e-4 between the resolutions), line ends 2.5e-4 and 1.8e-5 apart; filling wall_sigma_n_max
25383.50 / 25385.32 and 25394.43 / 25394.76 (7.2e-5 and 1.3e-5, against 4.3e-4 between the
resolutions), its first line's end unchanged.  A line reaching the outlet now passes through
it (its node there is its end, as before) and goes on below, so that the region's net covers the
outlet section up to the line: a few more nodes (default 32472 -> 32485), the other numbers
moved by less than 1e-5 relative.

The radial top was re-recorded once more, deliberately, when its arc's points were graded so that
the family crossing the arc more steeply leaves it evenly spaced (``granflow.silo.solve._arc_angles``,
uniform in theta before): its net moved by its discretisation error, closer to the exact radial
field (2975 -> 2988 nodes; the largest errors of ``p`` and ``psi`` 7.5e-4 / 4.8e-4 -> 5.8e-4 /
3.8e-4; wall_sigma_n_max unchanged, it is the corner's exact value; outlet force 385.380 ->
385.411).
"""

import numpy as np
import pytest

import granflow
from granflow import checks

REL = 1e-9


def _close(value, expected):
    assert value == pytest.approx(expected, rel=REL, abs=0.0)


def test_default_flat_top_wedge_is_unchanged():
    result = granflow.solve_hopper(resolution=12)
    s = result.summary
    assert s["nodes"] == 32485 and s["regions"] == 10
    _close(s["wall_sigma_n_max"], 25138.839156036953)
    _close(s["wall_sigma_n_mean"], 12743.394904305102)
    _close(s["wall_force_normal"], 29352.807026710787)
    _close(s["wall_force_shear"], 5971.896084124428)
    _close(s["outlet_force"], 377.96724060974174)
    _close(s["discharge_rate"], 0.20034828286707354)
    ends = [
        [1.9069113716173156, 0.0],
        [1.1765089087604599, 0.4993984028150589],
        [1.0794302807318248, 0.0],
        [0.6924267320064565, 0.2939177098070579],
        [0.6386827852740949, 0.0],
        [0.4122779657531023, 0.17500161374031784],
        [0.38077406413802356, 0.0],
        [0.2460763567535884, 0.10445321630650857],
        [0.2355852365823753, 0.022092815147760736],
    ]
    got = np.array([d["end"] for d in s["discontinuities"]])
    np.testing.assert_allclose(got, ends, rtol=REL, atol=REL)
    _close(float(np.sum(result.field["p"])), 191072805.4803468)
    # psi is stored in [0, pi): a node with psi within round-off of 0 (the axis state) may be
    # stored as pi - 1e-16, so the sum is taken of psi in [-pi/2, pi/2) (the same sum, 11948.84 in
    # [0, pi), moved by 9 pi when a change of 1e-12 in the corner field turned 9 such nodes over)
    psi = result.field["psi"]
    _close(float(np.sum(np.where(psi >= 0.5 * np.pi, psi - np.pi, psi))), 10984.375205761247)
    _close(float(np.sum(result.field["u"])), -12529.312643096873)
    # the balance residual is a small difference of large forces: compare it absolutely
    assert checks.vertical_balance(result, 1.0) == pytest.approx(0.000274343193477755, abs=REL)


def test_radial_top_wedge_is_unchanged():
    run = granflow.solve_hopper(resolution=12, top="radial")
    s = run.summary
    assert s["nodes"] == 2988
    _close(s["wall_sigma_n_max"], 49489.37623790134)
    _close(s["wall_force_normal"], 62692.60420523969)
    _close(s["outlet_force"], 385.411056713883)
    _close(float(np.sum(run.field["p"])), 33795824.64613206)
    _close(float(np.sum(run.field["psi"])), 1111.9699983361324)


def test_filling_wedge_is_unchanged():
    result = granflow.solve_hopper(resolution=12, state="filling", surcharge=1000.0)
    s = result.summary
    assert s["nodes"] == 14065 and s["regions"] == 4
    _close(s["wall_sigma_n_max"], 25385.32194790394)
    _close(s["wall_force_normal"], 19761.001828844943)
    _close(s["outlet_force"], 13473.939186231866)
    _close(float(np.sum(result.field["p"])), 255635711.8751818)
    np.testing.assert_allclose(s["discontinuities"][0]["end"], [0.9069069250442469, 0.0], rtol=REL, atol=REL)
