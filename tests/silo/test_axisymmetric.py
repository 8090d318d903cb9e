"""Axisymmetric compatibility relations: the hoop-stress source terms (docs/axisymmetric.md).

``x`` is the symmetry axis (up), ``y`` the distance from it; Haar-von Karman hoop stress
``-p (1 + sin phi)`` (passive) or ``-p (1 - sin phi)`` (active).
"""

import math

import numpy as np
import pytest

from granflow import exact, physics

PHI = math.radians(30.0)
UNIT_WEIGHT = 1.0e4


def _laws(state="passive"):
    return (physics.CoulombLaw(PHI, UNIT_WEIGHT),
            physics.CoulombLaw(PHI, UNIT_WEIGHT, geometry="axisymmetric", state=state))


@pytest.mark.parametrize("state", ["passive", "active"])
def test_plane_law_is_unchanged_and_the_plane_limit_of_the_axisymmetric_law(state):
    plane, axi = _laws(state)
    assert not plane.axisymmetric and plane.hoop_alpha == plane.hoop_beta == (0.0, 0.0)
    rng = np.random.default_rng(7)
    x, y = rng.uniform(0, 3, 50), rng.uniform(0.1, 2, 50)
    p, psi = rng.uniform(1e2, 1e5, 50), rng.uniform(-1.0, 2.5, 50)
    g = UNIT_WEIGHT / math.cos(PHI)
    # the plane sources are eqs. (8)-(9) exactly, bit for bit
    assert np.array_equal(plane.alpha_source(x, y, p, psi), -g * np.sin(psi + plane.eps))
    assert np.array_equal(plane.beta_source(x, y, p, psi), g * np.sin(psi - plane.eps))
    # far from the axis the hoop term (~ p / y) vanishes: the axisymmetric law tends to the plane one
    for far in (1e3, 1e6, 1e9):
        scale = np.abs(p) * math.tan(PHI) / (far * y)
        for a, b in ((axi.alpha_source, plane.alpha_source), (axi.beta_source, plane.beta_source)):
            diff = np.abs(a(x, far * y, p, psi) - b(x, far * y, p, psi))
            assert np.all(diff <= 2.0 * scale + 1e-12 * g)
            assert np.max(diff / scale) > 0.1  # ... and only like 1/y


def test_hoop_terms_are_the_closed_forms():
    eps = math.pi / 4 + PHI / 2
    t = math.tan(PHI)
    y, p, psi = 0.7, 3.0e3, 0.4
    for state, k in (("passive", 1.0), ("active", -1.0)):
        plane, axi = _laws(state)
        hoop_a = axi.alpha_source(0.0, y, p, psi) - plane.alpha_source(0.0, y, p, psi)
        hoop_b = axi.beta_source(0.0, y, p, psi) - plane.beta_source(0.0, y, p, psi)
        # the general form (p tan phi / y)[cos(psi - eps) - k cos(psi + eps)] and [k cos(psi - eps) - cos(psi + eps)]
        assert hoop_a == pytest.approx(p * t / y * (math.cos(psi - eps) - k * math.cos(psi + eps)), rel=1e-12)
        assert hoop_b == pytest.approx(p * t / y * (k * math.cos(psi - eps) - math.cos(psi + eps)), rel=1e-12)
    # and the product forms: passive 2 p tan(phi) sin(eps) sin(psi)/y on both families ...
    plane, axi = _laws("passive")
    expected = 2 * p * t * math.sin(eps) * math.sin(psi) / y
    assert axi.alpha_source(0, y, p, psi) - plane.alpha_source(0, y, p, psi) == pytest.approx(expected, rel=1e-12)
    assert axi.beta_source(0, y, p, psi) - plane.beta_source(0, y, p, psi) == pytest.approx(expected, rel=1e-12)
    # ... active +-2 p tan(phi) cos(eps) cos(psi)/y
    plane, axi = _laws("active")
    expected = 2 * p * t * math.cos(eps) * math.cos(psi) / y
    assert axi.alpha_source(0, y, p, psi) - plane.alpha_source(0, y, p, psi) == pytest.approx(expected, rel=1e-12)
    assert axi.beta_source(0, y, p, psi) - plane.beta_source(0, y, p, psi) == pytest.approx(-expected, rel=1e-12)


