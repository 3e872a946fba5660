#!/usr/bin/python3
"""The plot of `strata mc EXPERIMENT -o OUT.png` (src/strata/cli/mc_command.cpp).

    plot-mc.py MC.CSV OUT.png

Left: each estimator's measured mean with its 95 % confidence interval, and the truth as a line
(an unbiased estimator's interval holds it 95 % of the time). Right: the variance per sample,
measured (bars, with 95 % intervals) against the exact theory (black diamonds), on a log axis;
a zero-variance estimator is drawn at the axis floor and labelled.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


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
    positive = [v for v in var + theory if v > 0]
    floor = min(positive) / 10 if positive else 1e-6
    y = list(range(len(rows)))

    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 0.45 * len(rows) + 1.8), sharey=True)
    left.errorbar(mean, y, xerr=ci, fmt="o", capsize=3)
    left.axvline(truth, color="black", linestyle="--", linewidth=1, label=f"truth {truth:.6g}")
    left.set_yticks(y, names)
    left.invert_yaxis()
    left.set_xlabel("mean ± 95 % CI")
    left.legend(loc="best", fontsize=8)
    left.grid(True, axis="x", alpha=0.3)

    right.barh(y, [max(v, floor) for v in var], xerr=var_ci, alpha=0.7, label="measured")
    right.scatter([max(t, floor) for t in theory], y, marker="D", color="black", zorder=3,
                  label="theory")
    for i, t in enumerate(theory):
        if t == 0:
            right.annotate("zero variance", (floor, i), xytext=(4, -3), textcoords="offset points",
                           fontsize=8)
    right.set_xscale("log")
    right.set_xlabel("variance per sample (log)")
    right.legend(loc="best", fontsize=8)
    right.grid(True, axis="x", which="both", alpha=0.3)
    fig.suptitle(f"strata mc {rows[0]['experiment']}")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110, format="png")


if __name__ == "__main__":
    main()
