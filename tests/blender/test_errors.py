# Error paths: each gives an ERROR report naming the problem, returns CANCELLED, and leaves
# the mesh exactly as it was (positions, topology, selection, seams, UV maps and their data,
# vertex groups and weights, attributes, materials).

import os
import sys
import types

import bmesh
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

addon = common.load_addon()
hqd = addon.native.module
checks = common.Checks()


def expect_error(obj, fragments, **options):
    """Runs the operator in edit mode; the error must contain one of `fragments`."""
    common.edit_mode(obj)
    before = common.snapshot(obj)
    ret, err = common.run_operator(**options)
    assert ret == {'CANCELLED'}, "expected an error, got %s" % ret
    assert err is not None and any(f in err for f in fragments), "unexpected message: %r" % err
    last = addon.operators.LAST_RUN[obj.name]
    assert not last["ok"]
    common.assert_same(before, common.snapshot(obj))
    assert obj.mode == 'EDIT'
    print("   reported: %s" % err.strip().splitlines()[-1])


def decorate(obj):
    """Existing data the operator must not touch: a UV map, a group, an attribute, seams."""
    common.object_mode()
    me = obj.data
    if not me.uv_layers:
        me.uv_layers.new(name="UVMap")
    g = obj.vertex_groups.new(name="keep")
    g.add([0, 1], 0.5, 'REPLACE')
    a = me.attributes.new("keep_edges", 'FLOAT', 'EDGE')
    a.data.foreach_set("value", np.arange(len(me.edges), dtype=np.float32))
    me.edges[0].use_seam = True
    return obj


def fresh(make):
    common.clear_scene()
    return decorate(make())


def torus():
    return common.quad_torus(24, 8)


def genus0_cube():
    common.clear_scene()
    bpy.ops.mesh.primitive_cube_add()
    obj = decorate(bpy.context.active_object)
    common.edit_mode(obj)
    bpy.ops.mesh.select_all(action='DESELECT')
    expect_error(obj, ["genus 0"])


def genus0_sphere():
    common.clear_scene()
    bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8)
    obj = decorate(bpy.context.active_object)
    common.edit_mode(obj)
    bpy.ops.mesh.select_all(action='DESELECT')
    expect_error(obj, ["genus 0"])


def open_grid():
    common.clear_scene()
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=6, y_subdivisions=6)
    obj = decorate(bpy.context.active_object)
    common.edit_mode(obj)
    bpy.ops.mesh.select_all(action='DESELECT')
    expect_error(obj, ["open", "boundary"])


def torus_with_hole():
    obj = fresh(torus)
    me = obj.data
    bm = bmesh.new()
    bm.from_mesh(me)
    bm.faces.ensure_lookup_table()
    bmesh.ops.delete(bm, geom=[bm.faces[5]], context='FACES_ONLY')
    bm.to_mesh(me)
    bm.free()
    common.edit_mode(obj)
    bpy.ops.mesh.select_all(action='DESELECT')
    expect_error(obj, ["open", "boundary"])


def edited_torus(edit):
    """A fresh torus changed by edit(bm), in Edit Mode with nothing selected."""
    obj = fresh(torus)
    common.object_mode()
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    edit(bm)
    bm.to_mesh(obj.data)
    bm.free()
    common.edit_mode(obj)
    bpy.ops.mesh.select_all(action='DESELECT')
    return obj


def blender_fixes():
    """Meshes the library refuses where Blender has the fix: the message names it."""
    def second_copy(bm):  # two tori in one mesh: two components
        dup = bmesh.ops.duplicate(bm, geom=bm.verts[:] + bm.edges[:] + bm.faces[:])
        bmesh.ops.translate(bm, vec=(5.0, 0.0, 0.0),
                            verts=[g for g in dup["geom"] if isinstance(g, bmesh.types.BMVert)])

    def turn_one_face(bm):  # not consistently oriented
        bm.faces.ensure_lookup_table()
        bmesh.ops.reverse_faces(bm, faces=[bm.faces[3]])

    def keep_half(bm):  # with a Mirror modifier, the mesh without its modifiers is open
        bmesh.ops.delete(bm, geom=[v for v in bm.verts if v.co.x < -1e-6], context='VERTS')

    expect_error(edited_torus(second_copy), ["By Loose Parts"])
    expect_error(edited_torus(turn_one_face), ["Recalculate Outside"])
    obj = edited_torus(keep_half)
    common.object_mode()
    obj.modifiers.new("Mirror", 'MIRROR')
    expect_error(obj, ["apply the Mirror modifier first"])


