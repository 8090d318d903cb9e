"""The reference paper's figure 7 and the jump of the wall pressure at the first wall reflection.

theta_w = 13 deg, phi = 30 deg, free surface, discharge, phi_w = 5, 10, 15, 20, 25 deg: the
normal wall stress ``sigma_n`` of each run against the height, and a table of the jump of
``sigma_n`` where the first reflected line (line 2, from the axis) meets the wall, with the
states on either side of that line's wall end (``psi+``, ``psi-``, the line's normal ``eta``,
``p-/p+``).  docs/paper_figures.md sets these beside the paper's statements.  Run
``python examples/paper_figure7.py [--resolution N] [--out FOLDER]``; writes
``FOLDER/paper_figure7.png`` and prints the table (Markdown).
"""

import argparse
import math
from pathlib import Path

import numpy as np

import granflow
from granflow import plotting

#: Settings for a quick run (the test suite runs every example with these).
QUICK = {"resolution": 12, "phi_w_values": (5.0, 25.0)}

THETA_W, PHI = 13.0, 30.0


def first_wall_reflection(result):
    """The jump of ``sigma_n`` where the first line that ends on the wall meets it.

    ``wall.csv`` has two rows at that point, the upper region's first; the line's own arrays
    give the states on its two sides at its wall end."""
    line = next(d for d in result.summary["discontinuities"] if d["end_on"] == "wall")
    x_end = line["end"][0]
    rows = np.flatnonzero(np.isclose(result.wall["x"], x_end, rtol=0.0, atol=1e-9))
    above, below = (float(result.wall["sigma_n"][i]) for i in rows[:2])
    k, field = line["k"], result.field
    end = {name: float(field[f"disc{k}_{name}"][-1]) for name in ("p_plus", "psi_plus", "p_minus", "psi_minus", "eta")}
    return {"k": k, "x": x_end, "above": above, "below": below, "jump": above - below,
            "psi_plus": math.degrees(end["psi_plus"]), "psi_minus": math.degrees(end["psi_minus"]),
            "eta": math.degrees(end["eta"]), "p_ratio": end["p_minus"] / end["p_plus"],
            "psi_w": result.summary["wall_psi_deg"]}


def table(rows):
    """The jump table as Markdown (kPa, deg)."""
    lines = ["| phi_w (deg) | x of the reflection (m) | sigma_n above (kPa) | sigma_n below (kPa) | jump (kPa) "
             "| psi_w = psi+ (deg) | psi- (deg) | eta (deg) | psi+ - eta (deg) | p-/p+ | (p-/p+)^2 | below/above |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for phi_w, r in rows.items():
        lines.append(f"| {phi_w:g} | {r['x']:.3f} | {r['above'] / 1e3:.2f} | {r['below'] / 1e3:.2f} | "
                     f"{r['jump'] / 1e3:.2f} | {r['psi_plus']:.2f} | {r['psi_minus']:.2f} | {r['eta']:.2f} | "
                     f"{r['psi_plus'] - r['eta']:.2f} | {r['p_ratio']:.4f} | {r['p_ratio'] ** 2:.4f} | "
                     f"{r['below'] / r['above']:.4f} |")
    return "\n".join(lines)


def main(resolution=24, out="examples-output", phi_w_values=(5.0, 10.0, 15.0, 20.0, 25.0)):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    results = {phi_w: granflow.solve_hopper(theta_w=THETA_W, phi=PHI, phi_w=phi_w, resolution=resolution)
               for phi_w in phi_w_values}
    rows = {phi_w: first_wall_reflection(r) for phi_w, r in results.items()}
    print(f"theta_w = {THETA_W:g}, phi = {PHI:g} deg, free surface, discharge, resolution {resolution}")
    print(table(rows))
    fig, ax = plt.subplots(figsize=(6.0, 6.0), constrained_layout=True)
    colours = plt.get_cmap("viridis")
    for i, (phi_w, result) in enumerate(results.items()):
        colour = colours(i / max(1, len(results) - 1) * 0.85)
        plotting.plot_wall_pressure(result, ax=ax, label=f"phi_w = {phi_w:g} deg", colour=colour, references=False)
        r = rows[phi_w]
        ax.plot([r["above"] / 1e3, r["below"] / 1e3], [r["x"], r["x"]], color=colour, lw=3.0, alpha=0.5)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(f"Wall pressure, theta_w = {THETA_W:g}, phi = {PHI:g} deg, free surface, discharge\n"
                 "thick: the jump at the first wall reflection", fontsize=9)
    path = Path(out)
    path.mkdir(parents=True, exist_ok=True)
    fig.savefig(path / "paper_figure7.png", dpi=80)
    plt.close(fig)
    print(f"figure written to {path / 'paper_figure7.png'}")
    return rows


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=24)
    parser.add_argument("--out", default="examples-output")
    args = parser.parse_args()
    main(args.resolution, args.out)
