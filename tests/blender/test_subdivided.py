# A mesh subdivided with Blender's own Subdivide (1 cut, smoothed): the library finds the
# coarser mesh inside it and starts the diffusion there (subdivision.h), and the add-on writes
# the same UVs as the library with nothing selected.  With the start turned off the library
# reaches the same foliation (energy, zeros), so the start is a speed-up, not another answer.

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

addon = common.load_addon()
hqd = addon.native.module
checks = common.Checks()
tmp = common.tmpdir()
GENUS = 2
obj = common.generated_surface(GENUS, 8, tmp)
coarse_vertices = len(obj.data.vertices)
common.edit_mode(obj)
bpy.ops.mesh.select_all(action='SELECT')
bpy.ops.mesh.subdivide(number_cuts=1, smoothness=1.0)
bpy.ops.mesh.select_all(action='DESELECT')
common.object_mode()
co, polys, starts = common.arrays(obj)
tris = np.array(polys)


def blender_subdivide_is_a_split():
    assert all(len(p) == 3 for p in polys)
    assert len(obj.data.vertices) == coarse_vertices + len(obj.data.edges) // 4, \
        (len(obj.data.vertices), coarse_vertices, len(obj.data.edges))


def operator_uses_the_coarse_start():
    common.edit_mode(obj)
    ret, err = common.run_operator()
    assert ret == {'FINISHED'}, err
    uv = common.loop_uvs(obj, "HQD")
    assert np.isfinite(uv).all()
    ref = common.library_result(hqd, co, tris)
    assert ref.report["foliation"]["coarse_levels"] == 1, ref.report["foliation"]["coarse_levels"]
    want = ref.corner_uv_unit.reshape(-1, 2)
    got = uv[np.add.outer(np.array(starts), np.arange(3)).ravel()]
    assert np.abs(got - want).max() < 1e-6


def same_foliation_without_the_start():
    a = common.library_result(hqd, co, tris, tolerance=1e-10)
    # The CLI's --coarse-to-fine off, through a file: the Python API keeps the default.
    path = os.path.join(tmp, "subdivided.obj")
    with open(path, "w") as f:
        for p in co:
            f.write("v %.17g %.17g %.17g\n" % tuple(p))
        for t in tris:
            f.write("f %d %d %d\n" % tuple(int(i) + 1 for i in t))
    import json
    import subprocess
    report = os.path.join(tmp, "off.json")
    hqd_cli = os.path.join(common.build_dir(), "bin", "hqd")
    subprocess.run([hqd_cli, "foliate", path, "--loops", "auto", "--tol", "1e-10", "--coarse-to-fine", "off",
                    "--report", report, "--quiet"], check=True)
    off = json.load(open(report))["foliation"]
    on = a.report["foliation"]
    assert off["coarse_levels"] == 0 and on["coarse_levels"] == 1
    assert abs(on["energy"] - off["energy"]) <= 1e-8 * off["energy"], (on["energy"], off["energy"])
    assert sum(z["index"] for z in on["zeros"]) == 4 - 4 * GENUS
    assert not on["poles"]


checks.run("Blender's Subdivide makes a 1-to-4 split", blender_subdivide_is_a_split)
checks.run("the operator with nothing selected, started from the coarse mesh", operator_uses_the_coarse_start)
checks.run("the same foliation without the coarse start", same_foliation_without_the_start)
checks.finish()
