#!/usr/bin/python3
"""Path guiding's equal-time plot and table from the studies of scripts/guiding-study.sh.

    plot-guiding.py STUDIES_DIR [STUDIES_DIR…] OUT.png

Each subdirectory of a STUDIES_DIR is a `strata study` with the axis guiding=off,on and a time
budget; per scene and budget, the median over seeds of relMSE and of seconds (training
included) for each technique, drawn against each other (log-log), and printed as a Markdown table
with the efficiency ratio 1 / (relMSE · s), guided over unguided, at each budget. Several
STUDIES_DIRs (e.g. a longer budget studied apart) are merged scene by scene.
"""
import csv
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def main(dirs, out_png):
    studies = {}
    for top in dirs:
        for d in os.listdir(top):
            if os.path.exists(os.path.join(top, d, "results.csv")):
                studies.setdefault(d, []).append(os.path.join(top, d, "results.csv"))
    scenes = sorted(studies)
    fig, axes = plt.subplots(1, len(scenes), figsize=(4 * len(scenes), 3.6), squeeze=False)
    print("| scene | budget | relMSE off | relMSE on | seconds off / on | efficiency on / off |")
    print("|---|---|---|---|---|---|")
    for ax, scene in zip(axes[0], scenes):
        by = {}
        for path in studies[scene]:
            for r in rows(path):
                by.setdefault((r["technique"], float(r["budget"])), []).append(r)
        techniques = sorted({t for t, _ in by})
        budgets = sorted({b for _, b in by})
        med = {k: (statistics.median(float(r["relmse"]) for r in v),
                   statistics.median(float(r["seconds"]) for r in v)) for k, v in by.items()}
        for t in techniques:
            pts = [med[(t, b)] for b in budgets if (t, b) in med]
            ax.loglog([p[1] for p in pts], [p[0] for p in pts], "o-", label=t)
        ax.set_title(scene)
        ax.set_xlabel("seconds (training included)")
        ax.set_ylabel("relMSE (median of seeds)")
        ax.legend(fontsize=8)
        off = next(t for t in techniques if "no-guiding" in t)
        on = next(t for t in techniques if "no-guiding" not in t)
        for b in budgets:
            (e0, s0), (e1, s1) = med[(off, b)], med[(on, b)]
            print(f"| {scene} | {b:g} s | {e0:.4g} | {e1:.4g} | {s0:.2f} / {s1:.2f} | "
                  f"{(e0 * s0) / (e1 * s1):.2f}× |")
    fig.tight_layout()
    fig.savefig(out_png, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1:-1], sys.argv[-1])
