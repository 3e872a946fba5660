#!/usr/bin/python3
"""Which samples count in a guided render (scripts/guiding-which-samples.sh).

    guiding-which-samples.py OUT N SEEDS SCENE…

OUT/which-samples/SCENE-sSEED-{N,31,15}.exr are one seed's guided renders of N, 31 and 15 spp;
the smaller ones are the first samples of the larger, so (N I_N − m I_m) / (N − m) is the image of
samples ≥ m of the very same render (equal time, training included). Prints, per scene, the median
over seeds of relMSE (compare.h's: mean of (t − r)² / (r² + 0.01)) against the ground truth
OUT/SCENE/ground-truth-*.exr for every sample, samples ≥ 15 and samples ≥ 31, then each seed's.
"""
import glob
import statistics
import sys

import numpy as np
import strata


def image(path):
    return np.asarray(strata.read_exr(path).rgb, dtype=np.float64)


def relmse(test, reference):
    return float(np.mean((test - reference) ** 2 / (reference * reference + 0.01)))


def main(out, n, seeds, scenes):
    print("| scene | every sample | samples ≥ 15 | samples ≥ 31 (Müller) | seeds: all/≥15/≥31 |")
    print("|---|---|---|---|---|")
    for scene in scenes:
        reference = image(glob.glob(f"{out}/{scene}/ground-truth-*.exr")[0])
        res = {"all": [], 15: [], 31: []}
        for seed in range(1, seeds + 1):
            whole = image(f"{out}/which-samples/{scene}-s{seed}-{n}.exr")
            res["all"].append(relmse(whole, reference))
            for m in (15, 31):
                first = image(f"{out}/which-samples/{scene}-s{seed}-{m}.exr")
                res[m].append(relmse((n * whole - m * first) / (n - m), reference))
        med = {k: statistics.median(v) for k, v in res.items()}
        each = " ".join(f"{a:.3g}/{b:.3g}/{c:.3g}" for a, b, c in zip(res["all"], res[15], res[31]))
        print(f"| {scene} | {med['all']:.4g} | {med[15]:.4g} | {med[31]:.4g} | {each} |")


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4:])
