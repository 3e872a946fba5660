#!/usr/bin/python3
"""The report of a `strata study` (src/strata/cli/study_command.cpp): report.md, index.html and
plots/ in the study's directory, from its results.csv and images/.

    study-report.py DIR

Per technique and budget: the mean relMSE over seeds with a 95 % confidence interval (Student's
t, since there are few seeds), seconds, spp and efficiency 1/(mean relMSE * mean seconds); the fitted
log-log convergence slopes (least squares of log relMSE on log spp, and on log seconds); each
technique's efficiency at the largest budget as a ratio to the first technique's. Plots: relMSE
against spp and against seconds (log-log, CI bands, each legend with the slope against its own
axis). Images: each technique at the largest budget (seed 1), a zoomed crop, and its false-colour
relMSE map with its colour bar. "Ground truth" is the image every error is measured against; a
"reference" is only ever a technique (`--integrator reference`, or the reference technique that
rendered the ground truth). The provenance (results.csv's "# key: value" lines: version, date,
machine, command) and every technique's settings (study.json) head report.md and index.html. A
debiased relMSE at or below zero (a ground truth with no more samples than the budget) is
flagged. Ctrl-C exits 130 without a traceback; the rows are untouched. index.html embeds everything (data: URIs), works from the file
system, and has an image comparison: flip between the techniques and the reference (buttons or the
arrow keys) and zoom into any point (click). On load it records in <body data-images-ok,
data-images-failed, data-errors> what decoded, for headless tests.
"""
import base64
import csv
import html
import json
import math
import os
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

def replace_atomically(path, write):
    """write(temp) then rename over path: a reader sees the old file or the new one, never half."""
    temp = f"{path}.tmp-{os.getpid()}"
    try:
        write(temp)
        os.replace(temp, path)
    finally:
        if os.path.exists(temp):
            os.remove(temp)


def write_text(path, text):
    def write(temp):
        with open(temp, "w") as f:
            f.write(text)
    replace_atomically(path, write)


# Two-sided 95 % Student t quantiles by degrees of freedom (1..30); the normal's beyond.
T95 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
       2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
       2.060, 2.056, 2.052, 2.048, 2.045, 2.042]


def mean_ci(values):
    n = len(values)
    m = sum(values) / n
    if n < 2:
        return m, float("nan")
    s = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1))
    t = T95[n - 2] if n - 1 <= len(T95) else 1.96
    return m, t * s / math.sqrt(n)


def slope(xs, ys):
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y > 0]
    if len(pts) < 2:
        return float("nan")
    n = len(pts)
    sx = sum(p[0] for p in pts)
    sy = sum(p[1] for p in pts)
    sxx = sum(p[0] ** 2 for p in pts)
    sxy = sum(p[0] * p[1] for p in pts)
    d = n * sxx - sx * sx
    return (n * sxy - sx * sy) / d if d != 0 else float("nan")


def load(directory):
    provenance = OrderedDict()
    with open(os.path.join(directory, "results.csv"), newline="") as f:
        lines = []
        for line in f:
            if line.startswith("# ") and ":" in line:
                key, value = line[2:].split(":", 1)
                provenance[key.strip()] = value.strip()
            elif not line.startswith("#"):
                lines.append(line)
        rows = list(csv.DictReader(lines))
    if not rows:
        sys.exit(f"study-report.py: {directory}/results.csv has no rows")
    techniques = OrderedDict()
    for r in rows:
        t = techniques.setdefault(r["technique"], {"slug": r["slug"], "budgets": OrderedDict()})
        t["budgets"].setdefault(float(r["budget"]), []).append(r)
    kind = rows[0]["budget_kind"]
    return techniques, kind, provenance


