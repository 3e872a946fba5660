#!/usr/bin/env python3
"""The live viewer's numbers (README "The live viewer (issue 26)"), under Xvfb:

1. latency: `strata view cornell-box --size 512 --timings`, keys 3 and 4 (nee, mis) in turn, each
   after the last one's first frame: the viewer's own count of milliseconds from SDL's key event
   to the first tiles and to the first full frame (1 spp) of the new settings on screen;
2. overhead: samples/s of the viewer reaching --spp 16 at 256² against `strata render` of the same film and
   spp, alternating, RUNS each (medians);
3. the split-view screenshot: reference | mis at equal time, SECONDS of viewing, written as a PNG.

Usage: view-bench.py STRATA OUT_PNG [RUNS=3] [SECONDS=30]
"""
import importlib.util
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
import zlib
import struct

here = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location("viewtest", os.path.join(here, "../tests/view-test.py"))
vt = importlib.util.module_from_spec(spec)
spec.loader.exec_module(vt)


def write_png(path, width, height, rgb):
    raw = b"".join(b"\0" + rgb[3 * width * y:3 * width * (y + 1)] for y in range(height))
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def main():
    strata, out_png = sys.argv[1:3]
    runs = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    seconds = float(sys.argv[4]) if len(sys.argv) > 4 else 30
    work = tempfile.mkdtemp()
    read_fd, write_fd = os.pipe()
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(write_fd), "-screen", "0", "1024x768x24",
                             "-nolisten", "tcp"], pass_fds=[write_fd], stderr=subprocess.DEVNULL)
    os.close(write_fd)
    env = dict(os.environ, DISPLAY=":" + os.read(read_fd, 64).decode().strip())
    try:
        # 1. Latency.
        v = vt.Viewer(strata, ["cornell-box", "--size", "512", "--timings"], env)
        v.window()
        time.sleep(2)
        latencies, full = [], []
        for i in range(12):
            v.key("3" if i % 2 == 0 else "4")
            line = v.wait_line("strata view: ")
            while "ms from the input" not in line:
                line = v.wait_line("strata view: ")
            numbers = re.findall(r"(\d+) ms", line)
            latencies.append(float(numbers[0]))
            full.append(float(numbers[1]))
            time.sleep(0.5)
        v.proc.terminate()
        v.proc.wait()
        for name, values in (("first tiles", latencies), ("first full frame", full)):
            print(f"key -> {name} of the new settings on screen, 512^2: median "
                  f"{statistics.median(values):.0f} ms, min {min(values):.0f}, max "
                  f"{max(values):.0f} ({', '.join(f'{x:.0f}' for x in values)})")

        # 2. Overhead: samples/s at 256^2, 16 spp.
        viewer_rates, render_rates = [], []
        for _ in range(runs):
            v = vt.Viewer(strata, ["cornell-box", "--size", "256", "--spp", "16"], env)
            line = v.wait_line("strata view: reached 16 spp")
            viewer_rates.append(float(re.search(r"([\d.]+) M samples/s", line).group(1)))
            v.proc.terminate()
            v.proc.wait()
            r = subprocess.run([strata, "render", "cornell-box", "--size", "256", "--spp", "16",
                                "-o", os.path.join(work, "r.exr")], capture_output=True, text=True,
                               check=True).stdout
            render_rates.append(float(re.search(r"([\d.]+) M samples/s", r).group(1)))
        vm, rm = statistics.median(viewer_rates), statistics.median(render_rates)
        print(f"cornell-box mis 256^2 16 spp, M samples/s: viewer {vm:.3f} {viewer_rates}, render "
              f"{rm:.3f} {render_rates}: the viewer at {100 * vm / rm:.1f} % of render")

        # 3. The screenshot.
        v = vt.Viewer(strata, ["cornell-box", "--size", "256", "--integrator", "reference",
                               "--split", "--integrator mis"], env)
        v.window()
        time.sleep(seconds)
        print("title:", v.title())
        w, h, rgb = v.grab(os.path.join(work, "split.xwd"))
        write_png(out_png, w, h, rgb)
        v.proc.terminate()
        v.proc.wait()
        print(f"wrote {out_png}")
    finally:
        xvfb.terminate()
        xvfb.wait()


if __name__ == "__main__":
    main()
