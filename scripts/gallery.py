#!/usr/bin/python3
"""The gallery of the README from the studies of scripts/gallery.sh.

    gallery.py STUDIES_DIR DOCS_DIR

For each scene (STUDIES_DIR/NAME-spp and NAME-time, two `strata study` directories): a strip of
every technique's image at the largest spp and one at the largest time budget, each followed by
the reference; the two convergence plots; and in DOCS_DIR/gallery.md the efficiency table
(relMSE, seconds and efficiency at the largest budget, ratio to the first technique) of both.
Images go to DOCS_DIR/gallery/. Uses study-report.py's summary, so the numbers are the report's.
"""
import importlib.util
import os
import shutil
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location("study_report", os.path.join(here, "study-report.py"))
report = importlib.util.module_from_spec(spec)
spec.loader.exec_module(report)


def strip(study_dir, summary, path):
    images = []
    for name, s in summary.items():
        p = os.path.join(study_dir, "images", s["slug"] + ".png")
        if os.path.exists(p):
            images.append(mpimg.imread(p)[..., :3])
    ref = os.path.join(study_dir, "images", "reference.png")
    if os.path.exists(ref):
        images.append(mpimg.imread(ref)[..., :3])
    padded = [np.pad(i, ((3, 3), (3, 3), (0, 0)), constant_values=1.0) for i in images]
    report.replace_atomically(path, lambda t: mpimg.imsave(t, np.clip(np.concatenate(padded, axis=1), 0, 1), format="png"))


def table(summary, unit):
    first = list(summary.values())[0]["points"][-1]["efficiency"]
    first = first if first == first else 0.0
    rows = [f"| technique | relMSE at {report.fmt(list(summary.values())[0]['points'][-1]['budget'])} {unit} (95 % CI) "
            f"| seconds | spp | efficiency | × the first |", "|---|---|---|---|---|---|"]
    for name, s in summary.items():
        p = s["points"][-1]
        rows.append(f"| `{name}` | {report.fmt(p['relmse'])} ± {report.fmt(p['ci'], 2)} | {report.fmt(p['seconds'], 3)} | "
                    f"{report.fmt(p['spp'], 4)} | {report.fmt(p['efficiency'])} | "
                    f"{report.fmt(p['efficiency'] / first if first > 0 else float('nan'), 3)} |")
    return rows


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: gallery.py STUDIES_DIR DOCS_DIR")
    studies, docs = sys.argv[1], sys.argv[2]
    os.makedirs(os.path.join(docs, "gallery"), exist_ok=True)
    md = ["# Gallery", "",
          "Made by `make gallery` (scripts/gallery.sh): `strata study` of the four presets at equal spp "
          "and at equal time, 3 seeds, 192 px, against a `mis` reference at 1024 spp with independent "
          "samples. Strips, left to right: the `reference`, `bsdf`, `nee` and `mis` presets (seed 1, the largest budget), then the study's reference image. Efficiency = "
          "1/(relMSE · seconds).", ""]
    for name in sorted({d.rsplit("-", 1)[0] for d in os.listdir(studies)
                        if os.path.isdir(os.path.join(studies, d))}):
        md += [f"## {name}", ""]
        for kind, unit, plot in (("spp", "spp", "error-vs-spp.png"), ("time", "s", "error-vs-seconds.png")):
            d = os.path.join(studies, f"{name}-{kind}")
            if not os.path.exists(os.path.join(d, "results.csv")):
                continue
            techniques, _, _ = report.load(d)  # (techniques, budget kind, provenance)
            summary = report.summarise(techniques)
            strip_name = f"gallery/{name}-equal-{kind}.png"
            strip(d, summary, os.path.join(docs, strip_name))
            shutil.copyfile(os.path.join(d, "plots", plot), os.path.join(docs, f"gallery/{name}-{plot}"))
            md += [f"### equal {'samples' if kind == 'spp' else 'time'}", "",
                   f"![{name}, equal {kind}]({strip_name})", "",
                   f"![{name}: {plot}](gallery/{name}-{plot})", ""] + table(summary, unit) + [""]
    report.write_text(os.path.join(docs, "gallery.md"), "\n".join(md) + "\n")


if __name__ == "__main__":
    main()