def ring(obj, axis_major):
    """Vertex cycle of one ring of the torus: a meridian (minor circle) or a parallel."""
    me = obj.data
    co = np.array([v.co for v in me.vertices])
    if axis_major:   # parallel: the outermost ring (largest radius in xy)
        r = np.hypot(co[:, 0], co[:, 1])
        pick = np.flatnonzero(np.isclose(r, r.max(), atol=1e-4))
    else:            # meridian: the vertices in the half plane y ~ 0, x > 0
        pick = np.flatnonzero(np.isclose(co[:, 1], 0.0, atol=1e-4) & (co[:, 0] > 0))
    pick = set(pick.tolist())
    adj = {v: [] for v in pick}
    for e in me.edges:
        a, b = e.vertices
        if a in pick and b in pick:
            adj[a].append(b)
            adj[b].append(a)
    start = min(pick)
    cycle, prev, cur = [start], None, start
    while True:
        nxt = [x for x in adj[cur] if x != prev][0]
        if nxt == start:
            break
        cycle.append(nxt)
        prev, cur = cur, nxt
    assert len(cycle) == len(pick), (len(cycle), len(pick))
    return cycle


def open_path():
    obj = fresh(torus)
    cycle = ring(obj, axis_major=False)
    mask = common.edge_mask_of_cycles(obj, [cycle])
    # Drop one edge of the ring: an open path.
    drop = common.edge_mask_of_cycles(obj, [cycle[:2]])
    common.set_edge_selection(obj, mask & ~drop)
    expect_error(obj, ["not closed loops"])


def crossing_loops():
    obj = fresh(torus)
    mask = common.edge_mask_of_cycles(obj, [ring(obj, False), ring(obj, True)])
    common.set_edge_selection(obj, mask)
    expect_error(obj, ["cross or touch"])


def everything_selected():
    obj = fresh(torus)
    common.edit_mode(obj)
    bpy.ops.mesh.select_all(action='SELECT')
    expect_error(obj, ["cross or touch"])


def library_loop_errors():
    # Two disjoint meridians on a torus (genus 1 admits one loop) and a contractible loop
    # around one vertex: the library's own loop checks.
    obj = fresh(torus)
    me = obj.data
    m1 = ring(obj, False)
    co = np.array([v.co for v in me.vertices])
    # A second meridian: rotate the first by 90 degrees about z.
    rot = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    tree = {tuple(np.round(c, 4)): i for i, c in enumerate(co)}
    m2 = [tree[tuple(np.round(rot @ co[v], 4))] for v in m1]
    common.set_edge_selection(obj, common.edge_mask_of_cycles(obj, [m1, m2]))
    expect_error(obj, ["loop"])
    face = me.polygons[3]
    common.set_edge_selection(obj, common.edge_mask_of_cycles(obj, [list(face.vertices)]))
    expect_error(obj, ["loop", "contractible"])


def seams_with_mark_seams():
    """Loops read from the seams, and Mark Seams would replace those seams with the cut."""
    obj = fresh(torus)
    mask = common.edge_mask_of_cycles(obj, [ring(obj, False)])
    common.object_mode()
    obj.data.edges.foreach_set("use_seam", mask)
    expect_error(obj, ["Mark Seams would replace the seams"], loop_source='SEAMS', mark_seams=True)


