"""HQD UV from the command line: the same as the Parameterize button, without the UI.

    blender -b FILE.blend --python addon/headless.py -- --object NAME [options]
    blender -b --python addon/headless.py -- --mesh IN.obj [options]

Options (after `--`):
    --object NAME          the mesh object (default: the only / the active mesh object)
    --mesh IN              import IN (.obj, .off, .ply, .stl) into an emptied scene instead
    --loops SOURCE         selected (default for a .blend: the saved edge selection; nothing
                           selected means automatic), seams (edges marked as seams), auto
                           (default with --mesh)
    --auto-mode MODE       handles (default), tunnels or pants
    --weights W1,W2,...    weights of the selected / seam loops, in the order of the loop list
    --uv-name NAME         UV map to write (default HQD); --overwrite replaces an existing one
    --mark-seams           replace the seams by the layout's cut
    --diffusion M, --tolerance T, --max-moves N   solver options (as the panel's)
    --out OUT.blend|OUT.obj   save the result (the OBJ has the HQD UVs as vt)
    --render PREVIEW.png   checker preview rendered with Cycles on the CPU
    --width W --height H --samples S   render size (default 480 x 360, 16 samples)
    --progress-every S     seconds between progress lines on stderr (default 5, the first after
                           S, so a short run prints none; 0: at every update; -1: none)
    --summary OUT.json     the run's summary as JSON; a failed run writes one too, {"ok": false,
                           "message", "kind" (input, solver, cancelled, internal), "exit_status"}
    --hqd-path DIR         directory holding the hqd package (if it is not bundled)

Prints one summary line.  Exit status: 0 on success; 2 on bad input or a cancelled run (an
error line on stderr); 1 when the solver reached no result (e.g. poles left by a run that did
not converge) or on an internal error.  It registers the add-on from this file's folder unless an
installed HQD UV add-on is already enabled.
"""

import argparse
import importlib.util
import json
import math
import os
import sys

import bpy

EXIT_OK, EXIT_INTERNAL, EXIT_INPUT = 0, 1, 2


class Failure(Exception):
    def __init__(self, message, code=EXIT_INPUT, kind=None):
        super().__init__(message)
        self.code = code
        # as the add-on's LAST_RUN: input, solver, cancelled or internal
        self.kind = kind or ("input" if code == EXIT_INPUT else "internal")


class _Parser(argparse.ArgumentParser):
    """A usage error is a Failure like any other bad input: one "error: ..." line, exit 2, and
    the same message in a --summary."""

    def error(self, message):
        self.print_usage(sys.stderr)
        raise Failure(message)


def parse_args(argv):
    argv = argv[argv.index("--") + 1:] if "--" in argv else []
    p = _Parser(prog="blender -b [FILE.blend] --python headless.py --", description=__doc__,
                formatter_class=argparse.RawDescriptionHelpFormatter, allow_abbrev=False)
    p.add_argument("--object")
    p.add_argument("--mesh")
    p.add_argument("--loops", choices=("selected", "seams", "auto"))
    p.add_argument("--auto-mode", choices=("handles", "tunnels", "pants"), default="handles")
    p.add_argument("--weights")
    p.add_argument("--uv-name", default="HQD")
    p.add_argument("--overwrite", action="store_true")
    p.add_argument("--mark-seams", action="store_true")
    p.add_argument("--diffusion", choices=("three-step", "gtp"), default="three-step")
    p.add_argument("--tolerance", type=float, default=1e-7)
    p.add_argument("--max-moves", type=int, default=0)
    p.add_argument("--out")
    p.add_argument("--render")
    p.add_argument("--width", type=int, default=480)
    p.add_argument("--height", type=int, default=360)
    p.add_argument("--samples", type=int, default=16)
    p.add_argument("--summary")
    p.add_argument("--progress-every", type=float, default=5.0)
    p.add_argument("--hqd-path")
    args = p.parse_args(argv)
    if args.out and os.path.splitext(args.out)[1].lower() not in (".blend", ".obj"):
        raise Failure("--out must end in .blend or .obj: %s" % args.out)
    check_numbers(args)
    check_outputs(args, argv)
    return args


