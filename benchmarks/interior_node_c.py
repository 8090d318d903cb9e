"""granflow's interior node beside a plain C loop of the same unit process (issue 15).

Marches the triangle of dependence of one Cauchy row (``N`` points on the default hopper's top
under a 2 kPa surcharge, its passive Rankine state with ``psi`` perturbed by ``0.02 sin(3 y)``,
gravity on) by interior
nodes only, generation after generation: ``N (N + 1) / 2`` nodes.  Three times, the same
problem and the same iteration (the chord predictor-corrector of eqs. 8-9,
:func:`granflow.net._nodes.interior_node`, tolerance 1e-12, at most 60 iterations):

* ``granflow``: a numba loop that calls granflow's own kernel ``interior_node`` for every node;
* ``c``: the same unit process written out in C, compiled here with ``gcc -O2`` (skipped when no
  compiler is found);
* ``end_to_end``: granflow's whole default run at resolution 96 (solve, velocity, assembly and
  the results folder without figures, ``granflow.bench``'s figure), per node, in the same run.

Prints one JSON object: the node count, seconds and nanoseconds per node of each loop, their
ratio, the checksums (sum of ``p`` and of ``psi`` over the last generations, which agree to
round-off when both loops compute the same nodes) and the end-to-end microseconds per node.

    python benchmarks/interior_node_c.py [N] [--no-end-to-end]
"""

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
from numba import njit

from granflow.net import _nodes
from granflow.net._codes import OK
from granflow.problem import HopperProblem
from granflow.silo.geometry import _law
from granflow.silo.regions import _FlatTop

C_SOURCE = r"""
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double prm[8];

static double alpha_source(double psi) { return -prm[2] * sin(psi + prm[0]); }
static double beta_source(double psi) { return prm[2] * sin(psi - prm[0]); }

/* the unit process of granflow.net._nodes.interior_node, plane strain; returns 0 if OK */
static int interior_node(double sa_, double sb_, double xa, double ya, double pa, double psia,
                         double xb, double yb, double pb, double psib, double tol, int max_iter,
                         double *out) {
    double eps = prm[0], two_t = prm[1];
    double psi_ma = psia, psi_mb = psib, p_ma = pa, p_mb = pb;
    double dx = xb - xa, dy = yb - ya, psic = 0.0, pc = 0.0, xc = xa, yc = ya, la = 0.0, lb = 0.0;
    int converged = 0;
    for (int it = 0; it < max_iter; it++) {
        double ca = sa_ * cos(psi_ma - eps), sa = sa_ * sin(psi_ma - eps);
        double cb = sb_ * cos(psi_mb + eps), sb = sb_ * sin(psi_mb + eps);
        double det = cb * sa - ca * sb;
        la = (cb * dy - sb * dx) / det;
        lb = (ca * dy - sa * dx) / det;
        xc = xa + la * ca;
        yc = ya + la * sa;
        double ra = pa + two_t * p_ma * psia + alpha_source(psi_ma) * sa_ * la;
        double rb = pb - two_t * p_mb * psib + beta_source(psi_mb) * sb_ * lb;
        double psi_new = (ra - rb) / (two_t * (p_ma + p_mb));
        double p_new = ra - two_t * p_ma * psi_new;
        double scale = fmax(fmax(fabs(pa), fabs(pb)), fmax(fabs(p_new), 1e-300));
        double change = 1e300;
        if (it > 0) change = fmax(fabs(psi_new - psic), fabs(p_new - pc) / scale);
        psic = psi_new; pc = p_new;
        psi_ma = 0.5 * (psia + psic); psi_mb = 0.5 * (psib + psic);
        p_ma = 0.5 * (pa + pc); p_mb = 0.5 * (pb + pc);
        if (change < tol) { converged = 1; break; }
    }
    out[0] = xc; out[1] = yc; out[2] = pc; out[3] = psic;
    if (!converged || la <= 0.0 || lb <= 0.0) return 1;
    return 0;
}

int main(int argc, char **argv) {
    int n = atoi(argv[1]);
    double sa_ = atof(argv[2]), sb_ = atof(argv[3]);
    for (int k = 0; k < 8; k++) prm[k] = atof(argv[4 + k]);
    double x0 = atof(argv[12]), b = atof(argv[13]), p0 = atof(argv[14]), psi0 = atof(argv[15]);
    int swap = atoi(argv[16]);
    double *x = malloc(n * sizeof(double)), *y = malloc(n * sizeof(double));
    double *p = malloc(n * sizeof(double)), *psi = malloc(n * sizeof(double));
    for (int i = 0; i < n; i++) {
        x[i] = x0; y[i] = b * i / (n - 1); p[i] = p0; psi[i] = psi0 + 0.02 * sin(3.0 * y[i]);
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    double out[4], sum_p = 0.0, sum_psi = 0.0;
    long nodes = 0;
    for (int m = n - 1; m >= 1; m--) {           /* generation: m nodes from m + 1 */
        for (int i = 0; i < m; i++) {
            int a = swap ? i + 1 : i, c = swap ? i : i + 1;
            if (interior_node(sa_, sb_, x[a], y[a], p[a], psi[a], x[c], y[c], p[c], psi[c], 1e-12, 60, out)) {
                printf("{\"failed\": %ld}\n", nodes); return 1;
            }
            x[i] = out[0]; y[i] = out[1]; p[i] = out[2]; psi[i] = out[3];
            nodes++;
        }
        if (m <= 8) for (int i = 0; i < m; i++) { sum_p += p[i]; sum_psi += psi[i]; }
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double s = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
    printf("{\"nodes\": %ld, \"seconds\": %.9f, \"sum_p\": %.17g, \"sum_psi\": %.17g}\n", nodes, s, sum_p, sum_psi);
    return 0;
}
"""