def object_mode_selection():
    """In Object Mode the Edit Mode selection is not on screen: one that is not loops is not an
    error for Parameterize (automatic loops, with a warning), but is for Refresh Loops, which
    says where it comes from."""
    obj = fresh(torus)
    cycle = ring(obj, axis_major=False)
    drop = common.edge_mask_of_cycles(obj, [cycle[:2]])
    common.set_edge_selection(obj, common.edge_mask_of_cycles(obj, [cycle]) & ~drop)
    common.object_mode()
    before = common.snapshot(obj)
    try:
        bpy.ops.hqd.refresh_loops()
    except RuntimeError as ex:
        err = str(ex)
    else:
        raise AssertionError("Refresh Loops accepted an open path")
    assert "not closed loops" in err and "Tab to see it" in err, err
    common.assert_same(before, common.snapshot(obj))
    print("   reported: %s" % err.strip().splitlines()[-1])
    ret, err = common.run_operator()
    assert ret == {'FINISHED'}, err
    last = addon.operators.LAST_RUN[obj.name]
    assert last["ok"] and last["loop_source"] == "automatic", last
    assert obj.mode == 'OBJECT'


def uv_layer_full():
    obj = fresh(torus)
    me = obj.data
    while len(me.uv_layers) < 8:
        me.uv_layers.new(name="extra%d" % len(me.uv_layers))
    common.edit_mode(obj)
    bpy.ops.mesh.select_all(action='DESELECT')
    expect_error(obj, ["8 UV maps"])


def existing_uv_name():
    obj = fresh(torus)
    common.edit_mode(obj)
    bpy.ops.mesh.select_all(action='DESELECT')
    expect_error(obj, ["already has a UV map"], uv_name="UVMap")


def non_finite_results_are_refused():
    """The bridge checks the library's arrays with numpy before anything is written."""
    obj = fresh(torus)
    me = obj.data
    arrays = addon.meshdata.MeshArrays(me)
    tri = addon.meshdata.triangulate(arrays)
    si = addon.meshdata.SolverInput(arrays, tri)
    real = hqd.parameterize(si.vertices, si.triangles, uncut_edges=si.uncut_edges)
    for field in ("corner_uv_unit", "edge_values"):
        bad = types.SimpleNamespace(**{k: getattr(real, k) for k in
                                       ("corner_uv_unit", "zero_vertices", "zero_indices", "edges",
                                        "edge_values", "seam_edges")})
        arr = np.array(getattr(bad, field), dtype=np.float64)
        arr.reshape(-1)[7] = np.nan
        setattr(bad, field, arr)
        try:
            addon.meshdata.MeshOutput(arrays, tri, si, bad, mark_seams=False)
        except ValueError as ex:
            assert "non-finite" in str(ex)
        else:
            raise AssertionError("NaN in %s was accepted" % field)


def poles_get_their_own_group():
    """Cone points of index +1 (poles the diffusion left, made cone points by the library) go
    to HQD_poles, the zeros to HQD_zeros, a pole merged with a zero (summed index 0) to neither;
    a later run without poles empties HQD_poles."""
    obj = fresh(torus)
    me = obj.data
    arrays = addon.meshdata.MeshArrays(me)
    tri = addon.meshdata.triangulate(arrays)
    si = addon.meshdata.SolverInput(arrays, tri)
    real = hqd.parameterize(si.vertices, si.triangles, uncut_edges=si.uncut_edges)
    fields = {k: getattr(real, k) for k in ("corner_uv_unit", "edges", "edge_values", "seam_edges")}
    with_pole = types.SimpleNamespace(zero_vertices=np.array([3, 5, 7, 7]), zero_indices=np.array([-1, 1, 1, -1]),
                                      **fields)
    out = addon.meshdata.MeshOutput(arrays, tri, si, with_pole, mark_seams=False)
    addon.meshdata.write_results(obj, out, "HQD")
    assert common.group_vertices(obj, "HQD_zeros") == [int(si.to_mesh[3])]
    assert common.group_vertices(obj, "HQD_poles") == [int(si.to_mesh[5])]
    none = types.SimpleNamespace(zero_vertices=np.array([3]), zero_indices=np.array([-1]), **fields)
    addon.meshdata.write_results(obj, addon.meshdata.MeshOutput(arrays, tri, si, none, mark_seams=False), "HQD")
    assert common.group_vertices(obj, "HQD_zeros") == [int(si.to_mesh[3])]
    assert common.group_vertices(obj, "HQD_poles") == []
    fresh_obj = fresh(torus)   # no poles ever: no HQD_poles group at all
    a2 = addon.meshdata.MeshArrays(fresh_obj.data)
    t2 = addon.meshdata.triangulate(a2)
    s2 = addon.meshdata.SolverInput(a2, t2)
    addon.meshdata.write_results(fresh_obj, addon.meshdata.MeshOutput(a2, t2, s2, real, mark_seams=False), "HQD")
    assert fresh_obj.vertex_groups.get("HQD_poles") is None
    assert fresh_obj.vertex_groups.get("HQD_zeros") is not None