def check_numbers(args):
    """The options the operator would clamp without a word are refused instead (the panel's
    fields have the same bounds)."""
    if not (math.isfinite(args.tolerance) and 1e-12 <= args.tolerance <= 1e-2):
        raise Failure("--tolerance must be a number from 1e-12 to 1e-2, got %r" % args.tolerance)
    if args.max_moves < 0:
        raise Failure("--max-moves must be 0 (the default cap) or more, got %d" % args.max_moves)
    for name in ("width", "height"):
        if not 4 <= getattr(args, name) <= 65536:
            raise Failure("--%s must be from 4 to 65536 pixels, got %d" % (name, getattr(args, name)))
    if args.samples < 1:
        raise Failure("--samples must be 1 or more, got %d" % args.samples)
    if not math.isfinite(args.progress_every):
        raise Failure("--progress-every must be a number of seconds, got %r" % args.progress_every)
    if not args.uv_name or len(args.uv_name.encode("utf-8")) > 63:
        raise Failure("--uv-name must be 1 to 63 bytes long, got %r" % args.uv_name)


def check_outputs(args, argv):
    """Before the run, so a long solve does not end in a file it cannot write: every output in a
    folder that exists, none a folder, none an input (the mesh or the .blend read), no two the
    same file."""
    inputs = [args.mesh] if args.mesh else []
    inputs += [bpy.data.filepath] if bpy.data.filepath else []
    seen = []
    for option in ("out", "render", "summary"):
        path = getattr(args, option)
        if not path:
            continue
        real = os.path.realpath(path)
        if os.path.isdir(real):
            raise Failure("--%s %s is a folder, not a file" % (option, path))
        folder = os.path.dirname(real)
        if not os.path.isdir(folder):
            raise Failure("cannot write %s: there is no folder %s" % (path, folder))
        if not os.access(folder, os.W_OK):
            raise Failure("cannot write %s: the folder %s is not writable" % (path, folder))
        if any(os.path.realpath(i) == real for i in inputs):
            raise Failure("--%s %s is an input of this run; name another file" % (option, path))
        for other, other_real in seen:
            if other_real == real:
                raise Failure("--%s and --%s name the same file %s" % (option, other, path))
        seen.append((option, real))


# ------------------------------------------------------------------------------------------
# The add-on.

def addon_modules(hqd_path):
    """(package, operators module) of the registered add-on, registering it if needed."""
    if hqd_path:
        sys.path.insert(0, os.path.abspath(hqd_path))
    cls = getattr(bpy.types, "HQD_OT_parameterize", None)
    if cls is None:
        here = os.path.dirname(os.path.abspath(__file__))
        if not os.path.isdir(os.path.join(here, "hqd")):
            # A source checkout (addon/ beside build/): use the module built there.
            dev = os.path.join(os.path.dirname(here), "build", "python")
            if os.path.isdir(os.path.join(dev, "hqd")) and dev not in sys.path:
                sys.path.append(dev)
        name = "hqd_uv"
        spec = importlib.util.spec_from_file_location(
            name, os.path.join(here, "__init__.py"), submodule_search_locations=[here])
        package = importlib.util.module_from_spec(spec)
        sys.modules[name] = package
        spec.loader.exec_module(package)
        package.register()
        cls = bpy.types.HQD_OT_parameterize
    ops_module = sys.modules[cls.__module__]
    package = sys.modules[cls.__module__.rpartition(".")[0]]
    if not package.native.available():
        raise Failure("HQD: " + package.native.error, EXIT_INTERNAL)
    return package, ops_module


# ------------------------------------------------------------------------------------------
# Input.