def summarise(techniques):
    out = OrderedDict()
    for name, t in techniques.items():
        points = []
        for budget in sorted(t["budgets"]):
            rs = t["budgets"][budget]
            rel = [float(r["relmse"]) for r in rs]
            sec = [float(r["seconds"]) for r in rs]
            spp = [float(r["spp"]) for r in rs]
            m, ci = mean_ci(rel)
            seconds = sum(sec) / len(sec)
            # 1/(mean relMSE · mean seconds), not the mean of the seeds' reciprocals, which one lucky
            # seed (or a relMSE at or below 0 after debiasing) would dominate.
            efficiency = 1 / (m * seconds) if m > 0 and seconds > 0 else float("nan")
            points.append({"budget": budget, "relmse": m, "ci": ci, "seconds": seconds,
                           "spp": sum(spp) / len(spp), "efficiency": efficiency, "seeds": len(rs)})
        out[name] = {"slug": t["slug"], "points": points,
                     "slope": {key: slope([p[key] for p in points], [p["relmse"] for p in points])
                               for key in ("spp", "seconds")}}
    return out


def plot(summary, x_key, x_label, slope_unit, path, title):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for name, s in summary.items():
        pts = [p for p in s["points"] if p["relmse"] > 0]
        if not pts:
            continue
        x = [p[x_key] for p in pts]
        y = [p["relmse"] for p in pts]
        lo = [max(p["relmse"] - p["ci"], p["relmse"] * 0.05) if p["ci"] == p["ci"] else p["relmse"] for p in pts]
        hi = [p["relmse"] + p["ci"] if p["ci"] == p["ci"] else p["relmse"] for p in pts]
        line, = ax.loglog(x, y, marker="o", markersize=3, label=f"{name} (slope {s['slope'][x_key]:.2f} per {slope_unit})")
        ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.2)
    ax.set_xlabel(x_label)
    ax.set_ylabel("relMSE (mean over seeds, 95 % CI)")
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, title="log relMSE against log " + slope_unit, title_fontsize=7)
    fig.tight_layout()
    replace_atomically(path, lambda temp: fig.savefig(temp, dpi=110, format="png"))
    plt.close(fig)


# The heat map's colours (image/compare.cpp, relMseHeatmap): log10 relMSE from -4 to 1 through
# these stops, as they appear in the PNG.
HEATMAP_STOPS = [(0, 0, 0), (0.1, 0.1, 0.6), (0.7, 0.1, 0.6), (1.0, 0.5, 0.1), (1.0, 0.9, 0.2),
                 (1, 1, 1)]


def colour_bar(path):
    """The colour bar of every relMSE map: one horizontal strip with a tick per decade."""
    from matplotlib.colors import LinearSegmentedColormap, LogNorm
    from matplotlib.cm import ScalarMappable
    cmap = LinearSegmentedColormap.from_list("strata-relmse", HEATMAP_STOPS)
    fig, ax = plt.subplots(figsize=(4.2, 0.75))
    bar = fig.colorbar(ScalarMappable(norm=LogNorm(1e-4, 10), cmap=cmap), cax=ax,
                       orientation="horizontal")
    bar.set_label("per-pixel relMSE (t - r)² / (r² + 0.01), mean over channels", fontsize=7)
    ax.tick_params(labelsize=7)
    fig.subplots_adjust(left=0.04, right=0.96, top=0.95, bottom=0.55)
    replace_atomically(path, lambda temp: fig.savefig(temp, dpi=110, format="png"))
    plt.close(fig)


