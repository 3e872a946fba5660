#!/usr/bin/env python3
"""view.* (tests/CMakeLists.txt): `strata view` in a real window on a virtual X server (Xvfb).

The viewer is a front-end to the one renderer, so after N spp its window shows, pixel for pixel,
the PNG that `strata render` writes with the same settings and --spp N. The window's pixels are
read from the X server (xwd), keys are sent with xdotool, and the window is closed as a window
manager closes it (WM_DELETE_WINDOW, through libX11). Every image comparison is exact.

Usage: view-test.py STRATA CASE WORKDIR   (CASE: switches | reference; exit 77 = skipped: no Xvfb)
"""
import ctypes
import os
import select
import shutil
import signal
import struct
import subprocess
import sys
import time
import zlib

TIMEOUT = 60  # seconds for any one step; a hang fails the test instead of blocking CTest
SPP = 8
SIZE = 48  # the Cornell box is square: 48 x 48


def fail(message):
    print(f"view-test: FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def read_png(path):
    """RGB rows of an 8-bit RGB PNG (what strata writes), as bytes."""
    data = open(path, "rb").read()
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and colour == 2, "8-bit RGB expected"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw, stride, out, prev = zlib.decompress(idat), width * 3, bytearray(), bytearray(width * 3)
    for y in range(height):
        kind, row = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = row[i - 3] if i >= 3 else 0
            b, c = prev[i], prev[i - 3] if i >= 3 else 0
            if kind == 1:
                row[i] = (row[i] + a) & 255
            elif kind == 2:
                row[i] = (row[i] + b) & 255
            elif kind == 3:
                row[i] = (row[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                row[i] = (row[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out += row
        prev = row
    return width, height, bytes(out)


def read_xwd(path):
    """RGB rows of a 24/32-bit TrueColor xwd dump (Xvfb's default visual)."""
    data = open(path, "rb").read()
    header = struct.unpack(">25I", data[:100])
    header_size, width, height = header[0], header[4], header[5]
    bits_per_pixel, bytes_per_line, ncolors = header[11], header[12], header[19]
    byte_order = header[7]  # 0: LSBFirst
    red_mask, green_mask, blue_mask = header[14], header[15], header[16]
    assert bits_per_pixel == 32, f"{bits_per_pixel} bits per pixel"
    pixels = data[header_size + 12 * ncolors:]
    order = "<" if byte_order == 0 else ">"
    shift = lambda mask: (mask & -mask).bit_length() - 1
    out = bytearray()
    for y in range(height):
        row = pixels[y * bytes_per_line:y * bytes_per_line + 4 * width]
        for (v,) in struct.iter_unpack(order + "I", row):
            out += bytes(((v & m) >> shift(m)) for m in (red_mask, green_mask, blue_mask))
    return width, height, bytes(out)


class Viewer:
    def __init__(self, strata, args, env):
        self.proc = subprocess.Popen([strata, "view", *args], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, env=env, text=True)
        self.env = env
        self.lines = []

    def wait_line(self, prefix):
        """The next stdout line that starts with prefix (earlier lines are kept)."""
        deadline = time.time() + TIMEOUT
        while time.time() < deadline:
            ready, _, _ = select.select([self.proc.stdout], [], [], 0.5)
            if ready:
                line = self.proc.stdout.readline()
                if not line:
                    fail(f"the viewer ended before '{prefix}': {self.proc.stderr.read()}")
                self.lines.append(line.rstrip("\n"))
                if line.startswith(prefix):
                    return line.rstrip("\n")
        fail(f"no '{prefix}' within {TIMEOUT} s; stdout: {self.lines}")

    def xdo(self, *args):
        return subprocess.run(["xdotool", *args], env=self.env, check=True, capture_output=True,
                              text=True, timeout=TIMEOUT).stdout.strip()

    def window(self):
        return self.xdo("search", "--sync", "--name", "^strata view").split()[0]

    def key(self, name):
        self.xdo("key", "--window", self.window(), name)

    def grab(self, path):
        subprocess.run(["xwd", "-silent", "-id", self.window(), "-out", path], env=self.env,
                       check=True, timeout=TIMEOUT)
        return read_xwd(path)

    def title(self):
        return self.xdo("getwindowname", self.window())

    def exit_code(self):
        try:
            return self.proc.wait(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            fail("the viewer did not exit")


def close_window(display, window):
    """What a window manager does when the user closes the window: a WM_DELETE_WINDOW message."""
    x11 = ctypes.CDLL("libX11.so.6")
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x11.XInternAtom.restype = ctypes.c_ulong
    x11.XInternAtom.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int]
    x11.XSendEvent.argtypes = [ctypes.c_void_p, ctypes.c_ulong, ctypes.c_int, ctypes.c_long,
                               ctypes.c_void_p]
    x11.XFlush.argtypes = [ctypes.c_void_p]
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]

    class ClientMessage(ctypes.Structure):  # XClientMessageEvent, padded to sizeof(XEvent)
        _fields_ = [("type", ctypes.c_int), ("serial", ctypes.c_ulong), ("send_event", ctypes.c_int),
                    ("display", ctypes.c_void_p), ("window", ctypes.c_ulong),
                    ("message_type", ctypes.c_ulong), ("format", ctypes.c_int),
                    ("data", ctypes.c_long * 5), ("pad", ctypes.c_long * 12)]

    d = x11.XOpenDisplay(display.encode())
    event = ClientMessage(type=33, send_event=1, display=d, window=int(window),
                          message_type=x11.XInternAtom(d, b"WM_PROTOCOLS", 0), format=32)
    event.data[0] = x11.XInternAtom(d, b"WM_DELETE_WINDOW", 0)
    x11.XSendEvent(d, int(window), 0, 0, ctypes.byref(event))
    x11.XFlush(d)
    x11.XCloseDisplay(d)


def render(strata, work, name, *flags):
    png = os.path.join(work, name + ".png")
    subprocess.run([strata, "render", "cornell-box", "--size", str(SIZE), "--spp", str(SPP), "-q",
                    "-o", png, "-o", os.path.join(work, name + ".exr"), *flags], check=True,
                   timeout=TIMEOUT)
    return read_png(png)


def same(window, image, what):
    if window[:2] != image[:2]:
        fail(f"{what}: the window is {window[0]}x{window[1]}, the image {image[0]}x{image[1]}")
    differ = sum(1 for i in range(0, len(image[2]), 3) if window[2][i:i + 3] != image[2][i:i + 3])
    if differ:
        fail(f"{what}: {differ} of {image[0] * image[1]} pixels differ")
    print(f"view-test: {what}: all {image[0] * image[1]} pixels equal")


def switches(strata, work, env):
    """mis after N spp = render's PNG; F12 writes render's EXR and PNG; key 3 (nee) = render's
    nee; split view (s, Tab, 4): nee left, mis right at equal time; Ctrl-C exits 130."""
    mis = render(strata, work, "mis")
    nee = render(strata, work, "nee", "--integrator", "nee")
    if nee[2] == mis[2]:
        fail("nee and mis render the same image: the switch test could not fail")
    out = os.path.join(work, "saved")
    v = Viewer(strata, ["cornell-box", "--size", str(SIZE), "--spp", str(SPP), "-o", out + ".exr",
                        "-o", out + ".png"], env)
    v.wait_line(f"strata view: reached {SPP} spp")
    same(v.grab(os.path.join(work, "mis.xwd")), mis, "mis in the window")
    v.key("F12")
    v.wait_line("strata view: wrote")
    if open(out + ".png", "rb").read() != open(os.path.join(work, "mis.png"), "rb").read():
        fail("the saved PNG differs from render's")
    compare = subprocess.run([strata, "compare", out + ".exr", os.path.join(work, "mis.exr")],
                             capture_output=True, text=True, check=True).stdout
    if not compare.startswith("MSE     0\n"):
        fail(f"the saved EXR differs from render's: {compare}")
    print("view-test: the saved EXR and PNG are render's")
    v.key("3")
    v.wait_line(f"strata view: reached {SPP} spp: --integrator nee")
    same(v.grab(os.path.join(work, "nee.xwd")), nee, "key 3 (nee) in the window")
    v.key("s")
    v.key("Tab")
    v.key("4")
    v.wait_line(f"strata view: reached {SPP} spp: --integrator nee; --integrator mis")
    w, h, split = v.grab(os.path.join(work, "split.xwd"))
    half = SIZE // 2
    expected = bytearray()
    for y in range(h):
        row = slice(3 * y * w, 3 * (y + 1) * w)
        expected += nee[2][row][:3 * half] + b"\xff\xff\xff" + mis[2][row][3 * (half + 1):]
    same((w, h, split), (w, h, bytes(expected)), "split view: nee | mis")
    v.proc.send_signal(signal.SIGINT)
    if (code := v.exit_code()) != 130:
        fail(f"Ctrl-C: exit code {code}, not 130")
    print("view-test: Ctrl-C exits 130")


def reference(strata, work, env):
    """--reference of the same render: relMSE 0 in the title, the error map black above its bar;
    closing the window exits 0."""
    render(strata, work, "ref")
    v = Viewer(strata, ["cornell-box", "--size", str(SIZE), "--spp", str(SPP), "--reference",
                        os.path.join(work, "ref.exr")], env)
    v.wait_line(f"strata view: reached {SPP} spp")
    if ", relMSE 0 |" not in v.title():
        fail(f"relMSE against the same render is not 0: {v.title()}")
    v.key("e")
    deadline = time.time() + TIMEOUT
    while "error map" not in v.title():
        if time.time() > deadline:
            fail("the error map did not show")
        time.sleep(0.05)
    w, h, pixels = v.grab(os.path.join(work, "error.xwd"))
    bar = min(12, h // 8)
    if any(pixels[:3 * w * (h - bar)]):
        fail("the error map of identical images is not black")
    if not any(pixels[3 * w * (h - bar):]):
        fail("no colour bar")
    print("view-test: relMSE 0 in the title, the error map black above its colour bar")
    close_window(env["DISPLAY"], v.window())
    if (code := v.exit_code()) != 0:
        fail(f"closing the window: exit code {code}, not 0")
    print("view-test: closing the window exits 0")


def main():
    strata, case, work = sys.argv[1:4]
    if shutil.which("Xvfb") is None:
        print("view-test: SKIP: Xvfb is not installed (scripts/install-deps.sh installs xvfb)")
        return 77
    for tool in ("xdotool", "xwd"):
        if shutil.which(tool) is None:
            fail(f"{tool} is not installed (scripts/install-deps.sh installs it)")
    os.makedirs(work, exist_ok=True)
    read_fd, write_fd = os.pipe()
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(write_fd), "-screen", "0", "320x240x24",
                             "-nolisten", "tcp"], pass_fds=[write_fd], stderr=subprocess.DEVNULL)
    os.close(write_fd)
    try:
        ready, _, _ = select.select([read_fd], [], [], TIMEOUT)
        number = os.read(read_fd, 64).decode().strip() if ready else ""
        if not number:
            fail("Xvfb did not start")
        env = dict(os.environ, DISPLAY=":" + number)
        env.pop("WAYLAND_DISPLAY", None)
        {"switches": switches, "reference": reference}[case](strata, work, env)
    finally:
        xvfb.terminate()
        xvfb.wait()
    return 0


if __name__ == "__main__":
    sys.exit(main())
