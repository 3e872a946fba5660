"""Reference render of the strata Cornell box with Blender Cycles (Blender 3.4.1).

Usage:
    blender -b --factory-startup --python tools/cycles/cornell_box.py -- \
        SCENE_DIR OUT.exr SPP SIZE

SCENE_DIR holds scene.json, the OBJ it names and that OBJ's MTL. The output is a
SIZE x SIZE linear float32 RGB OpenEXR rendered with SPP samples per pixel.

Everything here exists to reproduce strata's conventions exactly, so that the
only differences left between this image and strata's are Monte Carlo noise
(and real bugs):
  * geometry in the OBJ's own coordinates (no axis conversion), verified;
  * camera built from position / look_at / up / vertical fov, like strata;
  * Lambertian Kd, one-sided Ke emitters, black world;
  * box filter 1 px wide, 64 bounces, no clamping / denoising / adaptivity /
    glossy filtering / light threshold, linear EXR output.
"""

import json
import math
import os
import sys
import time

import bmesh
import bpy
from mathutils import Matrix, Vector


# --------------------------------------------------------------------------
# Arguments (everything after "--" on Blender's command line)
# --------------------------------------------------------------------------
argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if len(argv) != 4:
    sys.exit("usage: blender -b --factory-startup --python cornell_box.py -- "
             "SCENE_DIR OUT.exr SPP SIZE")
scene_dir = os.path.abspath(argv[0])
out_path = os.path.abspath(argv[1])
spp = int(argv[2])
size = int(argv[3])

with open(os.path.join(scene_dir, "scene.json")) as f:
    scene_desc = json.load(f)
obj_shapes = [s for s in scene_desc["shapes"] if s["type"] == "obj"]
assert len(obj_shapes) == 1, "script handles exactly one OBJ shape"
obj_path = os.path.join(scene_dir, obj_shapes[0]["file"])


# --------------------------------------------------------------------------
# Tiny OBJ / MTL readers: the ground truth the Blender import is checked
# against, and the source of the material values.
# --------------------------------------------------------------------------
def read_obj(path):
    """Return (mtllib name, {object name: [face as list of (x,y,z)]}, face material)."""
    verts, objects, mtllib = [], {}, None
    current = None
    with open(path) as f:
        for line in f:
            tok = line.split()
            if not tok or tok[0].startswith("#"):
                continue
            if tok[0] == "mtllib":
                mtllib = tok[1]
            elif tok[0] == "o":
                current = tok[1]
                objects.setdefault(current, {"faces": [], "mtl": None})
            elif tok[0] == "usemtl":
                objects[current]["mtl"] = tok[1]
            elif tok[0] == "v":
                verts.append(tuple(float(x) for x in tok[1:4]))
            elif tok[0] == "f":
                idx = [int(t.split("/")[0]) for t in tok[1:]]
                idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
                objects[current]["faces"].append([verts[i] for i in idx])
    return mtllib, objects


def read_mtl(path):
    mats, cur = {}, None
    with open(path) as f:
        for line in f:
            tok = line.split()
            if not tok or tok[0].startswith("#"):
                continue
            if tok[0] == "newmtl":
                cur = tok[1]
                mats[cur] = {"Kd": (0.0, 0.0, 0.0), "Ke": (0.0, 0.0, 0.0)}
            elif tok[0] in ("Kd", "Ke"):
                mats[cur][tok[0]] = tuple(float(x) for x in tok[1:4])
    return mats


mtllib, file_objects = read_obj(obj_path)
file_mats = read_mtl(os.path.join(os.path.dirname(obj_path), mtllib))


# --------------------------------------------------------------------------
# Empty scene
# --------------------------------------------------------------------------
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene


# --------------------------------------------------------------------------
# Geometry
# --------------------------------------------------------------------------
# Blender's default OBJ import (forward -Z, up Y) rotates Y-up files into
# Blender's Z-up world. strata uses the file's coordinates verbatim, so we ask
# for forward=+Y, up=+Z, which is Blender's own frame => identity transform.
# global_scale 1 and clamp_size 0 keep millimetres as they are.
bpy.ops.wm.obj_import(filepath=obj_path, forward_axis="Y", up_axis="Z",
                      global_scale=1.0, clamp_size=0.0, validate_meshes=False)
imported = [o for o in scene.objects if o.type == "MESH"]


def same_cycle(a, b, tol=1e-4):
    """True if vertex loops a and b are equal up to a cyclic shift (same winding)."""
    if len(a) != len(b):
        return False
    n = len(a)
    for s in range(n):
        if all((Vector(a[(i + s) % n]) - Vector(b[i])).length < tol for i in range(n)):
            return True
    return False


