# Shared helpers of the headless Blender tests.
#
# Each test is a script run as
#     blender -b --factory-startup --python-exit-code 1 -P test_x.py -- BUILD_DIR
# It puts BUILD_DIR/addon on sys.path, imports the assembled add-on hqd_uv (with its bundled
# native module) and registers it.  Meshes are made in code or by BUILD_DIR/bin/hqd generate.

import os
import shutil
import subprocess
import sys
import tempfile
import traceback

import bpy
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
# The classic meshes beside the project (tests/CMakeLists.txt passes the same folder).
SHARED_MESHES = os.environ.get("HQD_SHARED_MESHES") or os.path.normpath(
    os.path.join(HERE, "..", "..", "..", "shared", "meshes"))
SKIP_EXIT = 77   # ctest's SKIP_RETURN_CODE for these tests


def build_dir():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if not argv:
        raise SystemExit("usage: blender -b --factory-startup --python-exit-code 1 -P %s -- BUILD_DIR"
                         % os.path.basename(sys.argv[0]))
    return os.path.abspath(argv[0])


def load_addon():
    """Imports and registers build/addon/hqd_uv; returns the package."""
    path = os.path.join(build_dir(), "addon")
    if not os.path.isfile(os.path.join(path, "hqd_uv", "__init__.py")):
        print("SKIP: no add-on at %s/hqd_uv (the target hqd_addon is not built: it needs the "
              "Python module, i.e. pybind11 and Python headers)" % path, flush=True)
        sys.exit(SKIP_EXIT)
    sys.path.insert(0, path)
    import hqd_uv
    if not hasattr(bpy.types, "HQD_OT_parameterize"):
        hqd_uv.register()
    if not hqd_uv.native.available():
        raise SystemExit("the add-on's native module does not load: " + hqd_uv.native.error)
    return hqd_uv


_TMPDIRS = []


def tmpdir():
    """A scratch folder, removed by cleanup() when every check passed (kept for a look else)."""
    path = tempfile.mkdtemp(prefix="hqd_blender_test_")
    _TMPDIRS.append(path)
    return path


def cleanup(keep=False):
    for path in _TMPDIRS:
        if keep:
            print("kept %s" % path, flush=True)
        else:
            shutil.rmtree(path, ignore_errors=True)
    del _TMPDIRS[:]


# ------------------------------------------------------------------------------------------
# Meshes.

def clear_scene():
    if bpy.context.object is not None and bpy.context.object.mode != 'OBJECT':
        bpy.ops.object.mode_set(mode='OBJECT')
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for me in list(bpy.data.meshes):
        bpy.data.meshes.remove(me)


def activate(obj):
    for o in bpy.context.view_layer.objects:
        o.select_set(False)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)


def generate_obj(genus, resolution, path):
    """Writes a procedural closed genus-g triangle mesh: `hqd generate` (the CLI next to the
    module), or the same generator through the module when the CLI is not built."""
    exe = os.path.join(build_dir(), "bin", "hqd")
    if os.path.isfile(exe):
        subprocess.run([exe, "generate", "--genus", str(genus), "--resolution", str(resolution),
                        "--out", path], check=True, stdout=subprocess.DEVNULL)
        return path
    import hqd_uv
    verts, faces = hqd_uv.native.module._native.generate_surface(genus, resolution)
    with open(path, "w") as fh:
        for p in np.asarray(verts):
            fh.write("v %.9g %.9g %.9g\n" % tuple(p))
        for f in np.asarray(faces):
            fh.write("f %d %d %d\n" % tuple(int(i) + 1 for i in f))
    return path


def generated_surface(genus, resolution, directory):
    """The procedural surface, imported; returns the object."""
    path = os.path.join(directory, "genus%d_r%d.obj" % (genus, resolution))
    return import_obj(generate_obj(genus, resolution, path))


def import_obj(path):
    before = set(bpy.data.objects)
    bpy.ops.wm.obj_import(filepath=path)
    new = [o for o in bpy.data.objects if o not in before]
    assert len(new) == 1, new
    activate(new[0])
    return new[0]


