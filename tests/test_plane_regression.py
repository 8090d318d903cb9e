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
corner field's principal direction (``hopper._principal_seed``): the seed's points moved, so
the default's numbers moved by the net's discretisation error (wall_sigma_n_max 25124.12 ->
25137.24, line ends by up to 1e-3 relative at resolution 12; the two seeds agree to 1e-4 at
resolution 48).  These numbers are sensitive to the corner root's last bits: a root 1e-15
different moves the lowest regions' nodes by 1e-9 and two nodes across the outlet section, so
the corner root must come from the same scan (it does: :func:`granflow.exact.free_surface_corner`
scans the same log grid first).  The radial-top and the surcharged filling cases start no corner field and are the
417ec45 numbers still.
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
    assert s["nodes"] == 32382 and s["regions"] == 10
    _close(s["wall_sigma_n_max"], 25137.239785214126)
    _close(s["wall_sigma_n_mean"], 12742.647228753553)
    _close(s["wall_force_normal"], 29351.084850136336)
    _close(s["wall_force_shear"], 5971.545703340343)
    _close(s["outlet_force"], 378.0280927550307)
    _close(s["discharge_rate"], 0.20007776545184752)
    ends = [
        [1.9069113716173165, 0.0],
        [1.1765840244167405, 0.499430287519453],
        [1.0796069244647362, 0.0],
        [0.6926736110310171, 0.2940225037356342],
        [0.6389329983302761, 0.0],
        [0.41236099755960715, 0.17503685865112353],
        [0.38079026403725796, 0.0],
        [0.24606516711755197, 0.10444846658780854],
        [0.2355852365823753, 0.02212664609920163],
    ]
    got = np.array([d["end"] for d in s["discontinuities"]])
    np.testing.assert_allclose(got, ends, rtol=REL, atol=REL)
    _close(float(np.sum(result.field["p"])), 190252716.39932412)
    _close(float(np.sum(result.field["psi"])), 11146.410909492453)
    _close(float(np.sum(result.field["u"])), -12466.031108300122)
    # the balance residual is a small difference of large forces, already divided by the load:
    # compare it absolutely, at REL of the load
    assert checks.vertical_balance(result, 1.0) == pytest.approx(0.0002570368127058559, abs=REL)


def test_radial_top_wedge_is_unchanged():
    run = granflow.solve_hopper(resolution=12, top="radial")
    s = run.summary
    assert s["nodes"] == 2963
    _close(s["wall_sigma_n_max"], 49489.37623790134)
    _close(s["wall_force_normal"], 62692.315413720535)
    _close(s["outlet_force"], 385.3812539450172)
    _close(float(np.sum(run.field["p"])), 33556780.951992914)
    _close(float(np.sum(run.field["psi"])), 1103.1026290448651)


def test_filling_wedge_is_unchanged():
    result = granflow.solve_hopper(resolution=12, state="filling", surcharge=1000.0)
    s = result.summary
    assert s["nodes"] == 14070 and s["regions"] == 4
    _close(s["wall_sigma_n_max"], 25383.498263466103)
    _close(s["wall_force_normal"], 19760.551732610755)
    _close(s["outlet_force"], 13474.251265084204)
    _close(float(np.sum(result.field["p"])), 256480581.3406518)
    np.testing.assert_allclose(s["discontinuities"][0]["end"], [0.9069069250442469, 0.0], rtol=REL, atol=REL)
