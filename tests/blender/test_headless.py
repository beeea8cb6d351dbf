# The headless script (hqd_uv/headless.py, as packaged) run in child Blender processes:
#   --mesh IN.obj --out OUT.obj --render PREVIEW.png: exit 0, one summary line, the OBJ carries
#     per-corner UVs equal to the library's for the same mesh, the PNG has the asked size and
#     shows the checker (two colours);
#   --mesh IN.off (the shared meshes' format, read by the script itself);
#   FILE.blend --object NAME --loops seams --out OUT.blend: the saved file has the UV map, the
#     zeros group, the foliation attribute, and its seams untouched;
#   a genus-0 mesh, a bad --out and a usage error: exit 2 with one "error: ..." line; the
#     --summary says ok false with that line's message, and never overwrites the input mesh;
#   options the operator would clamp, outputs that cannot be written or name an input, and OFF
#     faces out of range: refused before the run, exit 2, one error line.

import json
import os
import subprocess
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

addon = common.load_addon()
hqd = addon.native.module
checks = common.Checks()
tmp = common.tmpdir()
SCRIPT = os.path.join(common.build_dir(), "addon", "hqd_uv", "headless.py")


def headless(*args, blend=None):
    cmd = [bpy.app.binary_path, "-b", "--factory-startup"]
    if blend:
        cmd.append(blend)
    cmd += ["--python", SCRIPT, "--"] + [str(a) for a in args]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def read_obj(path):
    v, vt, faces = [], [], []
    with open(path) as fh:
        for line in fh:
            p = line.split()
            if not p:
                continue
            if p[0] == "v":
                v.append([float(x) for x in p[1:4]])
            elif p[0] == "vt":
                vt.append([float(x) for x in p[1:3]])
            elif p[0] == "f":
                faces.append([tuple(int(x) - 1 if x else -1 for x in (c.split("/") + [""])[:2])
                              for c in p[1:]])
    return np.array(v), np.array(vt), faces


def genus2_obj():
    return common.generate_obj(2, 10, os.path.join(tmp, "genus2.obj"))


def obj_round_trip():
    src = genus2_obj()
    out, png, summary = (os.path.join(tmp, n) for n in ("out.obj", "preview.png", "summary.json"))
    rc, so, se = headless("--mesh", src, "--out", out, "--render", png, "--width", 160,
                          "--height", 120, "--samples", 4, "--summary", summary)
    assert rc == 0, "exit %d\n%s\n%s" % (rc, so[-2000:], se[-2000:])
    lines = [l for l in so.splitlines() if l.startswith("hqd_uv: ")]
    assert len(lines) == 1 and "zeros (index sum -4)" in lines[0], lines
    print("   " + lines[0])
    info = json.load(open(summary))
    assert info["ok"] and info["loop_source"] == "automatic" and info["index_sum"] == -4

    v_in, _, f_in = read_obj(src)
    v_out, vt, f_out = read_obj(out)
    assert len(v_out) == len(v_in) and len(f_out) == len(f_in)
    assert np.abs(v_out - v_in).max() < 1e-5, "vertices moved or were reordered"
    assert [[c[0] for c in f] for f in f_out] == [[c[0] for c in f] for f in f_in]
    assert all(c[1] >= 0 for f in f_out for c in f), "a corner without vt"
    uv = np.array([[vt[c[1]] for c in f] for f in f_out])           # (F, 3, 2)
    # The library on the same arrays (positions as Blender stores them: float32).
    verts = v_in.astype(np.float32).astype(np.float64)
    ref = hqd.parameterize(verts, np.array([[c[0] for c in f] for f in f_in]))
    # Blender's OBJ exporter writes 6 decimals and merges the UVs of one vertex that are closer
    # than STD_UV_CONNECT_LIMIT (1e-4), hence the tolerance.
    err = np.abs(uv - ref.corner_uv_unit).max()
    assert err < 2e-4, "OBJ UVs differ from the library's by %g" % err
    assert np.median(np.abs(uv - ref.corner_uv_unit)) < 1e-6

    img = bpy.data.images.load(png)
    assert tuple(img.size) == (160, 120), tuple(img.size)
    px = np.array(img.pixels[:]).reshape(-1, 4)[:, :3]
    blue = (px[:, 2] > px[:, 0] + 0.1).sum()          # the checker's blue squares
    light = (px.min(axis=1) > 0.5).sum()               # its light squares
    assert blue > 50 and light > 50, (blue, light)