def read_off(path):
    with open(path) as fh:
        tokens = [t for line in fh for t in line.split("#", 1)[0].split()]
    nv, nf = int(tokens[1]), int(tokens[2])
    pos = 4
    verts = np.array(tokens[pos:pos + 3 * nv], dtype=np.float64).reshape(nv, 3)
    pos += 3 * nv
    faces = []
    for _ in range(nf):
        n = int(tokens[pos])
        faces.append([int(t) for t in tokens[pos + 1:pos + 1 + n]])
        pos += n + 1
    return verts, faces


def mesh_object(name, verts, faces):
    me = bpy.data.meshes.new(name)
    me.from_pydata([tuple(v) for v in verts], [], [tuple(f) for f in faces])
    me.update()
    obj = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(obj)
    activate(obj)
    return obj


def quad_torus(major=48, minor=12):
    bpy.ops.mesh.primitive_torus_add(major_segments=major, minor_segments=minor)
    return bpy.context.active_object


def edit_mode(obj):
    activate(obj)
    if obj.mode != 'EDIT':
        bpy.ops.object.mode_set(mode='EDIT')


def object_mode():
    if bpy.context.object is not None and bpy.context.object.mode != 'OBJECT':
        bpy.ops.object.mode_set(mode='OBJECT')


def set_edge_selection(obj, mask):
    """Selects exactly the masked edges (edge select mode), in edit mode afterwards."""
    object_mode()
    me = obj.data
    edges = np.empty(len(me.edges) * 2, dtype=np.int64)
    me.edges.foreach_get("vertices", edges)
    vsel = np.zeros(len(me.vertices), dtype=bool)
    vsel[edges.reshape(-1, 2)[mask].ravel()] = True
    me.vertices.foreach_set("select", vsel)
    me.edges.foreach_set("select", np.asarray(mask, dtype=bool))
    me.polygons.foreach_set("select", np.zeros(len(me.polygons), dtype=bool))
    me.update()
    # Edge mode first: entering edit mode in vertex mode would select chords too.
    bpy.context.tool_settings.mesh_select_mode = (False, True, False)
    edit_mode(obj)


def edge_mask_of_cycles(obj, cycles):
    me = obj.data
    index = {tuple(sorted(e.vertices)): e.index for e in me.edges}
    mask = np.zeros(len(me.edges), dtype=bool)
    for c in cycles:
        for a, b in zip(c, list(c[1:]) + [c[0]]):
            mask[index[tuple(sorted((a, b)))]] = True
    return mask


class reading:
    """Object mode while reading mesh data (in edit mode the layers' data arrays are empty)."""

    def __init__(self, obj):
        self.obj, self.was_edit = obj, obj.mode == 'EDIT'

    def __enter__(self):
        if self.was_edit:
            activate(self.obj)
            bpy.ops.object.mode_set(mode='OBJECT')
        return self.obj.data

    def __exit__(self, *exc):
        if self.was_edit:
            bpy.ops.object.mode_set(mode='EDIT')
        return False


def arrays(obj):
    """Positions, polygons (as lists), loop vertices, per-loop polygon corner (independent of
    the add-on's bridge)."""
    with reading(obj) as me:
        co = np.empty(len(me.vertices) * 3)
        me.vertices.foreach_get("co", co)
        polys = [list(p.vertices) for p in me.polygons]
        starts = [p.loop_start for p in me.polygons]
    return co.reshape(-1, 3), polys, starts


def loop_uvs(obj, name):
    with reading(obj) as me:
        uv = np.empty(len(me.loops) * 2, dtype=np.float32)
        me.uv_layers[name].data.foreach_get("uv", uv)
    return uv.reshape(-1, 2).astype(np.float64)


def group_vertices(obj, name):
    with reading(obj) as me:
        g = obj.vertex_groups.get(name)
        if g is None:
            return None
        return sorted(v.index for v in me.vertices for x in v.groups if x.group == g.index)


def edge_attribute(obj, name):
    with reading(obj) as me:
        a = me.attributes.get(name)
        if a is None:
            return None
        assert a.domain == 'EDGE' and a.data_type == 'FLOAT', (a.domain, a.data_type)
        out = np.empty(len(me.edges), dtype=np.float32)
        a.data.foreach_get("value", out)
    return out


# ------------------------------------------------------------------------------------------
# A full snapshot of the mesh data, for "the mesh is unchanged" checks.

def snapshot(obj):
    with reading(obj):
        return _snapshot(obj)