def read_off(path):
    """Vertices and faces of an OFF file (the format of the project's shared meshes)."""
    with open(path, "r", encoding="utf-8", errors="replace") as fh:
        tokens = []
        for line in fh:
            line = line.split("#", 1)[0].strip()
            if line:
                tokens.extend(line.split())
    if not tokens or not tokens[0].upper().endswith("OFF"):
        raise Failure("%s is not an OFF file" % path)
    pos = 1
    try:
        nv, nf = int(tokens[pos]), int(tokens[pos + 1])
        pos += 3
        verts = [tuple(float(t) for t in tokens[pos + 3 * i: pos + 3 * i + 3]) for i in range(nv)]
        pos += 3 * nv
        faces = []
        for _ in range(nf):
            n = int(tokens[pos])
            faces.append(tuple(int(t) for t in tokens[pos + 1: pos + 1 + n]))
            pos += 1 + n
    except (IndexError, ValueError):
        raise Failure("%s: the OFF data is truncated or malformed" % path) from None
    return verts, faces


def check_faces(path, verts, faces):
    """What Mesh.from_pydata needs and does not check (an index out of range crashes Blender):
    three finite coordinates per vertex, faces of 3 or more distinct vertices in range."""
    for i, v in enumerate(verts):
        if len(v) != 3:
            raise Failure("%s: the OFF data is truncated or malformed (vertex %d)" % (path, i))
    n = len(verts)
    for i, f in enumerate(faces):
        if len(f) < 3:
            raise Failure("%s: face %d has %d vertices (3 or more are needed)" % (path, i, len(f)))
        for k in f:
            if not 0 <= k < n:
                raise Failure("%s: face %d refers to vertex %d, but the file has %d vertices" % (path, i, k, n))
        if len(set(f)) != len(f):
            raise Failure("%s: face %d uses a vertex twice" % (path, i))


def import_mesh(path):
    """Imports a mesh file into a scene emptied first; returns the new mesh object."""
    if not os.path.isfile(path):
        raise Failure("no such mesh file: %s" % path)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    ext = os.path.splitext(path)[1].lower()
    before = set(bpy.data.objects)
    if ext == ".off":
        verts, faces = read_off(path)
        check_faces(path, verts, faces)
        me = bpy.data.meshes.new(os.path.splitext(os.path.basename(path))[0])
        me.from_pydata(verts, [], faces)
        me.update()
        obj = bpy.data.objects.new(me.name, me)
        bpy.context.scene.collection.objects.link(obj)
    elif ext == ".obj":
        # Blender's C++ importer (3.3+; the add-on needs 3.4). A hasattr test on bpy.ops.wm is
        # always true, so no fallback to the old importer is kept.
        bpy.ops.wm.obj_import(filepath=path)
    elif ext in (".ply", ".stl"):
        new_op = getattr(bpy.ops.wm, ext[1:] + "_import")
        try:
            new_op.get_rna_type()
            new_op(filepath=path)
        except (KeyError, AttributeError):
            import addon_utils
            addon_utils.enable("io_mesh_" + ext[1:])
            getattr(bpy.ops.import_mesh, ext[1:])(filepath=path)
    else:
        raise Failure("cannot read %s (use .obj, .off, .ply or .stl)" % path)
    new = [o for o in bpy.data.objects if o not in before and o.type == 'MESH']
    if len(new) != 1:
        raise Failure("%s gave %d mesh objects, expected one" % (path, len(new)))
    return new[0]


def pick_object(name):
    if name:
        obj = bpy.data.objects.get(name)
        if obj is None:
            raise Failure("no object named %r" % name)
        if obj.type != 'MESH':
            raise Failure("%s is a %s, not a mesh" % (name, obj.type.lower()))
        return obj
    meshes = [o for o in bpy.context.scene.objects if o.type == 'MESH']
    if len(meshes) == 1:
        return meshes[0]
    active = bpy.context.view_layer.objects.active
    if active is not None and active.type == 'MESH':
        return active
    raise Failure("%d mesh objects in the scene: give --object NAME" % len(meshes))


