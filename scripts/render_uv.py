# Renders `hqd param` output for the docs: the OBJ with its UVs under a checker texture, the
# zeros (cone points) of the report as small spheres (red: simple, orange: double or higher,
# green: poles the diffusion left, made cone points of angle pi).
#   blender -b --factory-startup --python-exit-code 1 -P scripts/render_uv.py -- \
#       OUT.obj REPORT.json IMAGE.png [--view=AXIS] [--up AXIS] [--checker N]   (AXIS: X, -X, Y, ...)
# The camera looks along --view (default -Z: from +Z), with --up (default Y) up the image.
import argparse
import importlib.util
import json
import math
import os
import sys

import bpy
from mathutils import Vector

# The add-on's headless script, for its preview world.
_spec = importlib.util.spec_from_file_location(
    "hqd_headless", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "addon", "headless.py"))
headless = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(headless)

AXES = {"X": Vector((1, 0, 0)), "Y": Vector((0, 1, 0)), "Z": Vector((0, 0, 1))}


def axis(name):
    return -AXES[name[1:]] if name.startswith("-") else AXES[name]


def main(argv):
    p = argparse.ArgumentParser(prog="render_uv.py")
    p.add_argument("obj")
    p.add_argument("report")
    p.add_argument("image")
    p.add_argument("--view", default="-Z")
    p.add_argument("--up", default="Y")
    p.add_argument("--checker", type=float, default=24.0)
    p.add_argument("--width", type=int, default=800)
    p.add_argument("--height", type=int, default=600)
    p.add_argument("--samples", type=int, default=32)
    a = p.parse_args(argv)

    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.wm.obj_import(filepath=a.obj, forward_axis='Y', up_axis='Z')
    obj = bpy.context.selected_objects[0]
    me = obj.data
    for poly in me.polygons:
        poly.use_smooth = True

    mat = bpy.data.materials.new("checker")
    if bpy.app.version < (5, 0, 0) or mat.node_tree is None:
        mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    uv = nodes.new("ShaderNodeUVMap")
    uv.uv_map = me.uv_layers[0].name
    checker = nodes.new("ShaderNodeTexChecker")
    checker.inputs["Scale"].default_value = a.checker
    checker.inputs["Color1"].default_value = (0.9, 0.9, 0.9, 1.0)
    checker.inputs["Color2"].default_value = (0.08, 0.25, 0.6, 1.0)
    bsdf = nodes.new("ShaderNodeBsdfDiffuse")
    out = nodes.new("ShaderNodeOutputMaterial")
    links.new(uv.outputs["UV"], checker.inputs["Vector"])
    links.new(checker.outputs["Color"], bsdf.inputs["Color"])
    links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    me.materials.append(mat)

    pts = [Vector(v.co) for v in me.vertices]
    lo = Vector((min(q[i] for q in pts) for i in range(3)))
    hi = Vector((max(q[i] for q in pts) for i in range(3)))
    center, radius = (lo + hi) / 2, (hi - lo).length / 2

    report = json.load(open(a.report))
    zeros = report["uv"]["output_zeros"]
    def kind_of(index):
        return "simple" if index == -1 else "higher" if index < -1 else "pole" if index > 0 else None

    for kind, color in (("simple", (0.85, 0.05, 0.05, 1.0)), ("higher", (1.0, 0.55, 0.0, 1.0)),
                        ("pole", (0.1, 0.75, 0.15, 1.0))):
        zm = bpy.data.materials.new("zero " + kind)
        zm.diffuse_color = color
        if bpy.app.version < (5, 0, 0) or zm.node_tree is None:
            zm.use_nodes = True
        # A new material's tree may be empty (Blender 5.0), and Cycles then ignores diffuse_color:
        # make sure a BSDF feeds the output.
        nodes, links = zm.node_tree.nodes, zm.node_tree.links
        zb = nodes.get("Principled BSDF") or nodes.new("ShaderNodeBsdfPrincipled")
        out = next((n for n in nodes if n.bl_idname == "ShaderNodeOutputMaterial"), None) \
            or nodes.new("ShaderNodeOutputMaterial")
        if not out.inputs["Surface"].is_linked:
            links.new(zb.outputs["BSDF"], out.inputs["Surface"])
        zb.inputs["Base Color"].default_value = color
        for z in zeros:
            if kind_of(z["index"]) != kind:
                continue
            co = me.vertices[z["output_vertex"]].co
            bpy.ops.mesh.primitive_uv_sphere_add(radius=0.012 * radius * (1.0 if kind == "simple" else 1.5),
                                                 location=co, segments=16, ring_count=8)
            bpy.context.object.data.materials.append(zm)

    scene = bpy.context.scene
    view, up = axis(a.view), axis(a.up)
    cam_data = bpy.data.cameras.new("cam")
    cam_data.lens = 50
    cam = bpy.data.objects.new("cam", cam_data)
    scene.collection.objects.link(cam)
    scene.camera = cam
    dist = radius / math.tan(cam_data.angle / 2) * 1.05
    cam.location = center - view * dist
    cam.rotation_euler = view.to_track_quat('-Z', 'Y').to_euler()
    # Roll so that `up` points up the image.
    cam.rotation_mode = 'QUATERNION'
    from mathutils import Matrix
    right = view.cross(up).normalized()
    true_up = right.cross(view).normalized()
    cam.rotation_quaternion = Matrix((right, true_up, -view)).transposed().to_quaternion()
    cam_data.clip_start, cam_data.clip_end = dist * 1e-3, dist + 4 * radius

    sun_data = bpy.data.lights.new("sun", 'SUN')
    sun_data.energy = 3.0
    sun = bpy.data.objects.new("sun", sun_data)
    scene.collection.objects.link(sun)
    sun.rotation_euler = (-view + 0.6 * up + 0.4 * view.cross(up)).to_track_quat('Z', 'Y').to_euler()
    scene.world = headless.preview_world()

    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = a.samples
    scene.cycles.use_denoising = False   # Debian's build has no OpenImageDenoise
    scene.render.resolution_x, scene.render.resolution_y = a.width, a.height
    scene.render.resolution_percentage = 100
    scene.render.filepath = a.image
    bpy.ops.render.render(write_still=True)
    print("rendered %s: %d zeros" % (a.image, len(zeros)))


main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])