# Verify every face: world-space positions AND loop order (= winding, which
# decides which side of an emitter emits) must match the file.
n_checked = 0
for ob in imported:
    mw = ob.matrix_world
    me = ob.data
    mat_names = [m.name for m in me.materials]
    blender_faces = []
    for poly in me.polygons:
        loop = [tuple(mw @ me.vertices[v].co) for v in poly.vertices]
        blender_faces.append((loop, mat_names[poly.material_index]))
    for loop, mname in blender_faces:
        ok = any(same_cycle(loop, ff) and mname.split(".")[0] == fo["mtl"]
                 for fo in file_objects.values() for ff in fo["faces"])
        if not ok:
            sys.exit("OBJ import changed geometry/winding: %r (%s)" % (loop, mname))
        n_checked += 1
n_file_faces = sum(len(o["faces"]) for o in file_objects.values())
if n_checked != n_file_faces:
    sys.exit("face count mismatch: blender %d, file %d" % (n_checked, n_file_faces))
print("[cornell_box] import verified: %d faces, coordinates and winding identical "
      "to the OBJ (e.g. first vertex %s)" % (n_checked, imported[0].matrix_world @
                                             imported[0].data.vertices[0].co))

# Some quads in the measured box are not planar (e.g. the red wall is ~3 mm
# off). Cycles only renders triangles, so the diagonal matters slightly.
# Triangulate explicitly as a fan from the first vertex, (0,1,2),(0,2,3), which
# keeps the winding and is the usual renderer convention (quad_method FIXED =
# "split on first and third vertices"), instead of Blender's own heuristic.
for ob in imported:
    bm = bmesh.new()
    bm.from_mesh(ob.data)
    bmesh.ops.triangulate(bm, faces=bm.faces[:], quad_method="FIXED",
                          ngon_method="BEAUTY")
    bm.to_mesh(ob.data)
    bm.free()
    # OBJ has no normals: flat shading = geometric normals, like strata.
    for p in ob.data.polygons:
        p.use_smooth = False


# --------------------------------------------------------------------------
# Emitters: re-mesh as a fine grid of ~1 mm triangles (same plane, outline,
# winding and area). WHY: Blender 3.4's Cycles samples a mesh-light triangle
# by solid angle (Arvo) whenever
#     longest_edge^2 > (dot(N, V0 - P) / dot(N, N))^2 ,  N = cross(e0, e1)
# (kernel/light/triangle.h; note the "distance" is divided by |N|^2, i.e. it
# is distance / (2 * area)), and computes that solid angle, used as 1/pdf,
# with fast_acosf (abs. error up to ~4.5e-5 rad per angle). For the Cornell
# light's two big triangles that is always the spherical branch, and the
# error is systematic: direct light on the back wall below the light came
# out 1.1-1.2 % too dark (block (112,64): Cycles 0.16940 vs the analytic
# polygon-irradiance value 0.17131 and strata 0.17151), the floor ~0.15 %
# too bright. Smaller triangles make it worse in the spherical branch (a
# 21x21 subdivision lost 60 % on the back wall), but with cells of
# a x b <= 1 mm the test selects *area* sampling (exact pdf t^2/(cos A))
# for every point more than a*b*sqrt(a^2+b^2) <= 1.4 mm off the light's
# plane; only a negligible strip right at the light's height (where the
# light is seen edge-on and contributes ~0) still takes the spherical path.
# With the grid, Cycles' direct light on that block is 0.17116, matching the
# analytic value within noise. Newer Cycles (3.5+) computes the solid angle
# with a stable atan2 formula instead.
# KNOWN RESIDUAL: points within ~1.4 mm of the light's plane (the top strip
# of the walls, just under the ceiling) still take the spherical branch, now
# with tiny triangles, and come out far too bright; via interreflection this
# makes the band of image rows ~32-63 (ceiling + top of walls) 1-2.6 % too
# bright vs strata. 0.25 mm cells remove that strip but darken the back wall
# again (~0.5-1 %, probably shadow rays grazing coplanar neighbour triangles)
# and are 4x slower. Trust this image below row ~64 (256 px) only; a proper
# fix needs a different light representation (e.g. an area lamp) or a newer
# Cycles.
# --------------------------------------------------------------------------
EMITTER_CELL_MM = 1.0
for ob in imported:
    name = ob.name.split(".")[0]
    mats = [m.name.split(".")[0] for m in ob.data.materials]
    if not any(c > 0.0 for m in mats for c in file_mats[m]["Ke"]):
        continue
    assert len(mats) == 1, "emitter object with several materials: %s" % name
    mw = ob.matrix_world
    inv = mw.inverted()
    bm = bmesh.new()
    n_tris = 0
    normals = []
    for face in file_objects[name]["faces"]:
        assert len(face) == 4, "emitter grid handles quads only"
        q = [Vector(v) for v in face]
        nrm = (q[1] - q[0]).cross(q[2] - q[0]).normalized()
        assert all(abs(nrm.dot(v - q[0])) < 1e-4 for v in q), "non-planar emitter quad"
        normals.append(nrm)
        # parameters: s along q0->q1 (and q3->q2), u along q0->q3 (and q1->q2)
        ns = max(1, math.ceil(max((q[1] - q[0]).length, (q[2] - q[3]).length) / EMITTER_CELL_MM))
        nu = max(1, math.ceil(max((q[3] - q[0]).length, (q[2] - q[1]).length) / EMITTER_CELL_MM))
        grid = [[bm.verts.new(inv @ ((q[0] * (1 - s) + q[1] * s) * (1 - u) +
                                     (q[3] * (1 - s) + q[2] * s) * u))
                 for s in [j / ns for j in range(ns + 1)]]
                for u in [i / nu for i in range(nu + 1)]]
        for i in range(nu):
            for j in range(ns):
                a, b, c, d = grid[i][j], grid[i][j + 1], grid[i + 1][j + 1], grid[i + 1][j]
                # same winding as q0 q1 q2 q3 -> same emitting side
                bm.faces.new((a, b, c))
                bm.faces.new((a, c, d))
                n_tris += 2
    bm.to_mesh(ob.data)
    bm.free()
    for p in ob.data.polygons:
        p.material_index = 0
        p.use_smooth = False
        assert any((mw.to_3x3() @ p.normal).normalized().dot(n) > 0.999 for n in normals)
    print("[cornell_box] emitter %s re-meshed as %d triangles (cells <= %g mm), area %.3f"
          % (name, n_tris, EMITTER_CELL_MM, sum(p.area for p in ob.data.polygons)))