def reveal(obj):
    """Shows a hidden object for the run (mode switches and the OBJ export need it visible);
    returns a function that hides it again.  An object no view-layer setting can show (an
    excluded or hidden collection) is an input error."""
    hidden, hidden_viewport = obj.hide_get(), obj.hide_viewport
    obj.hide_viewport = False
    obj.hide_set(False)
    if not obj.visible_get():
        obj.hide_viewport = hidden_viewport
        obj.hide_set(hidden)
        raise Failure("%s is not visible in the view layer (its collection is hidden or excluded)"
                      % obj.name)

    def restore():
        obj.hide_set(hidden)
        obj.hide_viewport = hidden_viewport
    return restore


def make_active(obj):
    view_layer = bpy.context.view_layer
    if bpy.context.object is not None and bpy.context.object.mode != 'OBJECT':
        bpy.ops.object.mode_set(mode='OBJECT')
    for o in view_layer.objects:
        o.select_set(False)
    view_layer.objects.active = obj
    obj.select_set(True)


# ------------------------------------------------------------------------------------------
# Output.

def write_obj(obj, path, uv_name):
    """Plain OBJ writer (object space, one vt per corner); used where wm.obj_export is missing."""
    me = obj.data
    layer = me.uv_layers[uv_name]
    # layer.uv (3.5+) rather than layer.data, which 4.x and 5.x deprecate.
    uv = [d.vector for d in layer.uv] if getattr(layer, "uv", None) is not None else [d.uv for d in layer.data]
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("# HQD UV: %s\n" % obj.name)
        for v in me.vertices:
            fh.write("v %.9g %.9g %.9g\n" % tuple(v.co))
        for d in uv:
            fh.write("vt %.9g %.9g\n" % tuple(d))
        for poly in me.polygons:
            fh.write("f " + " ".join("%d/%d" % (me.loops[li].vertex_index + 1, li + 1)
                                     for li in poly.loop_indices) + "\n")


def export_obj(obj, path, uv_name):
    make_active(obj)
    op = getattr(bpy.ops.wm, "obj_export", None)
    try:
        op.get_rna_type()
    except (KeyError, AttributeError):
        write_obj(obj, path, uv_name)
        return
    op(filepath=path, export_selected_objects=True, export_uv=True, export_normals=False,
       export_materials=False, apply_modifiers=False, export_triangulated_mesh=False)
    with open(path, encoding="utf-8", errors="replace") as fh:
        if not any(line.startswith("f ") for line in fh):
            raise Failure("the OBJ export of %s wrote no faces" % obj.name, EXIT_INTERNAL)


def preview_world():
    """A plain grey world for preview renders (also used by scripts/render_uv.py)."""
    world = bpy.data.worlds.new("HQD Preview World")
    if bpy.app.version < (5, 0, 0) or world.node_tree is None:
        world.use_nodes = True           # deprecated in 5.0: worlds always have a node tree
    nodes = world.node_tree.nodes
    bg = nodes.get("Background")
    if bg is None:                       # 5.0 makes new worlds with an empty tree
        bg = nodes.new("ShaderNodeBackground")
        out = next((n for n in nodes if n.bl_idname == "ShaderNodeOutputWorld"), None) or \
            nodes.new("ShaderNodeOutputWorld")
        world.node_tree.links.new(bg.outputs["Background"], out.inputs["Surface"])
    bg.inputs["Color"].default_value = (0.35, 0.35, 0.38, 1.0)
    bg.inputs["Strength"].default_value = 0.6
    return world


