#!/usr/bin/env python3
"""strata from Python, notebook style: two techniques on the Cornell box, error against spp.

    PYTHONPATH=build/python /usr/bin/python3 docs/python-example.py -o error-vs-spp.png

Renders a ground truth once (mis with independent samples, many spp), then bsdf (BSDF sampling
alone) and mis (NEE + BSDF sampling under the balance heuristic) at 1, 2, 4, … spp, and plots
each one's relMSE against spp on log-log axes: both fall as 1/spp (Monte Carlo's slope -1), and
the gap between the lines is the variance mis removes. Prints the numbers as a table.
"""
import argparse

import matplotlib

matplotlib.use("Agg")  # a file, no display
import matplotlib.pyplot as plt  # noqa: E402

import strata  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--scene", default="cornell-box")
parser.add_argument("--size", type=int, default=96, help="the film's longer side")
parser.add_argument("--max-spp", type=int, default=64)
parser.add_argument("--reference-spp", type=int, default=2048)
parser.add_argument("-o", "--output", default="error-vs-spp.png")
args = parser.parse_args()

scene = strata.load(args.scene)  # loaded and built once; every render below shares it
reference = strata.render(scene, size=args.size, spp=args.reference_spp, integrator="mis",
                          sampler="independent", seed=1000)
spps = [2**k for k in range(args.max_spp.bit_length()) if 2**k <= args.max_spp]

print("technique  spp  relMSE     seconds")
fig, ax = plt.subplots(figsize=(6, 4))
for technique in ("bsdf", "mis"):
    errors = []
    for spp in spps:
        image = strata.render(scene, size=args.size, spp=spp, integrator=technique, seed=1)
        # The ground truth's own variance removed: E[(t - r)^2] = E[(t - mu)^2] + Var(r).
        errors.append(strata.compare(image, reference)["debiased_rel_mse"])
        print(f"{technique:9}  {spp:3}  {errors[-1]:.4e}  {image.seconds:.3f}")
    ax.loglog(spps, errors, "o-", label=f"integrator='{technique}'")
ax.loglog(spps, [errors[0] / s for s in spps], "k:", label="slope -1 (1/spp)")
ax.set_xlabel("samples per pixel")
ax.set_ylabel("relMSE against the ground truth")
ax.set_title(f"{args.scene}, {reference.width}x{reference.height}: "
             f"ground truth {args.reference_spp} spp")
ax.legend(loc="lower left", fontsize=8)
fig.tight_layout()
fig.savefig(args.output, dpi=110)
print(f"wrote {args.output}")
