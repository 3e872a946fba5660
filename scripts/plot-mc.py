#!/usr/bin/python3
"""The plot of `strata mc EXPERIMENT -o OUT.png` (src/strata/cli/mc_command.cpp).

    plot-mc.py MC.CSV OUT.png

Left: each estimator's measured mean with its 95 % confidence interval, and the truth as a line
(an unbiased estimator's interval holds it 95 % of the time); plain tick labels, no offset.
Right: the variance per sample, measured (dots with 95 % intervals) against the exact theory
(black diamonds), on a log axis with a labelled tick at every 1, 2, 5 of each decade the values
span; a zero-variance estimator has no place on a log axis, so its row says "zero variance" in
words instead of a point at an arbitrary floor.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, MaxNLocator, NullFormatter  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: plot-mc.py MC.CSV OUT.png")
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit("plot-mc.py: no rows")
    names = [r["estimator"] for r in rows]
    mean = [float(r["mean"]) for r in rows]
    ci = [1.96 * float(r["standard_error"]) for r in rows]
    var = [float(r["variance"]) for r in rows]
    var_ci = [1.96 * float(r["variance_error"]) for r in rows]
    theory = [float(r["theory_variance"]) for r in rows]
    truth = float(rows[0]["truth"])
    y = list(range(len(rows)))

    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 0.45 * len(rows) + 1.8), sharey=True)
    left.errorbar(mean, y, xerr=ci, fmt="o", capsize=3, label="measured mean ± 95 % CI")
    left.axvline(truth, color="black", linestyle="--", linewidth=1, label=f"truth {truth:.6g}")
    left.set_yticks(y, names)
    left.invert_yaxis()
    left.set_xlabel("estimate")
    left.ticklabel_format(axis="x", style="plain", useOffset=False)
    left.xaxis.set_major_locator(MaxNLocator(6))
    # Legends above the axes, never over a row.
    left.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, fontsize=8, frameon=False)
    left.grid(True, axis="x", alpha=0.3)

    shown = [i for i in y if var[i] > 0]
    exact = [i for i in y if theory[i] > 0]
    # Hollow diamonds under the dots: where measurement and theory agree, both stay visible.
    right.scatter([theory[i] for i in exact], exact, marker="D", s=90, facecolors="none",
                  edgecolors="black", linewidths=1.5, zorder=2, label="theory (exact)")
    right.errorbar([var[i] for i in shown], shown, xerr=[var_ci[i] for i in shown], fmt="o",
                   capsize=3, zorder=3, label="measured ± 95 % CI")
    right.set_xscale("log")
    positive = [v for v in var + theory if v > 0]
    if positive:
        lo, hi = min(positive), max(positive)
        right.set_xlim(lo / 1.6, hi * 1.6)
    # Few decades: label 1, 2 and 5 of each, so the axis has several readable ticks.
    right.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    right.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    right.xaxis.set_minor_formatter(NullFormatter())
    for i in y:
        if var[i] == 0:
            words = "zero variance, as the theory says" if theory[i] == 0 else "measured zero variance"
            right.annotate(words, (0.02, i), xycoords=("axes fraction", "data"), va="center",
                           fontsize=8)
    right.set_xlabel("variance per sample (log scale)")
    right.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, fontsize=8, frameon=False)
    right.grid(True, axis="x", which="major", alpha=0.3)
    fig.suptitle(f"strata mc {rows[0]['experiment']}")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110, format="png")


if __name__ == "__main__":
    main()