def render_preview(obj, path, uv_name, width, height, samples):
    """Checker preview with Cycles on the CPU (no denoiser: Debian's Blender has none)."""
    from mathutils import Vector
    scene = bpy.context.scene
    for o in scene.objects:
        if o != obj and o.type not in {'CAMERA', 'LIGHT'}:
            o.hide_render = True
    make_active(obj)
    bpy.ops.hqd.preview(action='SHOW', uv_name=uv_name, shading=False)

    corners = [obj.matrix_world @ Vector(c) for c in obj.bound_box]
    center = sum(corners, Vector()) / 8.0
    radius = max(max((c - center).length for c in corners), 1e-6)
    cam_data = bpy.data.cameras.new("HQD Preview Camera")
    cam = bpy.data.objects.new(cam_data.name, cam_data)
    scene.collection.objects.link(cam)
    scene.camera = cam
    fov = cam_data.angle if width >= height else cam_data.angle * width / height
    fov_min = 2.0 * math.atan(math.tan(fov / 2.0) * min(width, height) / max(width, height))
    dist = radius / math.sin(fov_min / 2.0) * 1.02
    direction = Vector((0.55, -0.75, 0.6)).normalized()
    cam.location = center + direction * dist
    cam.rotation_euler = (center - cam.location).to_track_quat('-Z', 'Y').to_euler()
    cam_data.clip_start = max(dist - 2.0 * radius, dist * 1e-3)
    cam_data.clip_end = dist + 2.0 * radius

    sun_data = bpy.data.lights.new("HQD Preview Sun", 'SUN')
    sun_data.energy = 3.0
    sun = bpy.data.objects.new(sun_data.name, sun_data)
    scene.collection.objects.link(sun)
    sun.rotation_euler = Vector((0.3, -0.5, 1.0)).to_track_quat('Z', 'Y').to_euler()
    scene.world = preview_world()

    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = max(1, samples)
    scene.cycles.use_denoising = False
    if hasattr(scene.cycles, "use_adaptive_sampling"):
        scene.cycles.use_adaptive_sampling = False
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'
    scene.render.filepath = os.path.abspath(path)
    bpy.ops.render.render(write_still=True)
    if not os.path.isfile(scene.render.filepath):
        raise Failure("the render did not write %s" % path, EXIT_INTERNAL)


# ------------------------------------------------------------------------------------------

def run(args):
    package, ops_module = addon_modules(args.hqd_path)
    ops_module.BACKGROUND_PROGRESS_EVERY = args.progress_every
    if args.mesh:
        obj = import_mesh(args.mesh)
        loops = args.loops or "auto"
    else:
        obj = pick_object(args.object)
        loops = args.loops or "selected"
    restore_hidden = reveal(obj)
    make_active(obj)
    bpy.ops.object.mode_set(mode='EDIT')
    if loops == "auto":
        bpy.ops.mesh.select_all(action='DESELECT')
    source = 'SEAMS' if loops == "seams" else 'SELECTED'
    settings = bpy.context.scene.hqd_settings
    settings.loop_source = source
    if args.weights:
        try:
            weights = [float(w) for w in args.weights.split(",")]
        except ValueError:
            raise Failure("--weights must be numbers separated by commas: %s" % args.weights) from None
        # The list's field stops at its minimum without a word; a weight below it is refused.
        smallest = obj.bl_rna.properties["hqd_loops"].fixed_type.properties["weight"].hard_min
        for n, w in enumerate(weights):
            if not (math.isfinite(w) and w > 0):
                raise Failure("--weights: weight %d must be a positive number, got %s" % (n, w))
            if w < smallest:
                raise Failure("--weights: weight %d is %g, below the smallest the add-on stores (%g)"
                              % (n, w, smallest))
        if bpy.ops.hqd.refresh_loops() != {'FINISHED'}:
            raise Failure("cannot read the loops for --weights")
        if len(weights) != len(obj.hqd_loops):
            raise Failure("--weights gives %d weights for %d loops" % (len(weights), len(obj.hqd_loops)))
        for item, w in zip(obj.hqd_loops, weights):
            item.weight = w
    try:
        bpy.ops.hqd.parameterize('EXEC_DEFAULT', loop_source=source, auto_mode=args.auto_mode,
                                 uv_name=args.uv_name, overwrite=args.overwrite,
                                 mark_seams=args.mark_seams, diffusion=args.diffusion,
                                 tolerance=args.tolerance, max_moves=args.max_moves)
    except RuntimeError:
        pass  # the report is in LAST_RUN; bpy.ops raises on an ERROR report
    last = ops_module.LAST_RUN.get(obj.name)
    if last is None:
        raise Failure("HQD: the operator did not run", EXIT_INTERNAL)
    if not last["ok"]:
        message = last["message"]
        if loops == "selected" and ("cross or touch" in message or "not closed loops" in message):
            message += " (the saved edge selection; --loops auto or --loops seams use others)"
        raise Failure("HQD: " + message,
                      EXIT_INPUT if last["kind"] in ("input", "cancelled") else EXIT_INTERNAL, last["kind"])
    bpy.ops.object.mode_set(mode='OBJECT')

    written = []
    if args.out:
        out = os.path.abspath(args.out)
        if out.lower().endswith(".obj"):
            export_obj(obj, out, args.uv_name)
        else:
            restore_hidden()  # the .blend keeps the object's visibility as it was
            bpy.ops.wm.save_as_mainfile(filepath=out, copy=True)
            restore_hidden = reveal(obj)
        written.append(out)
    if args.render:
        render_preview(obj, args.render, args.uv_name, args.width, args.height, args.samples)
        written.append(os.path.abspath(args.render))
    if args.summary:
        with open(args.summary, "w", encoding="utf-8") as fh:
            json.dump(dict(last, object=obj.name, written=written), fh, indent=2)
    print("hqd_uv: %s: %s%s" % (obj.name, last["message"][len("HQD: "):],
                                "".join("; wrote %s" % w for w in written)))