def off_input():
    src = genus2_obj()
    v, _, f = read_obj(src)
    off = os.path.join(tmp, "genus2.off")
    with open(off, "w") as fh:
        fh.write("OFF\n# written by test_headless\n%d %d 0\n" % (len(v), len(f)))
        for p in v:
            fh.write("%.9g %.9g %.9g\n" % tuple(p))
        for face in f:
            fh.write("3 %d %d %d\n" % tuple(c[0] for c in face))
    rc, so, se = headless("--mesh", off, "--loops", "auto", "--tolerance", "1e-5")
    assert rc == 0, "exit %d\n%s" % (rc, se[-2000:])
    assert any(l.startswith("hqd_uv: genus2: genus 2") for l in so.splitlines()), so[-1000:]
    # A short run prints no progress line (the first comes after 5 s); at every update, the
    # lines name the stages in order and their percentages never go back.
    assert not [l for l in se.splitlines() if l.startswith("hqd_uv: ")], se[-1000:]
    rc, so, se = headless("--mesh", off, "--loops", "auto", "--progress-every", "0")
    assert rc == 0, "exit %d\n%s" % (rc, se[-2000:])
    lines = [l for l in se.splitlines() if l.startswith("hqd_uv: ")]
    percents = [float(l.split()[1].rstrip("%")) for l in lines]
    assert len(lines) >= 3 and percents == sorted(percents), lines[:20]
    assert any("diffusion" in l for l in lines) and any("finding loops" in l for l in lines), lines[:20]


def blend_with_seams():
    common.clear_scene()
    obj = common.quad_torus(48, 12)
    obj.name = "Ring"
    me = obj.data
    loops = hqd.automatic_loops(np.array([v.co for v in me.vertices]),
                                addon.meshdata.triangulate(addon.meshdata.MeshArrays(me)).triangles)
    mask = common.edge_mask_of_cycles(obj, loops)
    me.edges.foreach_set("use_seam", mask)
    src = os.path.join(tmp, "ring.blend")
    out = os.path.join(tmp, "ring_out.blend")
    summary = os.path.join(tmp, "ring.json")
    bpy.ops.wm.save_as_mainfile(filepath=src)
    rc, so, se = headless("--object", "Ring", "--loops", "seams", "--out", out, "--summary", summary,
                          blend=src)
    assert rc == 0, "exit %d\n%s\n%s" % (rc, so[-2000:], se[-2000:])
    info = json.load(open(summary))
    assert info["loop_source"] == "seams" and info["loops"] == 1, info
    bpy.ops.wm.open_mainfile(filepath=out)
    ring = bpy.data.objects["Ring"]
    me = ring.data
    assert "HQD" in me.uv_layers and me.uv_layers.active.name == "HQD"
    assert "HQD_zeros" in ring.vertex_groups
    assert me.attributes.get("HQD_foliation") is not None
    seams = np.zeros(len(me.edges), dtype=bool)
    me.edges.foreach_get("use_seam", seams)
    assert np.array_equal(seams, mask), "the seams changed (mark_seams is off)"
    assert len(ring.hqd_loops) == 1 and ring.hqd_loops[0].length == len(loops[0])


def hidden_object():
    """A hidden object (H, or disabled in viewports) is shown for the run: the OBJ has its
    faces, and a saved .blend keeps it hidden."""
    common.clear_scene()
    obj = common.quad_torus(24, 8)
    obj.name = "Hidden"
    n_faces = len(obj.data.polygons)
    obj.hide_set(True)
    src = os.path.join(tmp, "hidden.blend")
    bpy.ops.wm.save_as_mainfile(filepath=src)
    out = os.path.join(tmp, "hidden.obj")
    rc, so, se = headless("--object", "Hidden", "--loops", "auto", "--out", out, blend=src)
    assert rc == 0, "exit %d\n%s" % (rc, se[-2000:])
    _, vt, faces = read_obj(out)
    assert len(faces) == n_faces and len(vt) > 0, (len(faces), n_faces, len(vt))
    bpy.ops.wm.open_mainfile(filepath=src)
    bpy.data.objects["Hidden"].hide_viewport = True
    bpy.ops.wm.save_as_mainfile(filepath=src)
    out = os.path.join(tmp, "hidden_out.blend")
    rc, so, se = headless("--object", "Hidden", "--loops", "auto", "--out", out, blend=src)
    assert rc == 0, "exit %d\n%s" % (rc, se[-2000:])
    bpy.ops.wm.open_mainfile(filepath=out)
    o = bpy.data.objects["Hidden"]
    assert "HQD" in o.data.uv_layers
    assert o.hide_viewport and o.hide_get(), (o.hide_viewport, o.hide_get())


