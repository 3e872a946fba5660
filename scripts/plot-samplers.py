#!/usr/bin/python3
"""Log-log convergence plots of the sampler study (bench/study_samplers.cpp).

    plot-samplers.py SAMPLERS.CSV OUT.PNG

One panel per case: relMSE against spp for every sampler, with its fitted slope in the legend
(least squares on log relMSE vs log spp, the same fit the study prints) and, for scale, the
N^-1 line of independent Monte Carlo through the first independent point.
"""
import csv
import math
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def slope(points):
    pts = [(math.log(s), math.log(e)) for s, e in points if e > 0]
    n = len(pts)
    if n < 2:
        return float("nan")
    sx = sum(x for x, _ in pts)
    sy = sum(y for _, y in pts)
    sxx = sum(x * x for x, _ in pts)
    sxy = sum(x * y for x, y in pts)
    return (n * sxy - sx * sy) / (n * sxx - sx * sx)


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: plot-samplers.py SAMPLERS.CSV OUT.PNG")
    data = defaultdict(lambda: defaultdict(list))
    with open(sys.argv[1], newline="") as f:
        for row in csv.DictReader(f):
            data[row["case"]][row["sampler"]].append((int(row["spp"]), float(row["relmse"])))
    cases = list(data)
    columns = min(3, len(cases))
    rows = math.ceil(len(cases) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(5 * columns, 4 * rows), squeeze=False)
    for ax, case in zip(axes.flat, cases):
        for sampler, points in data[case].items():
            points.sort()
            spp = [s for s, e in points if e > 0]
            err = [e for s, e in points if e > 0]
            ax.loglog(spp, err, marker="o", markersize=3,
                      label=f"{sampler} (slope {slope(points):.2f})")
        first = sorted(data[case].get("independent", []))
        if first:
            s0, e0 = first[0]
            xs = [s0, max(s for s, _ in first)]
            ax.loglog(xs, [e0 * s0 / x for x in xs], "k:", linewidth=1, label="N^-1")
        ax.set_title(case)
        ax.set_xlabel("samples per pixel")
        ax.set_ylabel("relMSE")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    for ax in list(axes.flat)[len(cases):]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=90)


if __name__ == "__main__":
    main()
