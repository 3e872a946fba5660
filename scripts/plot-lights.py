#!/usr/bin/python3
"""Bar chart of the veach-mis part of the many-lights study (bench/study_lights.cpp).

    plot-lights.py VEACH.CSV OUT.PNG

One panel per sampler: for each plate (1 = sharpest), the relMSE of every light selector, on a
log axis (direct light, `mis`, 32 spp, mean over seeds).
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: plot-lights.py VEACH.CSV OUT.PNG")
    data = defaultdict(lambda: defaultdict(dict))  # sampler -> selector -> plate -> relMSE
    with open(sys.argv[1], newline="") as f:
        for row in csv.DictReader(f):
            data[row["sampler"]][row["selector"]][int(row["plate"])] = float(row["relmse"])
    samplers = list(data)
    fig, axes = plt.subplots(1, len(samplers), figsize=(6.5 * len(samplers), 4.2), squeeze=False)
    for ax, sampler in zip(axes.flat, samplers):
        selectors = list(data[sampler])
        width = 0.8 / len(selectors)
        for i, selector in enumerate(selectors):
            plates = sorted(data[sampler][selector])
            ax.bar([p + (i - (len(selectors) - 1) / 2) * width for p in plates],
                   [max(data[sampler][selector][p], 1e-6) for p in plates], width, label=selector)
        ax.set_yscale("log")
        ax.set_xticks([1, 2, 3, 4], ["plate 1\n(sharpest)", "plate 2", "plate 3", "plate 4\n(roughest)"])
        ax.set_ylabel("relMSE (32 spp, direct light, mis)")
        ax.set_title(f"veach-mis, {sampler} samples")
        ax.grid(True, axis="y", which="both", alpha=0.3)
    axes.flat[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