def errors():
    cube = os.path.join(tmp, "cube.obj")
    with open(cube, "w") as fh:
        fh.write("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                 "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n")
    summary = os.path.join(tmp, "cube.json")
    with open(summary, "w") as fh:
        fh.write("stale")
    rc, so, se = headless("--mesh", cube, "--summary", summary)
    assert rc == 2, "exit %d\n%s" % (rc, se[-2000:])
    err = [l for l in se.splitlines() if l.startswith("error: ")]
    assert len(err) == 1 and "genus 0" in err[0], se[-2000:]
    print("   " + err[0])
    info = json.load(open(summary))  # a failed run still writes its summary
    assert info["ok"] is False and info["exit_status"] == 2 and info["kind"] == "input", info
    assert "error: " + info["message"] == err[0], (info, err[0])
    rc, so, se = headless("--mesh", cube, "--out", os.path.join(tmp, "x.txt"))
    assert rc == 2 and "--out must end in" in se, (rc, se[-1000:])
    # A usage error is one error line too, and its summary carries the same message.
    rc, so, se = headless("--mesh", cube, "--auto-mode", "best", "--summary", summary)
    err = [l for l in se.splitlines() if l.startswith("error: ")]
    assert rc == 2 and len(err) == 1 and "--auto-mode" in err[0], (rc, se[-1000:])
    info = json.load(open(summary))
    assert info["ok"] is False and "error: " + info["message"] == err[0], (info, err[0])
    # A failure never overwrites the input it names.
    with open(cube) as fh:
        before = fh.read()
    rc, so, se = headless("--mesh", cube, "--summary", cube)
    assert rc == 2 and open(cube).read() == before, rc


def refused_before_the_run():
    """Options the operator would clamp, outputs that cannot be written or name an input, and
    OFF faces Mesh.from_pydata would crash on: exit 2, one error line naming the problem."""
    src = genus2_obj()
    bad_off = os.path.join(tmp, "bad_index.off")
    with open(bad_off, "w") as fh:
        fh.write("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    neg_off = os.path.join(tmp, "neg_index.off")
    with open(neg_off, "w") as fh:
        fh.write("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n")
    twice_off = os.path.join(tmp, "twice.off")
    with open(twice_off, "w") as fh:
        fh.write("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 1\n")
    with open(src) as fh:
        before = fh.read()
    cases = [
        (("--mesh", bad_off), "face 0 refers to vertex 7, but the file has 3 vertices"),
        (("--mesh", neg_off), "face 0 refers to vertex -1"),
        (("--mesh", twice_off), "face 0 uses a vertex twice"),
        (("--mesh", src, "--tolerance", "-1"), "--tolerance must be a number from 1e-12 to 1e-2"),
        (("--mesh", src, "--tolerance", "1"), "--tolerance must be a number from 1e-12 to 1e-2"),
        (("--mesh", src, "--max-moves", "-3"), "--max-moves must be 0"),
        (("--mesh", src, "--width", "0"), "--width must be from 4"),
        (("--mesh", src, "--uv-name", "x" * 64), "--uv-name must be 1 to 63 bytes"),
        (("--mesh", src, "--weights", "1,0"), "--weights: weight 1 must be a positive number"),
        (("--mesh", src, "--weights", "1,1e-7"), "--weights: weight 1 is 1e-07, below the smallest"),
        (("--mesh", src, "--out", os.path.join(tmp, "no", "such", "x.obj")), "there is no folder"),
        (("--mesh", src, "--render", os.path.join(tmp, "no", "such", "x.png")), "there is no folder"),
        (("--mesh", src, "--out", tmp), "--out must end in"),
        (("--mesh", src, "--progress-every", "nan"), "--progress-every must be a number"),
        (("--mesh", src, "--out", os.path.join(tmp, ".", "genus2.obj")), "is an input of this run"),
        (("--mesh", src, "--out", os.path.join(tmp, "a.obj"), "--summary", os.path.join(tmp, "a.obj")),
         "--summary and --out name the same file"),
    ]
    for args, expected in cases:
        rc, so, se = headless(*args)
        err = [l for l in se.splitlines() if l.startswith("error: ")]
        assert rc == 2 and len(err) == 1 and expected in err[0], (args, rc, se[-1500:])
    with open(src) as fh:
        assert fh.read() == before, "the input mesh was overwritten"


checks.run("--mesh OBJ --out OBJ --render PNG", obj_round_trip)
checks.run("--mesh OFF", off_input)
checks.run(".blend --loops seams --out .blend", blend_with_seams)
checks.run("hidden object", hidden_object)
checks.run("errors: genus 0, bad --out", errors)
checks.run("refused before the run: bad options, outputs, OFF faces", refused_before_the_run)
checks.finish()