@njit
def _triangle(prm, sa, sb, x, y, p, psi, swap):
    """The triangle of dependence of the row ``x, y, p, psi`` by granflow's ``interior_node``."""
    n = x.size
    sum_p = 0.0
    sum_psi = 0.0
    nodes = 0
    for m in range(n - 1, 0, -1):
        for i in range(m):
            a, c = (i + 1, i) if swap else (i, i + 1)
            r = _nodes.interior_node(prm, sa, sb, x[a], y[a], p[a], psi[a], x[c], y[c], p[c], psi[c], 1e-12, 60)
            if r[6] != OK:
                return -nodes - 1, sum_p, sum_psi
            x[i], y[i], p[i], psi[i] = r[0], r[1], r[2], r[3]
            nodes += 1
        if m <= 8:
            for i in range(m):
                sum_p += p[i]
                sum_psi += psi[i]
    return nodes, sum_p, sum_psi


def _problem():
    """The default hopper's top row: kernel parameters, orientation, the row's ends and state."""
    problem = HopperProblem.from_inputs(surcharge=2000.0)
    law = _law(problem)
    top = _FlatTop(problem, law)
    data, _, _ = top.surface()
    corner = top.hopper.top_corner
    return (np.asarray(law.kernel_parameters(), dtype=float), data.orientation, corner[0], corner[1],
            top.p_top, top.psi_top)


def _row(n, x0, b, p0, psi0):
    y = b * np.arange(n) / (n - 1)
    return np.full(n, x0), y, np.full(n, p0), psi0 + 0.02 * np.sin(3.0 * y)


def main(n=1600, end_to_end=True):
    prm, (sa, sb), x0, b, p0, psi0 = _problem()
    swap = False
    if _triangle(prm, sa, sb, *_row(8, x0, b, p0, psi0), False)[0] < 0:  # the neighbours the other way round
        swap = True
    _triangle(prm, sa, sb, *_row(8, x0, b, p0, psi0), swap)  # compiled before timing
    row = _row(n, x0, b, p0, psi0)
    start = time.perf_counter()
    nodes, sum_p, sum_psi = _triangle(prm, sa, sb, *row, swap)
    seconds = time.perf_counter() - start
    if nodes < 0:
        raise SystemExit(f"the net folds after {-nodes - 1} nodes")
    out = {"nodes": nodes, "granflow": {"seconds": seconds, "ns_per_node": 1e9 * seconds / nodes,
                                        "sum_p": sum_p, "sum_psi": sum_psi}}
    compiler = shutil.which("gcc") or shutil.which("cc")
    if compiler:
        with tempfile.TemporaryDirectory(prefix="granflow-c-") as folder:
            source, binary = os.path.join(folder, "node.c"), os.path.join(folder, "node")
            with open(source, "w") as f:
                f.write(C_SOURCE)
            subprocess.run([compiler, "-O2", "-o", binary, source, "-lm"], check=True)
            args = [binary, str(n), repr(sa), repr(sb), *map(repr, prm.tolist()), repr(x0), repr(b), repr(p0),
                    repr(psi0), "1" if swap else "0"]
            c = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
        c["ns_per_node"] = 1e9 * c["seconds"] / c["nodes"]
        out["c"] = c
        out["granflow_over_c"] = seconds / c["seconds"]
        out["checksums_agree"] = bool(math.isclose(c["sum_p"], sum_p, rel_tol=1e-9)
                                      and math.isclose(c["sum_psi"], sum_psi, rel_tol=1e-9, abs_tol=1e-12))
    if end_to_end:
        from granflow.bench import END_TO_END_RESOLUTION, _end_to_end

        out["end_to_end"] = _end_to_end(END_TO_END_RESOLUTION, 1)
    print(json.dumps(out, indent=2))
    return out


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(int(args[0]) if args else 1600, "--no-end-to-end" not in sys.argv)