@pytest.mark.parametrize("state", ["passive", "active"])
def test_axis_limit_is_finite_and_is_the_derivative(state):
    plane, axi = _laws(state)
    psi_axis = physics.axis_psi(state)
    slope = 0.8  # d psi / d y on the axis
    p = 2.0e3
    eps = axi.eps
    t = math.tan(PHI)
    for y in (1e-2, 1e-5, 1e-9):
        psi = psi_axis + slope * y
        hoop_a = axi.alpha_source(0.0, y, p, psi) - plane.alpha_source(0.0, y, p, psi)
        # passive: 2 p tan(phi) sin(eps) sin(psi)/y -> 2 p tan(phi) sin(eps) psi_y;
        # active:  2 p tan(phi) cos(eps) cos(psi)/y -> -2 p tan(phi) cos(eps) psi_y
        limit = 2 * p * t * slope * (math.sin(eps) if state == "passive" else -math.cos(eps))
        assert hoop_a == pytest.approx(limit, rel=max(1e-6, 2 * y * y))
    # exactly on the axis the term is 0/0: finite (no FloatingPointError under np.seterr(all="raise"))
    for source in (axi.alpha_source, axi.beta_source):
        value = source(0.0, 0.0, p, psi_axis)
        assert np.isfinite(value)
        values = source(np.zeros(3), np.array([0.0, 1e-3, 0.5]), np.full(3, p), np.full(3, psi_axis))
        assert np.all(np.isfinite(values))


def _residuals(law, p_psi, x0, y0, h):
    """Residuals of the two relations on a chord of length h centred at (x0, y0) along each family.

    ``r = p_B - p_A +- 2 tan(phi) (p_A + p_B)/2 (psi_B - psi_A) - S(mid) h``: O(h^3) if the field
    satisfies the relation, O(h) otherwise (the chord is tangent to the characteristic at its midpoint).
    """
    out = []
    p0, psi0 = p_psi(x0, y0)
    for sign, e, source in ((1.0, -law.eps, law.alpha_source), (-1.0, law.eps, law.beta_source)):
        d = (math.cos(psi0 + e), math.sin(psi0 + e))
        pa, psia = p_psi(x0 - 0.5 * h * d[0], y0 - 0.5 * h * d[1])
        pb, psib = p_psi(x0 + 0.5 * h * d[0], y0 + 0.5 * h * d[1])
        out.append((pb - pa) + sign * 2 * law.tan_phi * 0.5 * (pa + pb) * (psib - psia) - source(x0, y0, p0, psi0) * h)
    return np.array(out)


def _order(hs, values):
    return np.polyfit(np.log(hs), np.log(np.abs(values)), 1)[0]


@pytest.mark.parametrize("angles", [(20.0, 30.0, 11.5), (10.0, 45.0, 20.0), (30.0, 50.0, 5.0)])
def test_conical_radial_field_satisfies_the_axisymmetric_relations(angles):
    """The exact conical radial field (spherical equilibrium, granflow.exact.ode) against the new relations."""
    theta_w, phi_deg, phi_w = angles
    phi = math.radians(phi_deg)
    field = exact.radial_field(math.radians(theta_w), phi, math.radians(phi_w), geometry="conical")
    law = physics.CoulombLaw(phi, UNIT_WEIGHT, geometry="conical", state="discharge")
    plane = physics.CoulombLaw(phi, UNIT_WEIGHT)

    def p_psi(x, y):
        return field.p_psi_at(x, y, UNIT_WEIGHT)

    hs = np.array([0.04, 0.02, 0.01, 0.005])
    tan_w = math.tan(math.radians(theta_w))
    for x0, frac in ((1.0, 0.05), (1.0, 0.4), (0.8, 0.75), (1.3, 0.95)):
        y0 = frac * x0 * tan_w
        # the chords stay inside the hopper: half-length below the distance to the axis and the wall
        inside = min(y0, (x0 * tan_w - y0) * math.cos(math.radians(theta_w)))
        hh = hs * min(1.0, inside / 0.03)
        res = np.array([_residuals(law, p_psi, x0, y0, h) for h in hh])  # (h, family)
        scale = UNIT_WEIGHT * hh[:, None]
        for family in range(2):
            order = _order(hh, res[:, family])
            assert 2.8 < order < 3.2, (angles, x0, frac, family, res[:, family])
            assert np.max(np.abs(res[:, family]) / scale[:, 0]) < 1e-2
        # the plane relations do not hold in the cone: their residual is first order
        res_plane = np.array([_residuals(plane, p_psi, x0, y0, h) for h in hh])
        for family in range(2):
            assert _order(hh, res_plane[:, family]) < 1.2


