"""Named exact-solution cases solved with the characteristic net (used by tests and ``granflow verify``).

Each factory builds a problem whose exact answer is known, marches it with the same
numerics as the hopper, and returns the net together with what is to be compared.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import exact
from .net import CauchyData, ChainBoundary, LineBoundary, PrescribedBoundary, Row, march
from .net.unitprocess import fan_nodes
from .physics import CoulombLaw, normalise_state


@dataclass
class CaseRun:
    """A solved exact-solution case: the net(s), the computed and the exact values."""

    name: str
    quantity: str
    exact: float
    computed: float
    max_rel_error: float
    nets: list

    @property
    def rel_error(self) -> float:
        return abs(self.computed - self.exact) / abs(self.exact)


def rankine_flat_top(state="passive", phi_deg=30.0, unit_weight=1500 * 9.81, surcharge=1000.0,
                     width=1.0, height=2.0, intervals=20):
    """Cauchy data on a flat top ``x = height``, ``0 <= y <= width``: the Rankine state below it.

    The characteristics are straight and ``p`` is linear in depth, so the second-order net
    reproduces the state to round-off.  Returns the largest relative error of ``p`` over the
    triangle of determinacy and the pressure at its lowest node.
    """
    law = CoulombLaw(math.radians(phi_deg), unit_weight)
    y = np.linspace(0.0, width, intervals + 1)
    x = np.full_like(y, height)
    psi0 = exact.rankine_psi(state)
    p0 = exact.rankine_p(height, height, surcharge, law.phi, unit_weight, state)
    data = CauchyData(law, x, y, np.full_like(y, p0), np.full_like(y, psi0), downstream=(-1.0, 0.0))
    net = march(law, data.orientation, data.row(), name=f"Rankine {normalise_state(state)}")
    f = net.flat()
    p_exact = exact.rankine_p(f["x"], height, surcharge, law.phi, unit_weight, state)
    err = np.abs(f["p"] / p_exact - 1.0)
    err_psi = float(np.max(np.abs(f["psi"] - psi0)))
    k = int(np.argmin(f["x"]))
    run = CaseRun(f"Rankine {normalise_state(state)}", "p at the lowest node", float(p_exact[k]),
                  float(f["p"][k]), float(max(np.max(err), err_psi)), [net])
    return run


def rankine_goursat(phi_deg=30.0, unit_weight=1500 * 9.81, surcharge=1000.0, nodes=12, spacing=0.05):
    """Goursat data on the alpha and beta characteristics through a point of a passive Rankine zone.

    The two data lines are straight, with the exact Rankine pressure on them; the net fills
    the quadrilateral between them and must reproduce the Rankine state to round-off.
    """
    law = CoulombLaw(math.radians(phi_deg), unit_weight)
    eps = law.eps
    x0, y0, height = 0.0, 0.0, 0.5
    d_a = (-math.cos(eps), math.sin(eps))  # downstream alpha, psi = 0, marching downward
    d_b = (-math.cos(eps), -math.sin(eps))
    k = np.arange(1, nodes + 1)
    xa, ya = x0 + k * spacing * d_a[0], y0 + k * spacing * d_a[1]
    xb, yb = x0 + k * spacing * d_b[0], y0 + k * spacing * d_b[1]

    def p_at(x):
        return exact.rankine_p(x, height, surcharge, law.phi, unit_weight, "passive")

    zeros = np.zeros(nodes)
    right = ChainBoundary([(PrescribedBoundary(xa, ya, p_at(xa), zeros, name="alpha data"), nodes), (None, None)])
    left = ChainBoundary([(PrescribedBoundary(xb, yb, p_at(xb), zeros, name="beta data"), nodes), (None, None)])
    first = Row(np.array([x0]), np.array([y0]), np.array([float(p_at(x0))]), np.array([0.0]), 0,
                np.zeros(1, dtype=np.int8))
    net = march(law, (-1.0, -1.0), first, left=left, right=right, name="Goursat Rankine")
    f = net.flat()
    err = np.abs(f["p"] / p_at(f["x"]) - 1.0)
    j = int(np.argmin(f["x"]))
    return CaseRun("Goursat Rankine", "p at the lowest node", float(p_at(f["x"][j])), float(f["p"][j]),
                   float(max(np.max(err), np.max(np.abs(f["psi"])))), [net])


def _edge_fan(phi, p_a, psi_end, surface_direction, fan_intervals, ray_nodes, name):
    """Rankine zone (psi = 0) beside an edge at the origin, a centred fan of alpha rays turning psi
    to ``psi_end``, and the straight boundary through the edge along ``surface_direction`` on
    which ``psi = psi_end`` (weightless).  Returns the net and the nodes on that boundary.
    """
    law = CoulombLaw(phi, 0.0)
    eps = law.eps
    spacing = 1.0 / ray_nodes
    b = np.arange(1, ray_nodes + 1)
    ray_x, ray_y = -b * spacing * math.cos(eps), b * spacing * math.sin(eps)
    fx, fy, fp, fpsi = fan_nodes(law, 0.0, 0.0, p_a, 0.0, psi_end, fan_intervals, "alpha")
    fan = PrescribedBoundary(fx[1:], fy[1:], fp[1:], fpsi[1:], last_on_boundary=True, name="fan")
    surface = LineBoundary((0.0, 0.0), surface_direction, psi_end, name="boundary")
    left = ChainBoundary([(fan, fan_intervals), (surface, None)])
    ray = PrescribedBoundary(ray_x, ray_y, np.full(ray_nodes, p_a), np.zeros(ray_nodes), name="first ray")
    right = ChainBoundary([(ray, ray_nodes), (None, None)])
    first = Row(np.zeros(1), np.zeros(1), np.array([p_a]), np.zeros(1), 0, np.zeros(1, dtype=np.int8))
    net = march(law, (-1.0, -1.0), first, left=left, right=right, name=name)
    f = net.flat()
    on_boundary = (f["kind"] == 1) & (f["m"] > fan_intervals)
    return net, f["p"][on_boundary]


def prandtl_fan(phi_deg=30.0, fan_intervals=200, ray_nodes=8):
    """Prandtl's weightless bearing-capacity field: ``Nq = tan^2(pi/4 + phi/2) exp(pi tan phi)``.

    The surface ``x = 0`` carries a surcharge ``q0`` on ``y > 0`` (passive Rankine zone below,
    ``psi = 0``) and a smooth loaded surface on ``y < 0`` (``psi = pi/2``).  A centred fan of
    alpha rays at the edge ``O`` turns ``psi`` by ``pi/2``; the net is marched from Goursat data
    (the straight ray bounding the Rankine zone, and the fan at ``O``), and the loaded surface is
    a boundary with prescribed ``psi``.  ``Nq`` is the vertical pressure there over ``q0``.
    """
    phi = math.radians(phi_deg)
    q0 = 1.0
    p_a = q0 / (1.0 - math.sin(phi))
    net, p = _edge_fan(phi, p_a, 0.5 * math.pi, (0.0, 1.0), fan_intervals, ray_nodes, "Prandtl fan")
    load = p * (1.0 + math.sin(phi)) / q0
    nq = exact.prandtl_nq(phi)
    errors = np.abs(load / nq - 1.0)
    return CaseRun(f"Prandtl fan, phi = {phi_deg:g}", "Nq", nq, float(np.mean(load)), float(np.max(errors)), [net])


def lancellotta_fan(phi_deg=30.0, delta_deg=15.0, fan_intervals=200, ray_nodes=8):
    """Passive pressure on a weightless vertical wall with friction ``delta`` under a surcharge.

    Lancellotta (2002): a Rankine zone under the loaded surface, a centred fan at the top of the
    wall and a uniform zone at the wall, ``Kp = sigma_n / q``.  The wall (the x axis below the
    edge, material on ``y > 0``) is pushed into the material, whose friction on the wall acts
    downward, so ``psi`` turns from 0 by ``theta = (asin(sin delta / sin phi) + delta)/2``: the
    passive wall formula of :func:`granflow.physics.wall_psi` with the friction reversed.
    """
    phi, delta = math.radians(phi_deg), math.radians(delta_deg)
    q = 1.0
    p_a = q / (1.0 - math.sin(phi))
    theta = 0.5 * (math.asin(math.sin(delta) / math.sin(phi)) + delta)
    net, p = _edge_fan(phi, p_a, theta, (1.0, 0.0), fan_intervals, ray_nodes, "Lancellotta fan")
    sigma_n = p * (1.0 + math.sin(phi) * math.cos(2.0 * theta))
    kp = exact.lancellotta_kp(phi, delta)
    errors = np.abs(sigma_n / q / kp - 1.0)
    return CaseRun(f"Lancellotta wall fan, phi = {phi_deg:g}, delta = {delta_deg:g}", "Kp", kp,
                   float(np.mean(sigma_n / q)), float(np.max(errors)), [net])
