# Builds a mesh cache in Blender from an OBJ sequence and writes it with Blender's own glTF
# exporter at its defaults: the file a Blender user gets (issue #16's NORMAL-target case).
#
#   blender -b --factory-startup --python tools/blender/export_mesh_cache.py -- FRAMES_DIR OUT.glb [--fps 30]
#
# Frame 1 (natural sort) is the mesh; every later frame becomes one shape key keyed one-hot over
# time: key i is 1.0 on scene frame i and 0.0 on frames i - 1 and i + 1, so scene frame k shows
# OBJ frame k + 1 and the exporter's sample at time k / fps is that frame. Smooth shading, so the
# exporter writes per-vertex NORMAL and NORMAL morph targets (its default export_morph_normal).
#
# The mesh is built from the OBJ's own v/f lines (not Blender's OBJ importer, which may split or
# reorder vertices), so every shape key has the same vertex order as the files. Coordinates are
# mapped OBJ (x, y, z) -> Blender (x, -z, y), the inverse of the exporter's default +Y-up
# conversion, so the glTF's positions are the OBJ's (up to float32) and can be measured against
# the frames directly.
import os
import re
import sys

import bpy


def natural_key(name):
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", name)]


def read_obj(path, with_faces):
    verts, faces = [], []
    with open(path, "r", encoding="latin-1") as f:
        for line in f:
            if line.startswith("v "):
                p = line.split()
                verts.append((float(p[1]), float(p[2]), float(p[3])))
            elif with_faces and line.startswith("f "):
                # "f a/b/c ...": only the position index; negative indices count from the end.
                idx = []
                for tok in line.split()[1:]:
                    i = int(tok.split("/")[0])
                    idx.append(i - 1 if i > 0 else len(verts) + i)
                faces.append(idx)
    return verts, faces


def to_blender(verts):
    out = []
    for x, y, z in verts:
        out.extend((x, -z, y))
    return out


def main():
    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
    fps = 30
    if "--fps" in argv:
        i = argv.index("--fps")
        fps = int(argv[i + 1])
        del argv[i : i + 2]
    if len(argv) != 2:
        sys.exit("usage: blender -b --python export_mesh_cache.py -- FRAMES_DIR OUT.glb [--fps 30]")
    frames_dir, out_path = argv
    files = sorted((f for f in os.listdir(frames_dir) if f.lower().endswith(".obj")), key=natural_key)
    if not files:
        sys.exit(f"{frames_dir}: no .obj frames")

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = fps
    scene.render.fps_base = 1.0
    scene.frame_start = 0
    scene.frame_end = len(files) - 1

    verts, faces = read_obj(os.path.join(frames_dir, files[0]), True)
    name = os.path.basename(os.path.normpath(frames_dir))
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(x, -z, y) for x, y, z in verts], [], faces)
    mesh.update()
    mesh.polygons.foreach_set("use_smooth", [True] * len(mesh.polygons))
    obj = bpy.data.objects.new(name, mesh)
    scene.collection.objects.link(obj)

    obj.shape_key_add(name="Basis", from_mix=False)
    for k, f in enumerate(files[1:], start=1):
        v, _ = read_obj(os.path.join(frames_dir, f), False)
        if len(v) != len(verts):
            sys.exit(f"{f}: {len(v)} vertices, frame 1 has {len(verts)}")
        key = obj.shape_key_add(name=f"frame{k + 1}", from_mix=False)
        key.data.foreach_set("co", to_blender(v))
        for frame, value in ((k - 1, 0.0), (k, 1.0), (k + 1, 0.0)):
            if frame <= scene.frame_end:
                key.value = value
                key.keyframe_insert("value", frame=frame)
        key.value = 0.0
    action = mesh.shape_keys.animation_data.action
    for fc in action.fcurves:
        for p in fc.keyframe_points:
            p.interpolation = "LINEAR"

    bpy.ops.export_scene.gltf(filepath=os.path.abspath(out_path), export_format="GLB")
    print(f"export_mesh_cache: {len(files)} frames, {len(verts)} vertices, {len(faces)} faces -> {out_path}")


main()