def crop(src, dst, scale=4):
    """The central quarter (half the width and height) of an image, enlarged `scale`× (nearest)."""
    img = mpimg.imread(src)
    h, w = img.shape[:2]
    y0, x0 = h // 4, w // 4
    part = img[y0:y0 + max(1, h // 2), x0:x0 + max(1, w // 2)]
    part = np.repeat(np.repeat(part, scale, axis=0), scale, axis=1)
    replace_atomically(dst, lambda temp: mpimg.imsave(temp, np.clip(part, 0, 1), format="png"))


def data_uri(path):
    with open(path, "rb") as f:
        return "data:image/png;base64," + base64.b64encode(f.read()).decode("ascii")


def fmt(v, digits=4):
    return "nan" if v != v else f"{v:.{digits}g}"


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: study-report.py DIR")
    d = sys.argv[1]
    techniques, kind, provenance = load(d)
    summary = summarise(techniques)
    with open(os.path.join(d, "study.json")) as f:
        study = json.load(f)
    os.makedirs(os.path.join(d, "plots"), exist_ok=True)
    plot(summary, "spp", "samples per pixel", "spp", os.path.join(d, "plots", "error-vs-spp.png"),
         f"{study['scene']}: error against samples")
    plot(summary, "seconds", "seconds", "second",
         os.path.join(d, "plots", "error-vs-seconds.png"), f"{study['scene']}: error against time")
    colour_bar(os.path.join(d, "plots", "relmse-colorbar.png"))
    images = OrderedDict()
    for name, s in summary.items():
        img = os.path.join(d, "images", s["slug"] + ".png")
        err = os.path.join(d, "images", s["slug"] + "-error.png")
        if os.path.exists(img) and os.path.exists(err):
            c = os.path.join(d, "plots", s["slug"] + "-crop.png")
            crop(img, c)
            images[name] = {"image": img, "error": err, "crop": c}
    ref = os.path.join(d, "images", "ground-truth.png")
    if os.path.exists(ref):
        crop(ref, os.path.join(d, "plots", "ground-truth-crop.png"))

    names = list(summary)
    first = summary[names[0]]["points"][-1]["efficiency"]
    first = first if first == first else 0.0  # nan: no ratio
    unit = "spp" if kind == "spp" else "s"
    truth = study["reference"]
    truth_text = (f"the file {truth['file']}" if "file" in truth else
                  f"the reference technique mis with independent samples at {truth['spp']} spp")
    # The ground truth's own variance is subtracted from every error (debiased); where it has no
    # more samples than a budget, that estimate is noisy and can fall to or below zero.
    nonpositive = [(name, p) for name, s_ in summary.items() for p in s_["points"] if p["relmse"] <= 0]
    largest_spp = max(p["spp"] for s_ in summary.values() for p in s_["points"])
    warnings = []
    if nonpositive:
        warnings.append(f"{len(nonpositive)} mean debiased relMSE at or below 0 (e.g. {nonpositive[0][0]} "
                        f"at {fmt(nonpositive[0][1]['budget'])} {unit}): the error there is below what the "
                        "ground truth's own noise lets this study measure.")
    if "spp" in truth and truth["spp"] <= largest_spp:
        warnings.append(f"The ground truth has {truth['spp']} spp, no more than the largest budget "
                        f"({fmt(largest_spp)} spp): give --reference-spp well above it.")
    for w in warnings:
        print(f"study-report.py: warning: {w}", file=sys.stderr)
    settings = study.get("settings", [])

    # report.md
    md = [f"# Study: {study['scene']}", ""]
    md += [f"- {key}: `{value}`" if key == "command" else f"- {key}: {value}"
           for key, value in provenance.items()]
    md += ["", f"Techniques: {len(names)}; budgets ({kind}): "
           f"{', '.join(fmt(p['budget']) for p in summary[names[0]]['points'])}; "
           f"seeds: {study['seeds']}; ground truth: {truth_text}.", ""]
    md += [f"> **Warning.** {w}" for w in warnings] + ([""] if warnings else [])
    md += ["Settings of each technique:", ""] + [f"- {names[i] if i < len(names) else ''}: `{t.strip()}`"
                                                  for i, t in enumerate(settings)] + [""]
    md += [
          "| technique | budget | relMSE (mean ± 95 % CI) | seconds | spp | efficiency 1/(relMSE·s) |",
          "|---|---|---|---|---|---|"]
    for name, s in summary.items():
        for p in s["points"]:
            md.append(f"| {name} | {fmt(p['budget'])} {unit} | {fmt(p['relmse'])} ± {fmt(p['ci'], 2)} | "
                      f"{fmt(p['seconds'], 3)} | {fmt(p['spp'], 4)} | {fmt(p['efficiency'])} |")
    md += ["", "| technique | log-log slope against spp | against seconds | efficiency at the largest budget | ratio to the first |",
           "|---|---|---|---|---|"]
    for name, s in summary.items():
        e = s["points"][-1]["efficiency"]
        md.append(f"| {name} | {fmt(s['slope']['spp'], 3)} | {fmt(s['slope']['seconds'], 3)} | {fmt(e)} | "
                  f"{fmt(e / first if first > 0 else float('nan'), 3)} |")
    md += ["", "![error against samples](plots/error-vs-spp.png) ![error against time](plots/error-vs-seconds.png)", "",
           "relMSE maps against the ground truth, all on one scale: ![colour bar](plots/relmse-colorbar.png)", ""]
    for name, im in images.items():
        slug = summary[name]["slug"]
        md += [f"### {name}", "",
               f"![{name}](images/{slug}.png) ![crop](plots/{slug}-crop.png) ![relMSE map](images/{slug}-error.png)", ""]
    if os.path.exists(ref):
        md += ["### ground truth", "", f"{truth_text[0].upper() + truth_text[1:]}.", "",
               "![ground truth](images/ground-truth.png) ![crop](plots/ground-truth-crop.png)", ""]
    write_text(os.path.join(d, "report.md"), "\n".join(md) + "\n")

    # index.html
    rows = "".join(
        f"<tr><td>{html.escape(name)}</td><td>{fmt(p['budget'])} {unit}</td><td>{fmt(p['relmse'])} ± {fmt(p['ci'], 2)}</td>"
        f"<td>{fmt(p['seconds'], 3)}</td><td>{fmt(p['spp'], 4)}</td><td>{fmt(p['efficiency'])}</td></tr>"
        for name, s in summary.items() for p in s["points"])
    slopes = "".join(
        f"<tr><td>{html.escape(name)}</td><td>{fmt(s['slope']['spp'], 3)}</td><td>{fmt(s['slope']['seconds'], 3)}</td><td>{fmt(s['points'][-1]['efficiency'])}</td>"
        f"<td>{fmt(s['points'][-1]['efficiency'] / first if first > 0 else float('nan'), 3)}</td></tr>"
        for name, s in summary.items())
    flips = [(name, data_uri(im["image"])) for name, im in images.items()]
    if os.path.exists(ref):
        flips.append(("ground truth", data_uri(ref)))
    buttons = "".join(f'<button data-i="{i}">{html.escape(n)}</button>' for i, (n, _) in enumerate(flips))
    gallery = "".join(
        f'<figure><figcaption>{html.escape(name)}</figcaption><img src="{data_uri(im["image"])}" alt="image">'
        f'<img src="{data_uri(im["crop"])}" alt="crop"><img src="{data_uri(im["error"])}" alt="relMSE map"></figure>'
        for name, im in images.items())
    provenance_html = "".join(f"<li>{html.escape(k)}: {html.escape(v)}</li>" for k, v in provenance.items())
    warnings_html = "".join(f'<p class="warning"><b>Warning.</b> {html.escape(w)}</p>' for w in warnings)
    settings_html = "".join(f"<li>{html.escape(names[i] if i < len(names) else '')}: <code>{html.escape(t.strip())}</code></li>"
                            for i, t in enumerate(settings))
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>strata study: {html.escape(study['scene'])}</title>
<style>
body {{ font-family: sans-serif; margin: 1.5em; max-width: 1200px; }}
table {{ border-collapse: collapse; margin: 0.5em 0 1.5em; }} td, th {{ border: 1px solid #ccc; padding: 2px 8px; }}
.viewer {{ width: 512px; height: 512px; overflow: hidden; border: 1px solid #888; display: inline-block; }}
.viewer img {{ width: 100%; height: 100%; object-fit: contain; image-rendering: pixelated; transition: transform 0.15s; cursor: zoom-in; }}
figure {{ display: inline-block; margin: 0.5em; }} figure img {{ height: 160px; image-rendering: pixelated; margin-right: 4px; }}
button.on {{ background: #246; color: white; }}
img.bar {{ vertical-align: middle; }} .warning {{ background: #fde8c8; padding: 0.5em; }}
</style></head>
<body data-images-ok="0" data-images-failed="0" data-errors="0">
<h1>strata study: {html.escape(study['scene'])}</h1>
<ul class="provenance">{provenance_html}</ul>
<p>{len(names)} techniques, budgets in {kind}, {study['seeds']} seeds; ground truth: {html.escape(truth_text)}.</p>
{warnings_html}
<details><summary>Settings of each technique</summary><ul>{settings_html}</ul></details>
<h2>Error and efficiency</h2>
<table><tr><th>technique</th><th>budget</th><th>relMSE (mean ± 95 % CI)</th><th>seconds</th><th>spp</th><th>efficiency</th></tr>{rows}</table>
<table><tr><th>technique</th><th>slope against spp</th><th>against seconds</th><th>efficiency (largest budget)</th><th>ratio to the first</th></tr>{slopes}</table>
<h2>Convergence</h2>
<img src="{data_uri(os.path.join(d, 'plots', 'error-vs-spp.png'))}" alt="error against samples">
<img src="{data_uri(os.path.join(d, 'plots', 'error-vs-seconds.png'))}" alt="error against time">
<h2>Compare</h2>
<p>Flip with the buttons or the arrow keys; click the image to zoom 4× into that point, click again to zoom out.</p>
<div>{buttons}</div>
<div class="viewer"><img id="view" alt="comparison"></div>
<p id="caption"></p>
<h2>Images (largest budget, seed 1), crops and relMSE maps against the ground truth</h2>
<p>relMSE maps, all on one scale: <img class="bar" src="{data_uri(os.path.join(d, 'plots', 'relmse-colorbar.png'))}" alt="colour bar"></p>
{gallery}
<script>
const flips = {json.dumps(flips)};
const view = document.getElementById('view'), caption = document.getElementById('caption');
let current = 0, zoomed = false;
function show(i) {{
  current = (i + flips.length) % flips.length;
  view.src = flips[current][1];
  caption.textContent = flips[current][0];
  document.querySelectorAll('button[data-i]').forEach(b => b.classList.toggle('on', +b.dataset.i === current));
}}
document.querySelectorAll('button[data-i]').forEach(b => b.addEventListener('click', () => show(+b.dataset.i)));
document.addEventListener('keydown', e => {{ if (e.key === 'ArrowRight') show(current + 1); if (e.key === 'ArrowLeft') show(current - 1); }});
view.addEventListener('click', e => {{
  zoomed = !zoomed;
  const r = view.getBoundingClientRect();
  view.style.transformOrigin = `${{(e.clientX - r.left) / r.width * 100}}% ${{(e.clientY - r.top) / r.height * 100}}%`;
  view.style.transform = zoomed ? 'scale(4)' : 'none';
  view.style.cursor = zoomed ? 'zoom-out' : 'zoom-in';
}});
window.addEventListener('error', () => {{ document.body.dataset.errors = +document.body.dataset.errors + 1; }});
if (flips.length) show(0);
window.addEventListener('load', () => {{
  const imgs = Array.from(document.images);
  document.body.dataset.imagesOk = imgs.filter(i => i.complete && i.naturalWidth > 0).length;
  document.body.dataset.imagesFailed = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).length;
}});
</script>
</body></html>
"""
    write_text(os.path.join(d, "index.html"), page)


if __name__ == "__main__":
    try:
        main()
    except KeyboardInterrupt:
        print("study-report.py: interrupted; the report is incomplete, the rows are untouched",
              file=sys.stderr)
        sys.exit(130)
