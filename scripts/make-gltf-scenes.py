#!/usr/bin/env python3
"""Writes strata's built-in glTF scenes into scenes/ (plain python3: json, struct, zlib).

  cornell-box-gltf/   the Cornell box of scenes/cornell-box as glTF: the same triangles in the same
                      order, Lambertian materials (metallic 0 with KHR_materials_specular factor 0,
                      which strata reads as pure diffuse) and the light's Ke as emissive factor ×
                      KHR_materials_emissive_strength. Must render to the same image as the OBJ.
  textured-room/      a room (.gltf + .bin + PNG textures): checker floor (base colour and
                      metallic-roughness textures), a normal-mapped back wall, red and green
                      walls, a ceiling panel whose emission is a texture, a gold metal sphere, a
                      rough plastic box, a glass sphere (KHR_materials_transmission) and an
                      alpha-masked screen; its camera is in the file.
  textured-room-glb/  the same room as one binary .glb (images in buffer views).
  textured-sky/       the room's objects on the checker ground, lit by scenes/sun-sky's map.

Run from the repository root: python3 scripts/make-gltf-scenes.py
"""
import json
import math
import os
import struct
import zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes")


def png(width, height, pixel):
    """An 8-bit RGBA PNG; pixel(x, y) -> (r, g, b, a) in 0..255."""
    raw = b"".join(b"\0" + bytes(c for x in range(width) for c in pixel(x, y)) for y in range(height))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


class Builder:
    """Accumulates one glTF document and its binary buffer."""

    def __init__(self):
        self.doc = {"asset": {"version": "2.0", "generator": "strata scripts/make-gltf-scenes.py"},
                    "scenes": [{"nodes": []}], "scene": 0, "nodes": [], "meshes": [], "materials": [],
                    "accessors": [], "bufferViews": [], "buffers": []}
        self.bin = bytearray()
        self.used = set()

    def view(self, data, target=None):
        while len(self.bin) % 4:
            self.bin.append(0)
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if target:
            v["target"] = target
        self.bin += data
        self.doc["bufferViews"].append(v)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, values, kind, components):
        flat = [x for v in values for x in (v if components > 1 else [v])]
        if kind == "index":
            view = self.view(struct.pack("<%dI" % len(flat), *flat), 34963)
            acc = {"bufferView": view, "componentType": 5125, "count": len(flat), "type": "SCALAR"}
        else:
            view = self.view(struct.pack("<%df" % len(flat), *flat), 34962)
            acc = {"bufferView": view, "componentType": 5126, "count": len(values),
                   "type": {2: "VEC2", 3: "VEC3", 4: "VEC4"}[components]}
            if kind == "position":
                acc["min"] = [min(v[i] for v in values) for i in range(3)]
                acc["max"] = [max(v[i] for v in values) for i in range(3)]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def material(self, m):
        for ext in m.get("extensions", {}):
            self.used.add(ext)
        self.doc["materials"].append(m)
        return len(self.doc["materials"]) - 1

    def mesh(self, name, positions, triangles, material, normals=None, uvs=None, node=None):
        attrs = {"POSITION": self.accessor(positions, "position", 3)}
        if normals:
            attrs["NORMAL"] = self.accessor(normals, "normal", 3)
        if uvs:
            attrs["TEXCOORD_0"] = self.accessor(uvs, "uv", 2)
        prim = {"attributes": attrs, "indices": self.accessor([i for t in triangles for i in t], "index", 1),
                "material": material, "mode": 4}
        self.doc["meshes"].append({"name": name, "primitives": [prim]})
        n = dict(node or {})
        n.update({"name": name, "mesh": len(self.doc["meshes"]) - 1})
        self.node(n)

    def node(self, n):
        self.doc["nodes"].append(n)
        self.doc["scenes"][0]["nodes"].append(len(self.doc["nodes"]) - 1)

    def image(self, name, data, embed):
        if embed:
            img = {"bufferView": self.view(data), "mimeType": "image/png", "name": name}
        else:
            img = {"uri": name}
            self.files[name] = data
        self.doc.setdefault("images", []).append(img)
        self.doc.setdefault("samplers", [{"wrapS": 10497, "wrapT": 10497}])
        self.doc.setdefault("textures", []).append({"source": len(self.doc["images"]) - 1, "sampler": 0})
        return len(self.doc["textures"]) - 1

    def finish(self):
        if self.used:
            self.doc["extensionsUsed"] = sorted(self.used)
        while len(self.bin) % 4:
            self.bin.append(0)
        self.doc["buffers"] = [{"byteLength": len(self.bin)}]


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, (bytes, bytearray)) else data.encode())