def _snapshot(obj):
    me = obj.data
    s = {}
    co = np.empty(len(me.vertices) * 3)
    me.vertices.foreach_get("co", co)
    s["co"] = co
    for cname, attr, dtype in (("edges", "vertices", np.int64), ("loops", "vertex_index", np.int64),
                               ("polygons", "loop_start", np.int64), ("edges", "use_seam", bool),
                               ("edges", "select", bool), ("vertices", "select", bool)):
        coll = getattr(me, cname)
        n = len(coll) * (2 if attr == "vertices" else 1)
        a = np.empty(n, dtype=dtype)
        coll.foreach_get(attr, a)
        s["%s.%s" % (cname, attr)] = a
    s["uv_layers"] = {}
    for layer in me.uv_layers:
        uv = np.empty(len(me.loops) * 2, dtype=np.float32)
        layer.data.foreach_get("uv", uv)
        s["uv_layers"][layer.name] = uv
    s["uv_active"] = me.uv_layers.active.name if me.uv_layers.active else None
    s["vertex_groups"] = {g.name: group_weights(obj, g) for g in obj.vertex_groups}
    s["attributes"] = {}
    for a in me.attributes:
        if a.name.startswith(".") or a.name in s["uv_layers"]:
            continue
        s["attributes"][(a.name, a.domain, a.data_type)] = _attribute_values(a)
    s["materials"] = [m.name if m else None for m in me.materials]
    return s


def group_weights(obj, g):
    return sorted((v.index, round(x.weight, 6)) for v in obj.data.vertices for x in v.groups
                  if x.group == g.index)


def _attribute_values(a):
    key = {'FLOAT': "value", 'INT': "value", 'BOOLEAN': "value", 'FLOAT_VECTOR': "vector",
           'FLOAT_COLOR': "color", 'BYTE_COLOR': "color", 'FLOAT2': "vector", 'INT8': "value",
           'STRING': None}.get(a.data_type)
    if key is None:
        return None
    width = {"value": 1, "vector": 3 if a.data_type == 'FLOAT_VECTOR' else 2, "color": 4}[key]
    out = np.empty(len(a.data) * width, dtype=np.float64)
    a.data.foreach_get(key, out)
    return out


def assert_same(before, after, ignore=()):
    assert before.keys() == after.keys()
    for k in before:
        if k in ignore:
            continue
        a, b = before[k], after[k]
        if isinstance(a, dict):
            assert a.keys() == b.keys(), "%s: %s != %s" % (k, sorted(a), sorted(b))
            for kk in a:
                assert _equal(a[kk], b[kk]), "%s[%s] changed" % (k, kk)
        else:
            assert _equal(a, b), "%s changed" % k


def _equal(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return a is not None and b is not None and a.shape == b.shape and np.array_equal(a, b)
    return a == b


# ------------------------------------------------------------------------------------------
# Running the operator and catching its reports.

def run_operator(undo=False, **options):
    """Runs hqd.parameterize synchronously; returns (result set, error text or None).

    bpy.ops raises RuntimeError when the operator reports an ERROR; the text is the report."""
    try:
        return bpy.ops.hqd.parameterize('EXEC_DEFAULT', undo, **options), None
    except RuntimeError as ex:
        return {'CANCELLED'}, str(ex)


class Checks:
    """Named checks; a failure prints its traceback and the script exits 1 at the end."""

    def __init__(self):
        self.failed = []

    def run(self, name, fn, *args):
        print("---- %s" % name, flush=True)
        try:
            fn(*args)
        except Skip as ex:
            print("SKIP %s: %s" % (name, ex), flush=True)
            return
        except Exception:
            traceback.print_exc()
            self.failed.append(name)
            print("FAIL %s" % name, flush=True)
            return
        print("ok   %s" % name, flush=True)

    def finish(self):
        cleanup(keep=bool(self.failed))
        if self.failed:
            print("FAILED: %s" % ", ".join(self.failed), flush=True)
            sys.exit(1)
        print("all checks passed", flush=True)


class Skip(Exception):
    pass


def library_result(hqd, verts, triangles, **kw):
    return hqd.parameterize(np.asarray(verts, dtype=np.float64), np.asarray(triangles, dtype=np.int64), **kw)


def known_uncut_gap(result):
    """The native cut does not honour uncut_edges yet if the library says so in a warning."""
    return any("edges marked uncut" in w for w in result.warnings)
