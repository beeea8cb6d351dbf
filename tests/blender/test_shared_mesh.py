# The operator on a classic closed genus-2 mesh, ../shared/meshes/eight_5k.off (5k vertices,
# triangles), read here and built with from_pydata so vertex and face order are the file's.
# Skipped (exit 77) when the folder is absent.  A loose diffusion tolerance (1e-4) keeps it
# under a minute on 2 cores; the answers are checked, not the quality: UVs per corner equal the
# library's for the same arrays, HQD_zeros holds its zero vertices, index sum 4 - 4g = -4.  Then
# wheel_28k, where the pants search gets stuck: Select still selects the loops it found.

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

PATH = os.path.join(common.SHARED_MESHES, "eight_5k.off")
if not os.path.isfile(PATH):
    print("SKIP: %s is absent" % PATH)
    sys.exit(common.SKIP_EXIT)

addon = common.load_addon()
hqd = addon.native.module
checks = common.Checks()


def eight():
    common.clear_scene()
    verts, faces = common.read_off(PATH)
    obj = common.mesh_object("eight", verts, faces)
    common.edit_mode(obj)
    bpy.ops.mesh.select_all(action='DESELECT')
    ret, err = common.run_operator(tolerance=1e-4)
    assert ret == {'FINISHED'}, err
    co, polys, starts = common.arrays(obj)
    assert polys == [list(f) for f in faces]
    ref = common.library_result(hqd, co, np.array(faces), tolerance=1e-4)
    uv = common.loop_uvs(obj, "HQD")
    assert np.isfinite(uv).all()
    got = uv[np.add.outer(np.array(starts), np.arange(3)).ravel()]
    err = np.abs(got - ref.corner_uv_unit.reshape(-1, 2)).max()
    assert err < 1e-6, "UVs differ from the library's by %g" % err
    assert common.group_vertices(obj, "HQD_zeros") == sorted(set(ref.zero_vertices.tolist()))
    assert int(ref.zero_indices.sum()) == -4, ref.zero_indices
    print("   " + addon.operators.LAST_RUN[obj.name]["message"])


def crowded_pants_are_selected():
    """wheel_28k's pants search gets stuck (25 of 30): Select Automatic Loops still succeeds and
    selects exactly the loops the library returns with its shortfall, ready to be completed."""
    path = os.path.join(common.SHARED_MESHES, "wheel_28k.off")
    if not os.path.isfile(path):
        raise common.Skip("%s is absent" % path)
    common.clear_scene()
    verts, faces = common.read_off(path)
    obj = common.mesh_object("wheel", verts, faces)
    common.edit_mode(obj)
    bpy.ops.mesh.select_all(action='DESELECT')
    assert bpy.ops.hqd.select_automatic_loops(auto_mode='pants') == {'FINISHED'}
    co, _, _ = common.arrays(obj)
    found, shortfall = hqd.automatic_loops_or_fewer(co, np.array(faces), mode="pants")
    assert shortfall.startswith("found only %d of 30 pants loops" % len(found)), shortfall
    obj.update_from_editmode()
    sel = np.array([e.select for e in obj.data.edges])
    assert np.array_equal(sel, common.edge_mask_of_cycles(obj, found)), "the selection is not the loops found"
    assert len(obj.hqd_loops) == len(found) < 30
    print("   %d loops selected: %s" % (len(found), shortfall))


checks.run("eight_5k", eight)
checks.run("wheel_28k pants", crowded_pants_are_selected)
checks.finish()