# --------------------------------------------------------------------------
# Materials
# --------------------------------------------------------------------------
def build_material(mat, kd, ke):
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    out.target = "CYCLES"
    # Kd -> Lambertian albedo. Roughness 0 makes Diffuse BSDF pure Lambert
    # (non-zero would switch to Oren-Nayar). Two-sided: Cycles shades both
    # sides of a surface by default.
    diff = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diff.inputs["Color"].default_value = (*kd, 1.0)
    diff.inputs["Roughness"].default_value = 0.0
    surface = diff.outputs["BSDF"]
    if any(c > 0.0 for c in ke):
        # Ke -> emitted radiance. For mesh emission Cycles' radiance is
        # colour * strength (no pi / watt conversion), so strength 1 and
        # colour = Ke gives L_e = Ke exactly.
        emit = nt.nodes.new("ShaderNodeEmission")
        emit.inputs["Color"].default_value = (*ke, 1.0)
        # One-sided emitter: strength = 1 - Backfacing, i.e. emit only on
        # the side the counter-clockwise winding faces (Blender's normal
        # follows the same right-hand rule as strata).
        geo = nt.nodes.new("ShaderNodeNewGeometry")
        inv = nt.nodes.new("ShaderNodeMath")
        inv.operation = "SUBTRACT"
        inv.inputs[0].default_value = 1.0
        nt.links.new(geo.outputs["Backfacing"], inv.inputs[1])
        nt.links.new(inv.outputs["Value"], emit.inputs["Strength"])
        # The light also reflects (Kd 0.78): BSDF + emission.
        add = nt.nodes.new("ShaderNodeAddShader")
        nt.links.new(diff.outputs["BSDF"], add.inputs[0])
        nt.links.new(emit.outputs["Emission"], add.inputs[1])
        surface = add.outputs["Shader"]
        # Keep MIS / light sampling of the emissive mesh on (default).
        mat.cycles.sample_as_light = True
    nt.links.new(surface, out.inputs["Surface"])


for ob in imported:
    for i, mat in enumerate(ob.data.materials):
        name = mat.name.split(".")[0]
        m = file_mats[name]
        build_material(mat, m["Kd"], m["Ke"])
        print("[cornell_box] material %s: Kd %s Ke %s" % (name, m["Kd"], m["Ke"]))