def library_vertex_ids_become_blenders():
    """The library numbers only the vertices faces use; its messages name Blender's vertices
    (two loose vertices first shift every id by 2): warnings, solver errors, input errors."""
    src = torus()
    me = src.data
    co = [tuple(v.co) for v in me.vertices]
    faces = [tuple(p.vertices) for p in me.polygons]
    common.clear_scene()
    mesh = bpy.data.meshes.new("loose_first")
    mesh.from_pydata([(9.0, 9.0, 9.0), (-9.0, 9.0, 9.0)] + co, [],
                     [tuple(i + 2 for i in f) for f in faces])
    obj = bpy.data.objects.new("loose_first", mesh)
    bpy.context.scene.collection.objects.link(obj)
    common.activate(obj)
    arrays = addon.meshdata.MeshArrays(obj.data)
    si = addon.meshdata.SolverInput(arrays, addon.meshdata.triangulate(arrays))
    assert si.to_mesh[3] == 5 and si.to_mesh[12] == 14
    said = si.mesh_vertex_ids("2 poles (at vertices 3, 12 and 4 more) left; vertex 3; vertex 99999")
    assert said == "2 poles (at vertices 5, 14 and 4 more) left; vertex 5; vertex 99999", said
    job = types.SimpleNamespace(hqd=hqd, cancel=False, solver_input=si)
    for ex, want in ((hqd.SolverError("2 poles remain after the diffusion (at vertices 3 and 12)"),
                      "the solver failed: 2 poles remain after the diffusion (at vertices 5 and 14)"),
                     (hqd.TopologyError("loops 0 and 1 are not disjoint: both use vertex 12"),
                      "loops 0 and 1 are not disjoint: both use vertex 14")):
        job.exception = ex
        message, _ = addon.operators._error_of(job, obj)
        assert message == want, message
    # A successful run: its warnings go through the same map (none here, but the list is there).
    common.edit_mode(obj)
    bpy.ops.mesh.select_all(action='DESELECT')
    ret, err = common.run_operator(loop_source='SELECTED')
    assert ret == {'FINISHED'}, (ret, err)
    assert addon.operators.LAST_RUN[obj.name]["warnings"] == []


checks.run("genus 0: cube", genus0_cube)
checks.run("genus 0: UV sphere", genus0_sphere)
checks.run("open: grid", open_grid)
checks.run("open: torus with a face deleted", torus_with_hole)
checks.run("fixes named: components, orientation, Mirror", blender_fixes)
checks.run("selection: open path", open_path)
checks.run("selection: crossing loops", crossing_loops)
checks.run("selection: everything", everything_selected)
checks.run("library loop checks: two loops at genus 1, contractible loop", library_loop_errors)
checks.run("selection: Mark Seams with loops from the seams", seams_with_mark_seams)
checks.run("selection: invalid, in Object Mode", object_mode_selection)
checks.run("UV map limit", uv_layer_full)
checks.run("existing UV map name", existing_uv_name)
checks.run("non-finite results", non_finite_results_are_refused)
checks.run("poles: their own vertex group", poles_get_their_own_group)
checks.run("library vertex ids named as Blender's", library_vertex_ids_become_blenders)
checks.finish()
