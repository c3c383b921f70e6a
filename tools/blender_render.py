"""Imports morphotex results into Blender, as a user opens them, and renders each.

Run by scripts/blender-check.sh:
    blender -b --factory-startup --python tools/blender_render.py -- OUT.png REPORT.json RESULT.obj [RESULT.glb ...]

Each file is imported into an empty scene with Blender's own importers (OBJ:
the 3.x operator, glTF: io_import_scene_gltf2), framed by a camera looking the
way the photo does (the global camera in morphotex's report.json), lit by a
sun, and rendered with Cycles on the
CPU (no GPU or display needed). The pictures are put side by side into OUT.png,
and a line per file says what was imported: objects, vertices, faces, whether
the faces shade smoothly and whether a material has an image texture.
"""
import math
import os
import sys

import numpy  # Debian's numpy lacks numpy.bool, which the glTF importer uses

if not hasattr(numpy, "bool"):
    numpy.bool = bool

import json

import bpy
from mathutils import Matrix, Vector


def clear():
    bpy.ops.wm.read_factory_settings(use_empty=True)


def import_file(path):
    if path.lower().endswith(".obj"):
        if hasattr(bpy.ops.wm, "obj_import"):
            bpy.ops.wm.obj_import(filepath=path)
        else:
            bpy.ops.import_scene.obj(filepath=path)
    elif path.lower().endswith((".glb", ".gltf")):
        bpy.ops.import_scene.gltf(filepath=path)
    else:
        raise SystemExit(f"{path}: not an OBJ or glTF file")
    return [o for o in bpy.context.scene.objects if o.type == "MESH"]


def describe(path, meshes):
    vertices = sum(len(o.data.vertices) for o in meshes)
    faces = sum(len(o.data.polygons) for o in meshes)
    smooth = all(p.use_smooth for o in meshes for p in o.data.polygons)
    textured = any(
        n.type == "TEX_IMAGE" and n.image is not None
        for o in meshes
        for slot in o.material_slots
        if slot.material and slot.material.use_nodes
        for n in slot.material.node_tree.nodes
    )
    print(f"{os.path.basename(path)}: {len(meshes)} mesh objects, {vertices} vertices, {faces} faces, "
          f"smooth shading {'yes' if smooth else 'no'}, image texture {'yes' if textured else 'no'}")
    return faces > 0 and textured


def to_blender(v):
    """Both importers turn the file's +Y up into Blender's +Z."""
    return Vector((v[0], -v[2], v[1]))


def photo_view(report_path):
    """The global camera's viewing direction and the photo's up, in Blender's axes."""
    with open(report_path) as f:
        m = json.load(f)["global_camera"]["M"]
    m0, m1 = Vector(m[0]), Vector(m[1])
    view = m0.cross(m1).normalized()  # from the eye into the scene, as morphotex's view_direction
    up = -m1.normalized()             # photo rows grow downwards
    return to_blender(view), to_blender(up)


def frame_and_render(meshes, out, size, view, up):
    scene = bpy.context.scene
    corners = [o.matrix_world @ Vector(c) for o in meshes for c in o.bound_box]
    lo = Vector((min(c.x for c in corners), min(c.y for c in corners), min(c.z for c in corners)))
    hi = Vector((max(c.x for c in corners), max(c.y for c in corners), max(c.z for c in corners)))
    centre, extent = (lo + hi) / 2, (hi - lo).length
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    scene.collection.objects.link(camera)
    # The camera looks down its -Z with +Y up: along the photo's view, the photo's up on top.
    z = -view
    y = (up - up.dot(z) * z).normalized()
    x = y.cross(z)
    camera.matrix_world = Matrix.Translation(centre + 1.5 * extent * z) @ Matrix((x, y, z)).transposed().to_4x4()
    camera.data.lens = 50
    scene.camera = camera
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy = 3.0
    sun.rotation_euler = (math.radians(50), 0, math.radians(30))
    scene.collection.objects.link(sun)
    world = bpy.data.worlds.new("world")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs[0].default_value = (0.8, 0.8, 0.82, 1)
    world.node_tree.nodes["Background"].inputs[1].default_value = 0.6
    scene.world = world
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 24
    scene.cycles.use_denoising = False  # Debian's build has no OpenImageDenoise
    scene.render.resolution_x, scene.render.resolution_y = size
    scene.render.filepath = out
    bpy.ops.render.render(write_still=True)


def main():
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(args) < 3:
        raise SystemExit("usage: blender -b --python blender_render.py -- OUT.png REPORT.json RESULT.obj [RESULT.glb ...]")
    out, (view, up), files = args[0], photo_view(args[1]), args[2:]
    pictures, ok = [], True
    for k, path in enumerate(files):
        clear()
        meshes = import_file(os.path.abspath(path))
        ok = describe(path, meshes) and ok
        picture = f"{os.path.splitext(out)[0]}_{k}.png"
        frame_and_render(meshes, picture, (480, 360), view, up)
        pictures.append(picture)
    # Side by side, with Blender's own image API.
    images = [bpy.data.images.load(p) for p in pictures]
    width, height = sum(i.size[0] for i in images), max(i.size[1] for i in images)
    sheet = bpy.data.images.new("sheet", width, height)
    pixels = numpy.zeros((height, width, 4), dtype=numpy.float32)
    x = 0
    for image in images:
        w, h = image.size
        pixels[:h, x:x + w] = numpy.array(image.pixels[:], dtype=numpy.float32).reshape(h, w, 4)
        x += w
    sheet.pixels = pixels.ravel()
    sheet.filepath_raw = out
    sheet.file_format = "PNG"
    sheet.save()
    for p in pictures:
        os.remove(p)
    print(f"wrote {out}")
    if not ok:
        raise SystemExit("an import came without faces or without its texture")


main()