# --------------------------------------------------------------------------
# Camera
# --------------------------------------------------------------------------
cam_desc = scene_desc["camera"]
assert cam_desc["type"] == "perspective"
pos = Vector(cam_desc["position"])
forward = (Vector(cam_desc["look_at"]) - pos).normalized()
right = forward.cross(Vector(cam_desc["up"])).normalized()   # strata: cross(forward, up)
true_up = right.cross(forward)                               # orthonormal up
# A Blender camera looks down its local -Z with local +Y up and +X to the
# image's right, so the columns of its rotation are (right, up, -forward).
# Image row 0 is the top in both Blender output and strata.
rot = Matrix((right, true_up, -forward)).transposed()        # vectors as columns
assert abs(rot.determinant() - 1.0) < 1e-6
cam_data = bpy.data.cameras.new("camera")
cam_data.type = "PERSP"
cam_data.sensor_fit = "VERTICAL"          # fov_y is the VERTICAL angle
cam_data.angle_y = math.radians(cam_desc["fov_y"])
cam_data.shift_x = cam_data.shift_y = 0.0
# Scene is in millimetres and the far wall is ~1.4 m = 1400 units away; the
# default clip_end of 100 units would cut everything off.
cam_data.clip_start = 1e-3
cam_data.clip_end = 1e6
cam = bpy.data.objects.new("camera", cam_data)
cam.matrix_world = Matrix.Translation(pos) @ rot.to_4x4()
scene.collection.objects.link(cam)
scene.camera = cam
print("[cornell_box] camera pos %s right %s up %s forward %s fov_y %.4f"
      % (tuple(pos), tuple(right), tuple(true_up), tuple(forward), cam_desc["fov_y"]))


# --------------------------------------------------------------------------
# World: black, contributes nothing
# --------------------------------------------------------------------------
world = bpy.data.worlds.new("world")
world.use_nodes = True
bg = world.node_tree.nodes["Background"]
bg.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
bg.inputs["Strength"].default_value = 0.0
scene.world = world


# --------------------------------------------------------------------------
# Render settings
# --------------------------------------------------------------------------
r = scene.render
r.engine = "CYCLES"
r.resolution_x = r.resolution_y = size
r.resolution_percentage = 100
r.pixel_aspect_x = r.pixel_aspect_y = 1.0
r.film_transparent = False
r.use_compositing = False       # write the raw render result
r.use_sequencer = False
r.use_border = False
r.use_motion_blur = False

c = scene.cycles
c.device = "CPU"
c.samples = spp
c.use_adaptive_sampling = False     # exactly SPP samples in every pixel
c.time_limit = 0.0
c.use_denoising = False             # no denoiser (final and viewport)
c.use_preview_denoising = False
# Box filter 1 px wide: each sample position is uniform over its own pixel,
# as in strata (Cycles default is Blackman-Harris 1.5 px).
c.pixel_filter_type = "BOX"
c.filter_width = 1.0
# 64 bounces of every kind (strata max_depth 64); Russian roulette in Cycles
# is unbiased so it does not change the expectation.
c.max_bounces = 64
c.diffuse_bounces = 64
c.glossy_bounces = 64
c.transmission_bounces = 64
c.volume_bounces = 64
c.transparent_max_bounces = 64
c.min_light_bounces = 0
c.min_transparent_bounces = 0
# No biasing tricks: no firefly clamping, no glossy blurring, caustics on,
# no light-contribution threshold.
c.sample_clamp_direct = 0.0
c.sample_clamp_indirect = 0.0
c.blur_glossy = 0.0
c.caustics_reflective = True
c.caustics_refractive = True
c.light_sampling_threshold = 0.0
c.film_exposure = 1.0
c.seed = 0
c.use_animated_seed = False
c.sampling_pattern = "PROGRESSIVE_MULTI_JITTER"
c.auto_scrambling_distance = False
c.scrambling_distance = 1.0         # 1.0 = no scrambling-distance shortcut
c.use_layer_samples = "IGNORE"
for vl in scene.view_layers:
    vl.cycles.denoising_store_passes = False
    vl.use_pass_combined = True

# Colour management: Standard / None / exposure 0 / gamma 1. EXR output is
# scene-linear anyway, but this keeps any display conversion neutral.
scene.display_settings.display_device = "sRGB"
scene.view_settings.view_transform = "Standard"
scene.view_settings.look = "None"
scene.view_settings.exposure = 0.0
scene.view_settings.gamma = 1.0
scene.view_settings.use_curve_mapping = False
scene.sequencer_colorspace_settings.name = "Linear"

# Output: linear float32 RGB OpenEXR.
im = r.image_settings
im.file_format = "OPEN_EXR"
im.color_depth = "32"
im.color_mode = "RGB"
im.exr_codec = "ZIP"
im.use_preview = False
r.use_file_extension = False
r.filepath = out_path
os.makedirs(os.path.dirname(out_path), exist_ok=True)

t0 = time.time()
bpy.ops.render.render(write_still=True)
print("[cornell_box] rendered %dx%d at %d spp in %.3f s -> %s"
      % (size, size, spp, time.time() - t0, out_path))