def write_gltf(builder, directory, stem, scene_json):
    builder.doc["buffers"][0]["uri"] = stem + ".bin"
    write(os.path.join(directory, stem + ".gltf"), json.dumps(builder.doc, indent=1) + "\n")
    write(os.path.join(directory, stem + ".bin"), builder.bin)
    for name, data in builder.files.items():
        write(os.path.join(directory, name), data)
    write(os.path.join(directory, "scene.json"), json.dumps(scene_json, indent=2) + "\n")


def write_glb(builder, path):
    text = json.dumps(builder.doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    body = (struct.pack("<I4s", len(text), b"JSON") + text
            + struct.pack("<I4s", len(builder.bin), b"BIN\0") + bytes(builder.bin))
    write(path, struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)


# ---- The Cornell box, from the OBJ -------------------------------------------------------------

def cornell_box():
    src = os.path.join(ROOT, "cornell-box")
    kd, ke = {}, {}
    current = None
    for line in open(os.path.join(src, "cornell-box.mtl")):
        f = line.split()
        if not f or f[0].startswith("#"):
            continue
        if f[0] == "newmtl":
            current = f[1]
        elif f[0] == "Kd":
            kd[current] = [float(x) for x in f[1:4]]
        elif f[0] == "Ke":
            ke[current] = [float(x) for x in f[1:4]]
    b = Builder()
    b.files = {}
    materials = {}
    for name in kd:
        m = {"name": name, "pbrMetallicRoughness": {"baseColorFactor": kd[name] + [1.0], "metallicFactor": 0.0,
                                                  "roughnessFactor": 1.0},
             "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}}
        if name in ke:
            strength = max(ke[name])
            m["emissiveFactor"] = [c / strength for c in ke[name]]
            m["extensions"]["KHR_materials_emissive_strength"] = {"emissiveStrength": strength}
        materials[name] = b.material(m)
    # One mesh per run of faces with one material, in file order (the light order follows the
    # triangle order), fan-triangulated as tinyobjloader does: (0, i, i+1).
    positions = [[float(x) for x in line.split()[1:4]]
                 for line in open(os.path.join(src, "cornell-box.obj")) if line.startswith("v ")]
    runs, current = [], None
    for line in open(os.path.join(src, "cornell-box.obj")):
        f = line.split()
        if f and f[0] == "usemtl":
            current = f[1]
        elif f and f[0] == "f":
            idx = [int(x.split("/")[0]) - 1 for x in f[1:]]
            tris = [(idx[0], idx[i], idx[i + 1]) for i in range(1, len(idx) - 1)]
            if runs and runs[-1][0] == current:
                runs[-1][1].extend(tris)
            else:
                runs.append((current, tris))
    for k, (name, tris) in enumerate(runs):
        used = sorted({i for t in tris for i in t})
        remap = {old: new for new, old in enumerate(used)}
        b.mesh("%s-%d" % (name, k), [positions[i] for i in used], [[remap[i] for i in t] for t in tris],
               materials[name])
    b.finish()
    scene = json.load(open(os.path.join(src, "scene.json")))
    scene["shapes"] = [{"type": "gltf", "file": "cornell-box.gltf"}]
    write_gltf(b, os.path.join(ROOT, "cornell-box-gltf"), "cornell-box", scene)


# ---- The textured room -----------------------------------------------------------------------

def quad(corners, uv_scale=(1, 1)):
    """Two triangles of the quad a-b-c-d (counter-clockwise seen from the front), uv (0,0) at a."""
    a, b, c, d = corners
    us, vs = uv_scale
    return [a, b, c, d], [[0, 1, 2], [0, 2, 3]], [[0, vs], [us, vs], [us, 0], [0, 0]]


def box(lo, hi):
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    faces = [  # each face counter-clockwise seen from outside
        [(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)],
        [(x1, y0, z0), (x0, y0, z0), (x0, y1, z0), (x1, y1, z0)],
        [(x1, y0, z1), (x1, y0, z0), (x1, y1, z0), (x1, y1, z1)],
        [(x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0)],
        [(x0, y1, z1), (x1, y1, z1), (x1, y1, z0), (x0, y1, z0)],
        [(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)]]
    positions, triangles, uvs = [], [], []
    for f in faces:
        p, t, uv = quad(f)
        triangles += [[i + len(positions) for i in tri] for tri in t]
        positions += p
        uvs += uv
    return positions, triangles, uvs


def sphere(center, radius, rings=24, segments=48):
    positions, normals, uvs, triangles = [], [], [], []
    for i in range(rings + 1):
        theta = math.pi * i / rings
        for j in range(segments + 1):
            phi = 2 * math.pi * j / segments
            n = [math.sin(theta) * math.cos(phi), math.cos(theta), -math.sin(theta) * math.sin(phi)]
            normals.append(n)
            positions.append([center[k] + radius * n[k] for k in range(3)])
            uvs.append([j / segments, i / rings])
    for i in range(rings):
        for j in range(segments):
            a, b = i * (segments + 1) + j, (i + 1) * (segments + 1) + j
            if i > 0:
                triangles.append([a, b, a + 1])
            if i < rings - 1:
                triangles.append([a + 1, b, b + 1])
    return positions, triangles, normals, uvs


def checker(x, y, n=64, tiles=8):
    on = ((x * tiles // n) + (y * tiles // n)) % 2
    return (230, 225, 210, 255) if on else (40, 45, 60, 255)


def tile_roughness(x, y, n=64, tiles=8):
    on = ((x * tiles // n) + (y * tiles // n)) % 2
    return (0, 90 if on else 220, 0, 255)  # G = roughness, B = metallic (0)


def bricks_normal(x, y, n=128):
    """A tangent-space normal map of bricks: mortar grooves tilt the normal (glTF: +y up)."""
    row = y // 16
    bx = (x + (8 if row % 2 else 0)) % 32
    by = y % 16
    dx = -0.6 if bx < 2 else 0.6 if bx > 29 else 0.0
    dy = 0.6 if by < 2 else -0.6 if by > 13 else 0.0
    length = math.sqrt(dx * dx + dy * dy + 1)
    return tuple(int(round((c / length * 0.5 + 0.5) * 255)) for c in (dx, dy, 1.0)) + (255,)


def panel_emission(x, y, n=32):
    stripe = (x // 4) % 2
    return (255, 240, 200, 255) if stripe else (255, 170, 90, 255)


def screen_alpha(x, y, n=64):
    hole = ((x % 16) - 8) ** 2 + ((y % 16) - 8) ** 2 < 25
    return (200, 200, 210, 0 if hole else 255)


def textured_objects(b, embed):
    """The objects both variants share: metal sphere, plastic box, glass sphere, masked screen."""
    gold = b.material({"name": "gold", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.78, 0.34, 1.0],
                                                                 "metallicFactor": 1.0, "roughnessFactor": 0.3}})
    plastic = b.material({"name": "blue plastic", "pbrMetallicRoughness": {
        "baseColorFactor": [0.15, 0.3, 0.8, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5}})
    glass = b.material({"name": "glass", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1],
                                                                  "metallicFactor": 0.0, "roughnessFactor": 0.0},
                        "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                                       "KHR_materials_ior": {"ior": 1.5}}})
    screen_tex = b.image("screen.png", png(64, 64, screen_alpha), embed)
    screen = b.material({"name": "perforated screen", "alphaMode": "MASK", "alphaCutoff": 0.5,
                         "pbrMetallicRoughness": {"baseColorTexture": {"index": screen_tex},
                                                  "metallicFactor": 0.0, "roughnessFactor": 0.8}})
    p, t, n, uv = sphere((-0.55, 0.45, -0.2), 0.45)
    b.mesh("gold sphere", p, t, gold, n, uv)
    p, t, uv = box((0.2, 0.0, -0.6), (0.9, 0.7, 0.1))
    b.mesh("plastic box", p, t, plastic, None, uv, {"rotation": [0, math.sin(0.25), 0, math.cos(0.25)]})
    p, t, n, uv = sphere((0.45, 0.25, 0.65), 0.25)
    b.mesh("glass sphere", p, t, glass, n, uv)
    p, t, uv = quad([(-1.3, 0.0, 0.4), (-0.5, 0.0, 0.9), (-0.5, 1.0, 0.9), (-1.3, 1.0, 0.4)], (3, 3))
    b.mesh("screen", p, t, screen, None, uv)


def floor(b, embed, size, front=None):
    albedo = b.image("checker.png", png(64, 64, checker), embed)
    rough = b.image("checker-roughness.png", png(64, 64, tile_roughness), embed)
    m = b.material({"name": "checker floor", "pbrMetallicRoughness": {
        "baseColorTexture": {"index": albedo}, "metallicRoughnessTexture": {"index": rough},
        "metallicFactor": 1.0, "roughnessFactor": 1.0}})
    s, f = size, front or size  # f: how far the floor reaches towards the camera (+z)
    p, t, uv = quad([(-s, 0, f), (s, 0, f), (s, 0, -s), (-s, 0, -s)], (s, (s + f) / 2))
    b.mesh("floor", p, t, m, None, uv)


def camera(b, position, target, yfov_degrees, aspect=1.0):
    # Look-at as a quaternion: the camera looks down its −z with +y up.
    f = [target[i] - position[i] for i in range(3)]
    length = math.sqrt(sum(c * c for c in f))
    f = [c / length for c in f]
    z = [-c for c in f]
    up = [0, 1, 0]
    x = [up[1] * z[2] - up[2] * z[1], up[2] * z[0] - up[0] * z[2], up[0] * z[1] - up[1] * z[0]]
    lx = math.sqrt(sum(c * c for c in x))
    x = [c / lx for c in x]
    y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]]
    b.doc["cameras"] = [{"type": "perspective", "perspective": {
        "yfov": math.radians(yfov_degrees), "aspectRatio": aspect, "znear": 0.01}}]
    b.node({"name": "camera", "camera": 0, "matrix": x + [0] + y + [0] + z + [0] + list(position) + [1]})


def room(embed):
    b = Builder()
    b.files = {}
    floor(b, embed, 1.5, 4.0)
    wall = lambda name, color: b.material({"name": name, "pbrMetallicRoughness": {
        "baseColorFactor": color + [1.0], "metallicFactor": 0.0, "roughnessFactor": 0.9}})
    bricks = b.image("bricks-normal.png", png(128, 128, bricks_normal), embed)
    back = b.material({"name": "brick wall", "normalTexture": {"index": bricks, "scale": 1.0},
                       "pbrMetallicRoughness": {"baseColorFactor": [0.75, 0.6, 0.5, 1.0],
                                                "metallicFactor": 0.0, "roughnessFactor": 0.9}})
    h = 2.2
    p, t, uv = quad([(-1.5, 0, -1.5), (1.5, 0, -1.5), (1.5, h, -1.5), (-1.5, h, -1.5)], (3, 2))
    b.mesh("back wall", p, t, back, None, uv)
    p, t, uv = quad([(-1.5, 0, 1.5), (-1.5, 0, -1.5), (-1.5, h, -1.5), (-1.5, h, 1.5)])
    b.mesh("red wall", p, t, wall("red", [0.63, 0.065, 0.05]), None, uv)
    p, t, uv = quad([(1.5, 0, -1.5), (1.5, 0, 1.5), (1.5, h, 1.5), (1.5, h, -1.5)])
    b.mesh("green wall", p, t, wall("green", [0.14, 0.45, 0.091]), None, uv)
    p, t, uv = quad([(-1.5, h, -1.5), (1.5, h, -1.5), (1.5, h, 1.5), (-1.5, h, 1.5)])
    b.mesh("ceiling", p, t, wall("white", [0.73, 0.71, 0.68]), None, uv)
    panel_tex = b.image("panel-emission.png", png(32, 32, panel_emission), embed)
    panel = b.material({"name": "light panel", "emissiveFactor": [1.0, 1.0, 1.0],
                        "emissiveTexture": {"index": panel_tex},
                        "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 12.0}},
                        "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 0.0}})
    y = h - 0.001
    p, t, uv = quad([(-0.5, y, -0.5), (0.5, y, -0.5), (0.5, y, 0.5), (-0.5, y, 0.5)])  # faces down
    b.mesh("light panel", p, t, panel, None, uv)
    textured_objects(b, embed)
    camera(b, (0.0, 1.1, 4.2), (0.0, 0.8, 0.0), 45)
    b.finish()
    return b


def main():
    cornell_box()
    render = {"spp": 64, "max_depth": 16}
    film = {"width": 384, "height": 384}
    b = room(embed=False)
    write_gltf(b, os.path.join(ROOT, "textured-room"), "textured-room",
               {"film": film, "render": render, "shapes": [{"type": "gltf", "file": "textured-room.gltf"}]})
    b = room(embed=True)
    write_glb(b, os.path.join(ROOT, "textured-room-glb", "textured-room.glb"))
    write(os.path.join(ROOT, "textured-room-glb", "scene.json"), json.dumps(
        {"film": film, "render": render, "shapes": [{"type": "gltf", "file": "textured-room.glb"}]}, indent=2) + "\n")
    b = Builder()
    b.files = {}
    floor(b, True, 3.0)
    textured_objects(b, True)
    camera(b, (0.0, 1.1, 4.2), (0.0, 0.5, 0.0), 40)
    b.finish()
    write_glb(b, os.path.join(ROOT, "textured-sky", "objects.glb"))
    write(os.path.join(ROOT, "textured-sky", "scene.json"), json.dumps(
        {"film": film, "render": render, "shapes": [{"type": "gltf", "file": "objects.glb"}],
         "environment": {"file": "../sun-sky/sun-sky.hdr", "scale": 1.0, "rotation_degrees": 0}}, indent=2) + "\n")


if __name__ == "__main__":
    main()
