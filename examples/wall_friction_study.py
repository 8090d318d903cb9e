"""The effect of wall friction on the wall pressure (the reference paper's figure 7).

theta_w = 13 deg, phi = 30 deg, free surface, discharge, for several wall friction angles:
the normal wall stress of each run on one set of axes, with the Jenike radial field of the
smoothest wall for scale.  Run ``python examples/wall_friction_study.py [--resolution N]
[--out FOLDER]``; writes ``FOLDER/wall_friction_study.png``.

A run that stops with a numerical error (possible on very coarse nets of this steep hopper,
whose lines are within a few degrees of a characteristic) is reported and left out of the
figure (see docs/limits.md).
"""

import argparse
from pathlib import Path

import granflow
from granflow import plotting
from granflow.errors import NumericalError

#: Settings for a quick run (the test suite runs every example with these).
QUICK = {"resolution": 8, "phi_w_values": (8.0, 14.0)}


def main(resolution=24, out="examples-output", phi_w_values=(5.0, 8.0, 11.5, 14.0, 17.0)):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    results = {}
    for phi_w in phi_w_values:
        try:
            result = granflow.solve_hopper(theta_w=13.0, phi=30.0, phi_w=phi_w, resolution=resolution)
        except NumericalError as exc:
            print(f"phi_w = {phi_w:g} deg: not solved ({exc})")
            continue
        results[phi_w] = result
        s = result.summary
        print(f"phi_w = {phi_w:g} deg: {len(s['discontinuities'])} lines, largest wall stress "
              f"{s['wall_sigma_n_max'] / 1e3:.2f} kPa, normal wall force {s['wall_force_normal'] / 1e3:.2f} kN/m")
    if not results:
        raise RuntimeError("no wall friction angle could be solved")
    fig, ax = plt.subplots(figsize=(6.5, 6.5), constrained_layout=True)
    colours = plt.get_cmap("viridis")
    for i, (phi_w, result) in enumerate(sorted(results.items())):
        plotting.plot_wall_pressure(result, ax=ax, label=f"granflow, phi_w = {phi_w:g} deg",
                                    colour=colours(i / max(1, len(results) - 1) * 0.85), references=False)
    smoothest = results[min(results)]
    x = smoothest.wall["x"]
    radial = plotting.radial_wall_pressure(smoothest, x)
    if radial is not None:
        ax.plot(radial / 1e3, x, color="tab:blue", ls="--", lw=1.0,
                label=f"Jenike radial field, phi_w = {min(results):g} deg")
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title("Effect of wall friction on the wall pressure\ntheta_w = 13, phi = 30 deg, free surface, discharge",
                 fontsize=10)
    path = Path(out)
    path.mkdir(parents=True, exist_ok=True)
    fig.savefig(path / "wall_friction_study.png", dpi=100)
    plt.close(fig)
    print(f"figure written to {path / 'wall_friction_study.png'}")
    return results


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=24)
    parser.add_argument("--out", default="examples-output")
    args = parser.parse_args()
    main(args.resolution, args.out)