def _manufactured(x, y):
    """An arbitrary smooth field (not in equilibrium), symmetric about the axis."""
    p = 1.0e4 * (1.5 + 0.3 * np.cos(0.7 * x) + 0.2 * y * y + 0.1 * x * y * y)
    psi = 0.6 * y * (1.0 + 0.3 * x) + 0.2 * y ** 3
    return p, psi


@pytest.mark.parametrize("state", ["passive", "active"])
def test_relations_equal_the_equilibrium_residual_for_any_field(state):
    """For any (p, psi) field the relations' residual is the projected equilibrium residual.

    ``dp/ds + 2 p tan(phi) dpsi/ds - S_alpha = -(R_x sin(psi + eps) - R_y cos(psi + eps)) / cos(phi)``
    and ``dp/ds - 2 p tan(phi) dpsi/ds - S_beta = (R_x sin(psi - eps) - R_y cos(psi - eps)) / cos(phi)``
    with ``R`` the residual of the axisymmetric equilibrium equations: a test of both states
    (no exact active field exists in a cone).
    """
    law = physics.CoulombLaw(PHI, UNIT_WEIGHT, geometry="axisymmetric", state=state)
    psi_shift = 0.0 if state == "passive" else 0.5 * math.pi
    hoop_k = 1.0 if state == "passive" else -1.0
    h = 1e-5

    def fields(x, y):
        p, psi = _manufactured(x, y)
        return p, psi + psi_shift

    def stress(x, y):
        p, psi = fields(x, y)
        return physics.stress_from_p_psi(p, psi, PHI)

    for x0, y0 in ((1.0, 0.3), (0.5, 0.05), (2.0, 1.2)):
        sxx_x = (stress(x0 + h, y0)[0] - stress(x0 - h, y0)[0]) / (2 * h)
        sxy_y = (stress(x0, y0 + h)[2] - stress(x0, y0 - h)[2]) / (2 * h)
        sxy_x = (stress(x0 + h, y0)[2] - stress(x0 - h, y0)[2]) / (2 * h)
        syy_y = (stress(x0, y0 + h)[1] - stress(x0, y0 - h)[1]) / (2 * h)
        p0, psi0 = fields(x0, y0)
        sxx, syy, sxy = stress(x0, y0)
        s_hoop = -p0 * (1.0 + hoop_k * math.sin(PHI))
        r_x = sxx_x + sxy_y + sxy / y0 - UNIT_WEIGHT
        r_y = sxy_x + syy_y + (syy - s_hoop) / y0
        for sign, e, source in ((1.0, -law.eps, law.alpha_source), (-1.0, law.eps, law.beta_source)):
            d = (math.cos(psi0 + e), math.sin(psi0 + e))
            pa, psia = fields(x0 - h * d[0], y0 - h * d[1])
            pb, psib = fields(x0 + h * d[0], y0 + h * d[1])
            lhs = (pb - pa) / (2 * h) + sign * 2 * law.tan_phi * p0 * (psib - psia) / (2 * h)
            chi_other = psi0 - e  # psi + eps for alpha, psi - eps for beta
            projected = -sign * (r_x * math.sin(chi_other) - r_y * math.cos(chi_other)) / math.cos(PHI)
            assert lhs - source(x0, y0, p0, psi0) == pytest.approx(projected, rel=1e-6, abs=1e-6 * UNIT_WEIGHT)


def test_law_names_its_geometry():
    law = physics.CoulombLaw(PHI, 1.0, geometry="conical", state="filling")
    assert law.geometry == "axisymmetric" and law.state == "active" and law.axisymmetric
    assert physics.CoulombLaw(PHI, 1.0, geometry="wedge").geometry == "plane"
    with pytest.raises(physics.ParameterError, match="geometry"):
        physics.CoulombLaw(PHI, 1.0, geometry="sphere")
