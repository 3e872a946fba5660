#!/usr/bin/env python3
"""Writes a sun-and-sky environment map as a Radiance RGBE .hdr (run-length encoded scanlines).

    scripts/make-sun-sky.py OUT.hdr [WIDTH HEIGHT]      (default 512 x 256)

Equirectangular in strata's convention (lights/environment_light.h): +y up, row 0 the zenith,
u = 1/2 + atan2(z, x) / 2pi. Not a physical sky model, a plausible one that is easy to reason about:

* sky: a blend from a whitish horizon to a blue zenith by elevation, brightened around the sun
  (a forward-scattering glow, falling off over ~15 degrees);
* ground (below the horizon): a dim, constant grey-brown;
* sun: a disk of angular radius 2 degrees at elevation 30 degrees (azimuth 140 degrees, in front of
  and to the left of the built-in scene's camera), of constant radiance SUN_RADIANCE, chosen so
  that the sun gives about 80 % of the irradiance of a horizontal surface. Texels the disk's edge
  crosses are supersampled 8 x 8, so its area on the map matches the disk's.

The script prints the irradiance split it produced. Plain python3, no numpy.
"""

import math
import struct
import sys

SUN_ELEVATION = math.radians(30)
SUN_AZIMUTH = math.radians(140)  # strata's phi = atan2(z, x)
SUN_RADIUS = math.radians(2)
SUN_RADIANCE = (4200.0, 3900.0, 3400.0)  # warm white

ZENITH = (0.16, 0.32, 0.80)
HORIZON = (0.75, 0.80, 0.88)
GROUND = (0.10, 0.09, 0.075)
GLOW = (0.9, 0.75, 0.55)  # added near the sun, times exp(-angle / GLOW_WIDTH)
GLOW_WIDTH = math.radians(15)


def direction(u, v):
    phi, theta = 2 * math.pi * (u - 0.5), math.pi * v
    return (math.sin(theta) * math.cos(phi), math.cos(theta), math.sin(theta) * math.sin(phi))


SUN = direction(0.5 + SUN_AZIMUTH / (2 * math.pi), (math.pi / 2 - SUN_ELEVATION) / math.pi)
COS_SUN_RADIUS = math.cos(SUN_RADIUS)


def angle_to_sun(d):
    c = sum(a * b for a, b in zip(d, SUN))
    return math.acos(max(-1.0, min(1.0, c)))


def sky(d):
    """Radiance of the sky (without the sun disk) along unit direction d."""
    if d[1] < 0:
        return GROUND
    t = math.sqrt(d[1])  # elevation's sine, bent so the horizon band stays narrow
    glow = math.exp(-angle_to_sun(d) / GLOW_WIDTH)
    return tuple(h + (z - h) * t + g * glow for h, z, g in zip(HORIZON, ZENITH, GLOW))


def texel(x, y, width, height):
    u, v = (x + 0.5) / width, (y + 0.5) / height
    d = direction(u, v)
    base = sky(d)
    # Texels whose centre is within a texel's diagonal of the disk's rim: supersample the disk.
    texel_angle = math.pi / height * math.sqrt(2) * 1.5
    distance = angle_to_sun(d)
    if distance > SUN_RADIUS + texel_angle:
        return base
    n, inside = 8, 0
    for i in range(n):
        for j in range(n):
            s = direction((x + (i + 0.5) / n) / width, (y + (j + 0.5) / n) / height)
            inside += sum(a * b for a, b in zip(s, SUN)) >= COS_SUN_RADIUS
    f = inside / (n * n)
    return tuple(b * (1 - f) + s * f for b, s in zip(base, SUN_RADIANCE))


def rgbe(c):
    v = max(c)
    if v < 1e-32:
        return bytes(4)
    m, e = math.frexp(v)
    scale = m * 256.0 / v
    return bytes([min(255, int(c[0] * scale)), min(255, int(c[1] * scale)),
                  min(255, int(c[2] * scale)), e + 128])


def rle(channel):
    """One channel of a scanline, Radiance's new-style run-length encoding."""
    out, i, n = bytearray(), 0, len(channel)
    while i < n:
        run = 1
        while i + run < n and run < 127 and channel[i + run] == channel[i]:
            run += 1
        if run >= 4:
            out += bytes([128 + run, channel[i]])
            i += run
            continue
        j = i  # a literal, up to the next run of 4 or 128 bytes
        while j < n and j - i < 128:
            r = 1
            while j + r < n and r < 4 and channel[j + r] == channel[j]:
                r += 1
            if r >= 4:
                break
            j += 1
        out += bytes([j - i]) + bytes(channel[i:j])
        i = j
    return out


def main():
    if len(sys.argv) not in (2, 4):
        sys.exit(__doc__.split("\n\n")[1])
    out = sys.argv[1]
    width, height = (int(sys.argv[2]), int(sys.argv[3])) if len(sys.argv) == 4 else (512, 256)
    if width < 8 or width > 32767 or height < 4:
        sys.exit("WIDTH must lie in [8, 32767] (run-length encoded scanlines), HEIGHT >= 4")

    rows, e_sun, e_sky = [], [0.0] * 3, [0.0] * 3
    for y in range(height):
        row = [texel(x, y, width, height) for x in range(width)]
        rows.append(row)
        # Irradiance of an upward surface, by texel solid angle: sun and sky apart.
        t0, t1 = math.pi * y / height, math.pi * (y + 1) / height
        if t0 >= math.pi / 2:
            continue
        for x, c in enumerate(row):
            d = direction((x + 0.5) / width, (y + 0.5) / height)
            weight = 2 * math.pi / width * (math.cos(t0) - math.cos(t1)) * d[1]
            s = sky(d)
            for k in range(3):
                e_sky[k] += s[k] * weight
                e_sun[k] += (c[k] - s[k]) * weight

    with open(out, "wb") as f:
        f.write(b"#?RADIANCE\n# scripts/make-sun-sky.py\nFORMAT=32-bit_rle_rgbe\n\n")
        f.write(f"-Y {height} +X {width}\n".encode())
        for row in rows:
            pixels = [rgbe(c) for c in row]
            f.write(struct.pack(">BBH", 2, 2, width))
            for k in range(4):
                f.write(rle([p[k] for p in pixels]))
    luminance = lambda c: 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
    share = luminance(e_sun) / (luminance(e_sun) + luminance(e_sky))
    print(f"{out}: {width} x {height}; horizontal irradiance: sun {luminance(e_sun):.3f}, "
          f"sky {luminance(e_sky):.3f} (luminance): the sun gives {100 * share:.0f} %")


if __name__ == "__main__":
    main()