def option_value(argv, name):
    """The value of option `name` (e.g. "--summary") on the command line after `--`, read
    without argparse (for a run that failed before or while parsing its arguments): the last
    one, as argparse keeps; None if there is none."""
    argv = argv[argv.index("--") + 1:] if "--" in argv else []
    value = None
    for n, a in enumerate(argv):
        if a == name and n + 1 < len(argv) and not argv[n + 1].startswith("--"):
            value = argv[n + 1]
        elif a.startswith(name + "="):
            value = a[len(name) + 1:]
    return value or None


def summary_path(argv):
    """Where a failed run writes its summary: --summary, unless it names the input mesh or an
    output of the same command line (a failure never overwrites those)."""
    path = option_value(argv, "--summary")
    if path is None:
        return None
    others = [option_value(argv, o) for o in ("--mesh", "--out", "--render")]
    others += [a for a in argv[:argv.index("--")] if a.endswith(".blend")] if "--" in argv else []
    real = os.path.realpath(path)
    if any(o and os.path.realpath(o) == real for o in others):
        return None
    return path


def write_failure_summary(message, code, kind):
    """A failed run still writes its --summary, so a batch finds what went wrong beside the
    summaries of the runs that worked: ok false, the error line's message, the exit status."""
    path = summary_path(sys.argv)
    if not path:
        return
    try:
        with open(path, "w", encoding="utf-8") as fh:
            json.dump({"ok": False, "message": message, "exit_status": code,
                       "kind": kind}, fh, indent=2)
    except OSError:
        pass  # the error line on stderr already says what failed


def main():
    try:
        run(parse_args(sys.argv))
    except Failure as ex:
        sys.stderr.write("error: %s\n" % ex)
        sys.stderr.flush()
        write_failure_summary(str(ex), ex.code, ex.kind)
        sys.exit(ex.code)
    except SystemExit:  # --help
        raise
    except Exception as ex:  # an unexpected error: say what and where, exit 1
        import traceback
        traceback.print_exc()
        sys.stderr.write("error: internal: %s: %s\n" % (type(ex).__name__, ex))
        write_failure_summary("internal: %s: %s" % (type(ex).__name__, ex), EXIT_INTERNAL, "internal")
        sys.exit(EXIT_INTERNAL)
    sys.stdout.flush()


if __name__ == "__main__":
    main()
