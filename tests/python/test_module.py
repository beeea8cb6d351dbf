"""The Python module hqd: shapes and dtypes, the math of the result, errors, progress, threads."""

import json
import subprocess
import threading
import time

import numpy as np
import pytest

import hqd


def closed_octahedron():
    V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    return V, F


def test_shapes_and_dtypes(genus2, genus2_result):
    V, F, _ = genus2
    r = genus2_result
    assert r.corner_uv.shape == (len(F), 3, 2) and r.corner_uv.dtype == np.float64
    assert r.corner_uv_unit.shape == (len(F), 3, 2) and r.corner_uv_unit.dtype == np.float64
    z = len(r.zero_vertices)
    assert r.zero_vertices.shape == (z,) and r.zero_vertices.dtype == np.int64
    assert r.zero_indices.shape == (z,) and r.zero_positions.shape == (z, 3)
    assert r.seam_edges.ndim == 2 and r.seam_edges.shape[1] == 2 and r.seam_edges.dtype == np.int64
    E = len(V) + len(F) - 2 + 2 * 2  # Euler: V - E + F = 2 - 2g
    assert r.edges.shape == (E, 2) and r.edge_values.shape == (E,)
    assert isinstance(r.report, dict) and r.report["mesh"]["genus"] == 2
    assert len(r.loops) == 2 and not r.automatic_loops


def test_result_math(genus2, genus2_result):
    V, F, _ = genus2
    r = genus2_result
    assert np.all(np.isfinite(r.corner_uv)) and np.all(np.isfinite(r.corner_uv_unit))
    assert r.corner_uv_unit.min() >= -1e-12 and r.corner_uv_unit.max() <= 1 + 1e-12
    assert r.zero_indices.sum() == 4 - 4 * 2  # Poincare-Hopf for the quadratic differential
    assert r.report["foliation"]["poles"] == []
    assert np.all(r.edge_values >= 0)
    # The zeros are on the seam (every cone point is a vertex of the cut).
    seam_vertices = set(r.seam_edges.ravel().tolist())
    assert set(r.zero_vertices.tolist()) <= seam_vertices
    # Across every edge off the seam, both triangles give each endpoint the same UV.
    seam = {tuple(sorted(e)) for e in r.seam_edges.tolist()}
    corners = {}
    for f, tri in enumerate(F.tolist()):
        for i in range(3):
            a, b = tri[i], tri[(i + 1) % 3]
            corners.setdefault(tuple(sorted((a, b))), []).append(
                {a: r.corner_uv[f, i], b: r.corner_uv[f, (i + 1) % 3]})
    checked = 0
    for e, sides in corners.items():
        assert len(sides) == 2
        if e in seam:
            continue
        for v in e:
            assert np.array_equal(sides[0][v], sides[1][v]), (e, v)
        checked += 1
    assert checked == len(corners) - len(seam) > 0
    # The report's flip count is the number of triangles with a negative UV area.
    d1 = r.corner_uv[:, 1] - r.corner_uv[:, 0]
    d2 = r.corner_uv[:, 2] - r.corner_uv[:, 0]
    signed = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    assert int((signed < 0).sum()) == r.report["uv"]["flipped_faces"] < 0.01 * len(F)
    # Exactly seamless: the transitions hold to rounding (relative to the UV box).
    assert r.report["uv"]["seam_transition_error_max"] < 1e-12
    # Cone angles from the UVs alone: the signed angles around a vertex add up to (2 - index) pi
    # at a zero (3 pi simple, 4 pi double) and 2 pi elsewhere, less 2 pi for each flipped face
    # that takes its deficit there (a flipped face's angles add up to -pi).
    angle_sum = np.zeros(len(V))
    flipped_at = np.zeros(len(V), int)
    for i in range(3):
        a = r.corner_uv[:, (i + 1) % 3] - r.corner_uv[:, i]
        b = r.corner_uv[:, (i + 2) % 3] - r.corner_uv[:, i]
        ang = np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], (a * b).sum(axis=1))
        np.add.at(angle_sum, F[:, i], ang)
        np.add.at(flipped_at, F[:, i], (signed < 0).astype(int))
    index = np.zeros(len(V), int)
    np.add.at(index, r.zero_vertices, r.zero_indices)
    turns = ((2 - index) * np.pi - angle_sum) / (2 * np.pi)
    assert np.allclose(turns, np.round(turns), atol=1e-6)
    short = np.round(turns).astype(int)
    assert short.min() >= 0 and np.all(short <= flipped_at)
    assert short.sum() == r.report["uv"]["flipped_faces"]


def test_automatic_loops_or_fewer_on_a_complete_system(genus2):
    """Where the search completes, the lenient call gives the same loops and no shortfall (the
    stuck case, wheel_28k, is AutoLoops.StuckPantsGiveTheLoopsFound in C++)."""
    V, F, _ = genus2
    for mode in ("handles", "pants"):
        loops, shortfall = hqd.automatic_loops_or_fewer(V, F, mode)
        assert shortfall == "" and loops == hqd.automatic_loops(V, F, mode)
    with pytest.raises(hqd.InvalidInput, match="loop mode must be"):
        hqd.automatic_loops_or_fewer(V, F, "pant")


def test_matches_the_command_line_tool(tmp_path, cli):
    """The binding adds nothing: the CLI on the same mesh and loops writes the same UVs and zeros."""
    V, F = hqd.generate_surface(2, 12)
    V = V.astype(np.float32).astype(np.float64)  # OpenMesh's OBJ reader parses single precision
    loops = hqd.automatic_loops(V, F)
    r = hqd.parameterize(V, F, loops, tolerance=1e-6)
    obj, lp, rep = tmp_path / "m.obj", tmp_path / "loops.json", tmp_path / "r.json"
    with open(obj, "w") as f:
        for p in V:
            f.write("v %.17g %.17g %.17g\n" % tuple(p))
        for t in F:
            f.write("f %d %d %d\n" % tuple(t + 1))
    lp.write_text(json.dumps({"loops": [{"vertices": l, "weight": 1.0} for l in loops]}))
    out = tmp_path / "out.obj"
    subprocess.run([cli, "param", str(obj), "--loops", str(lp), "--tol", "1e-6", "--out", str(out),
                    "--report", str(rep), "--quiet"], check=True, capture_output=True)
    report = json.loads(rep.read_text())
    assert report["foliation"]["energy"] == pytest.approx(r.report["foliation"]["energy"], rel=1e-12)
    assert [z["output_vertex"] for z in report["uv"]["zeros"]] == r.zero_vertices.tolist()
    vt, faces = [], []
    for line in out.read_text().splitlines():
        p = line.split()
        if p and p[0] == "vt":
            vt.append([float(p[1]), float(p[2])])
        elif p and p[0] == "f":
            faces.append({int(c.split("/")[0]) - 1: int(c.split("/")[1]) - 1 for c in p[1:]})
    assert len(faces) == len(F)
    vt = np.array(vt)
    uv = np.array([[vt[faces[f][v]] for v in tri] for f, tri in enumerate(F.tolist())])
    assert np.abs(uv - r.corner_uv_unit).max() < 1e-12


def test_both_solvers_and_both_v_methods_agree(genus2):
    """fast and whitehead reach the same foliation; dual v runs on the same input."""
    V, F, loops = genus2
    a = hqd.parameterize(V, F, loops, tolerance=1e-9, solver="fast")
    b = hqd.parameterize(V, F, loops, tolerance=1e-9, solver="whitehead")
    assert a.report["foliation"]["energy"] == pytest.approx(b.report["foliation"]["energy"], rel=1e-8)
    assert np.abs(a.edge_values - b.edge_values).max() < 1e-5 * a.edge_values.max()
    d = hqd.parameterize(V, F, loops, tolerance=1e-9, v_method="dual")
    assert d.report["uv"]["v_method"] == "dual" and np.all(np.isfinite(d.corner_uv))
    assert d.zero_indices.sum() == -4


def test_coarse_to_fine_is_the_same_foliation_and_can_be_turned_off():
    """make_torus(48, 20) is the 1-to-4 split of the 24 x 10 grid: the default starts on it."""
    V, F = hqd.make_torus(48, 20)
    a = hqd.parameterize(V, F, tolerance=1e-10)
    b = hqd.parameterize(V, F, tolerance=1e-10, coarse_to_fine="off")
    assert a.report["foliation"]["coarse_levels"] == 1 and b.report["foliation"]["coarse_levels"] == 0
    assert a.report["foliation"]["energy"] == pytest.approx(b.report["foliation"]["energy"], rel=1e-8)
    assert np.abs(a.edge_values - b.edge_values).max() < 1e-6 * b.edge_values.max()
    with pytest.raises(hqd.InvalidInput, match="coarse_to_fine must be 'auto', 'subdivision' or 'off'"):
        hqd.parameterize(V, F, coarse_to_fine="yes")


def test_coarse_to_fine_subdivision_keeps_only_the_split_route():
    """make_torus(75, 33) is no split: the default coarsens it intrinsically, 'subdivision' does not,
    and on a torus both reach the one harmonic foliation of the class."""
    V, F = hqd.make_torus(75, 33)
    a = hqd.parameterize(V, F, tolerance=1e-10)
    b = hqd.parameterize(V, F, tolerance=1e-10, coarse_to_fine="subdivision")
    assert a.report["foliation"]["coarse_levels"] >= 1 and b.report["foliation"]["coarse_levels"] == 0
    assert a.report["foliation"]["coarse_redone"] is False
    assert a.report["foliation"]["energy"] == pytest.approx(b.report["foliation"]["energy"], rel=1e-8)
    assert np.abs(a.edge_values - b.edge_values).max() < 1e-6 * b.edge_values.max()


def test_uncut_edges_stay_off_the_seam():
    """Diagonals a caller added (here: every other edge of a torus grid's quads) are not cut."""
    V, F = hqd.make_torus(24, 10)
    diagonals = [(min(t[0], t[2]), max(t[0], t[2])) for t in F.tolist()[0::2]]
    r = hqd.parameterize(V, F, uncut_edges=diagonals)
    seam = {tuple(sorted(e)) for e in r.seam_edges.tolist()}
    assert seam and not (seam & set(diagonals))
    assert not any("uncut" in w for w in r.warnings)


def test_automatic_loops_when_none_given():
    V, F = hqd.make_torus(24, 10)
    r = hqd.parameterize(V, F)
    assert r.automatic_loops and len(r.loops) == 1
    assert r.report["loops_source"] == "auto:handles"
    assert len(r.zero_vertices) == 0  # genus 1: no zeros, the flat torus
    assert r.report["uv"]["flipped_faces"] == 0


def test_auto_loops_by_name_as_on_the_command_line():
    V, F = hqd.generate_surface(2, 8)
    r = hqd.parameterize(V, F, "auto:tunnels")
    assert r.automatic_loops and r.report["loops_source"] == "auto:tunnels"
    assert hqd.parameterize(V, F, "auto").report["loops_source"] == "auto:handles"
    with pytest.raises(hqd.InvalidInput, match="'auto\\[:MODE\\]', got 'automatic'"):
        hqd.parameterize(V, F, "automatic")
    with pytest.raises(hqd.InvalidInput, match="loop mode"):
        hqd.parameterize(V, F, "auto:best")
    with pytest.raises(TypeError, match="loop 0: vertex must be an integer, got str"):
        hqd.parameterize(V, F, [["a", "b", "c"]])


def test_weights_scale_the_foliation():
    V, F = hqd.make_torus(24, 10)
    loop = [i * 10 for i in range(24)]  # j = 0: a longitude (vertex i * nv + j)
    r1 = hqd.parameterize(V, F, [loop], [1.0], tolerance=1e-9)
    r3 = hqd.parameterize(V, F, [loop], [3.0], tolerance=1e-9)
    # The harmonic foliation is linear in the weights (to the diffusion's tolerance).
    assert r3.report["foliation"]["energy"] == pytest.approx(9.0 * r1.report["foliation"]["energy"], rel=1e-6)
    assert np.abs(r3.edge_values - 3.0 * r1.edge_values).max() < 1e-5 * r3.edge_values.max()


@pytest.mark.parametrize("make, kind, words", [
    (lambda: (np.zeros((4, 2)), [[0, 1, 2]]), hqd.InvalidInput, "shape (V, 3)"),
    (lambda: (np.zeros((4, 3)), np.zeros((2, 3)) + 0.5), hqd.InvalidInput, "integers"),
    (lambda: (np.zeros((3, 3)), [[0, 1, 7]]), hqd.InvalidInput, "refers to vertex 7"),
    (lambda: (np.array([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]]), [[0, 1, 2]]), hqd.InvalidInput, "non-finite"),
    (lambda: closed_octahedron(), hqd.TopologyError, "genus 0"),
    (lambda: (hqd.generate_surface(2, 8)[0] * 1e150, hqd.generate_surface(2, 8)[1]), hqd.InvalidInput,
     "the mesh's coordinates reach 2.27e+150; scale it below 1e100"),
    (lambda: (hqd.generate_surface(2, 8)[0] * 1e-150, hqd.generate_surface(2, 8)[1]), hqd.InvalidInput,
     "the mesh spans only 4.55e-150; scale it above 1e-100"),
    (lambda: (closed_octahedron()[0], closed_octahedron()[1][:-1]), hqd.TopologyError, "open"),
])
def test_bad_meshes_raise_named_errors(make, kind, words):
    V, F = make()
    with pytest.raises(kind) as e:
        hqd.parameterize(V, F)
    assert words in str(e.value)
    assert "\n" not in str(e.value)
    assert isinstance(e.value, hqd.Error) and isinstance(e.value, ValueError)


def test_bad_loops_raise_named_errors(genus2):
    V, F, loops = genus2
    with pytest.raises(hqd.InvalidInput, match="refers to vertex"):
        hqd.parameterize(V, F, [[0, 1, len(V) + 5]])
    with pytest.raises(hqd.InvalidInput, match="weights"):
        hqd.parameterize(V, F, loops, [1.0])
    with pytest.raises(hqd.Error):  # not joined by edges / not a loop
        hqd.parameterize(V, F, [[0, len(V) // 2, len(V) - 1]])
    with pytest.raises(hqd.TopologyError):  # the same loop twice: not disjoint
        hqd.parameterize(V, F, [loops[0], loops[0]])
    with pytest.raises(hqd.InvalidInput, match="v_method"):
        hqd.parameterize(V, F, loops, v_method="nope")
    with pytest.raises(hqd.InvalidInput, match="loop mode"):
        hqd.parameterize(V, F, auto_mode="nope")
    with pytest.raises(hqd.InvalidInput, match="solver"):
        hqd.parameterize(V, F, loops, solver="nope")
    with pytest.raises(hqd.InvalidInput, match="triangulation"):
        hqd.parameterize(V, F, loops, triangulation="nope")
    with pytest.raises(hqd.InvalidInput, match="poles must be 'cones' or 'error'"):
        hqd.parameterize(V, F, loops, poles="keep")


def test_arguments_are_checked_not_coerced(genus2):
    """Each wrong argument is one line naming it; no value is changed silently (a vertex 0.9
    used to become vertex 0, a move cap 2999.9 became 2999)."""
    V, F, loops = genus2
    bad = [
        (dict(loops=[[v + 0.9 for v in loops[0]]]), TypeError, "loop 0: vertex must be an integer, got"),
        (dict(loops=[[True] + loops[0][1:]]), TypeError, "loop 0: vertex must be an integer, got bool"),
        (dict(loops=[[2 ** 63] + loops[0][1:]]), TypeError, "loop 0: vertex = 9223372036854775808 does not fit in 32 bits"),
        (dict(loops=[5]), TypeError, "loop 0 must be a sequence, got int"),
        (dict(loops=loops, weights=["a", 1.0]), TypeError, "weight 0 must be a number, got str"),
        (dict(loops=loops[:1], weights=1.0), TypeError, "weights must be a sequence, got float"),
        (dict(loops=loops[:1], weights=[1e300]), hqd.InvalidInput, "loop 0: weight 1e+300 is outside"),
        (dict(uncut_edges=[[0, 1, 2]]), hqd.InvalidInput, "uncut_edges must be vertex pairs, (K, 2); uncut edge 0 has 3"),
        (dict(uncut_edges=[[0.7, 1.2]]), TypeError, "uncut edge 0: vertex must be an integer, got 0.7"),
        (dict(uncut_edges=5), TypeError, "uncut_edges must be a sequence, got int"),
        (dict(max_moves=2999.9), TypeError, "max_moves must be an integer, got float"),
        (dict(tolerance="1e-7"), TypeError, "tolerance must be a number, got str"),
        (dict(auto_mode=None), TypeError, "auto_mode must be a str, got NoneType"),
        (dict(progress=3), TypeError, "progress must be callable, got int"),
    ]
    for kwargs, kind, words in bad:
        with pytest.raises(kind) as e:
            hqd.parameterize(V, F, **kwargs)
        assert words in str(e.value) and "\n" not in str(e.value), (kwargs, str(e.value)[:300])
    with pytest.raises(TypeError, match="mode must be a str"):
        hqd.automatic_loops(V, F, None)
    # Integral floats (a float array's 5.0) are the same vertices.
    as_floats = hqd.parameterize(V, F, [np.asarray(c, dtype=np.float64) for c in loops], tolerance=1e-6)
    assert as_floats.loops == hqd.parameterize(V, F, loops, tolerance=1e-6).loops


def test_the_move_cap_bounds_the_moves_in_all(genus2):
    V, F, loops = genus2
    for cap in (1, 100, 500):
        with pytest.raises(hqd.SolverError, match=r"stopped at the move cap \(%d moves" % cap):
            hqd.parameterize(V, F, loops, max_moves=cap, coarse_to_fine="off")


def test_a_result_prints_as_a_summary(genus2_result):
    text = repr(genus2_result)
    assert text.startswith("hqd.Result(") and "\n" not in text and len(text) < 200, text
    assert "zeros of index sum -4" in text


def test_poles_error_is_passed_through_and_changes_nothing_without_poles(genus2, genus2_result):
    # The diffusion leaves no pole here, so refusing poles gives the same map; the option
    # reaches the library on both bindings (ctypes sends it only when it is not the default).
    V, F, loops = genus2
    strict = hqd.parameterize(V, F, loops, tolerance=1e-6, poles="error")
    assert np.array_equal(strict.corner_uv, genus2_result.corner_uv)
    assert np.array_equal(strict.zero_indices, genus2_result.zero_indices)
    assert (genus2_result.zero_indices < 0).all()


def test_solver_error_when_the_diffusion_is_cut_short(genus2):
    V, F, loops = genus2
    with pytest.raises(hqd.SolverError, match="poles remain") as e:
        hqd.parameterize(V, F, loops, max_moves=10)
    assert isinstance(e.value, RuntimeError)
    # One line that says where the poles are (input vertex ids), so loops can be moved off them.
    message = str(e.value)
    assert "\n" not in message and "at vertices " in message
    shown = message.split("at vertices ")[1].split(" and ")[0].split(")")[0].split(";")[0]
    assert all(0 <= int(v) < len(V) for v in shown.split(", "))


def test_progress_reports_stages_and_cancels(genus2):
    V, F, loops = genus2
    seen = []
    hqd.parameterize(V, F, loops, tolerance=1e-5, progress=lambda s, f: seen.append((s, f)))
    stages = [s for s, _ in seen]
    assert "stage3" in stages and stages[-1] == "natural coordinates"
    assert all(0.0 <= f <= 1.0 for _, f in seen)

    calls = []

    def stop_after_three(stage, fraction):
        calls.append(stage)
        return len(calls) < 3

    with pytest.raises(hqd.Cancelled, match="cancelled"):
        hqd.parameterize(V, F, loops, solver="whitehead", progress=stop_after_three)
    assert len(calls) == 3


def test_exception_in_callback_propagates(genus2):
    V, F, loops = genus2

    def broken(stage, fraction):
        raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError, match="from the callback"):
        hqd.parameterize(V, F, loops, progress=broken)

    # Unchanged: its own cause stays.
    def chained(stage, fraction):
        raise ValueError("outer") from KeyError("inner")

    with pytest.raises(ValueError) as info:
        hqd.parameterize(V, F, loops, progress=chained)
    assert isinstance(info.value.__cause__, KeyError)


def test_ctrl_c_cancels_and_raises_keyboard_interrupt(genus2):
    """SIGINT during a solve stops it at the next progress call and raises KeyboardInterrupt,
    with a callback or without one."""
    import os
    import signal
    V, F, loops = genus2
    for progress in (None, lambda stage, fraction: None):
        timer = threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT))
        start = time.perf_counter()
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            hqd.parameterize(V, F, loops, tolerance=1e-9, solver="whitehead", progress=progress)  # > 1 s
        assert time.perf_counter() - start < 1.0
        timer.join()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_gil_is_released_during_the_solve(genus2):
    """A second Python thread keeps running while parameterize works."""
    V, F, loops = genus2
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=ticker)
    t.start()
    try:
        time.sleep(0.05)
        start = time.perf_counter()
        hqd.parameterize(V, F, loops, tolerance=1e-7, solver="whitehead")  # the slow one: > 0.1 s
        end = time.perf_counter()
    finally:
        stop.set()
        t.join()
    during = [x for x in ticks if start < x < end]
    # With the GIL held for the whole call, the ticker would not run at all in between.
    assert end - start > 0.1
    assert len(during) > 10 * (end - start)


def test_solve_in_a_worker_thread_with_cancel_flag(genus2):
    """The add-on's pattern: solve in a worker, poll from the main thread, cancel by a flag."""
    V, F, loops = genus2
    cancel = threading.Event()
    started = threading.Event()
    outcome = {}

    def progress(stage, fraction):
        # The first call waits for the main thread's flag, so the cancel always lands mid-solve.
        if not started.is_set():
            started.set()
            cancel.wait(timeout=30)
        return not cancel.is_set()

    def work():
        try:
            hqd.parameterize(V, F, loops, solver="whitehead", progress=progress)
            outcome["r"] = "finished"
        except hqd.Cancelled:
            outcome["r"] = "cancelled"

    w = threading.Thread(target=work)
    w.start()
    assert started.wait(timeout=60), "the progress callback was never called"
    cancel.set()
    w.join(timeout=60)
    assert not w.is_alive()
    assert outcome["r"] == "cancelled"


def test_check_mesh_and_generators():
    V, F = hqd.generate_surface(3, 8)
    report = hqd.check_mesh(V, F)
    assert report["genus"] == 3 and report["boundary_edges"] == 0
    V, F = hqd.make_torus(8, 5)
    assert V.shape == (40, 3) and F.shape == (80, 3)
    with pytest.raises(hqd.InvalidInput):
        hqd.generate_surface(0, 8)


def test_backend_is_the_one_asked_for():
    import os
    want = "ctypes" if os.environ.get("HQD_BACKEND") == "ctypes" else "pybind11"
    assert hqd.BACKEND == want
    assert issubclass(hqd.InvalidInput, hqd.Error) and issubclass(hqd.InvalidInput, ValueError)
    assert issubclass(hqd.SolverError, RuntimeError) and issubclass(hqd.Cancelled, hqd.Error)


def test_both_bindings_give_the_same_result(genus2):
    """The compiled module and the C ABI (ctypes) return identical arrays, loops and report."""
    import importlib
    try:
        pb = importlib.import_module("hqd._native")
    except ImportError:
        pytest.skip("the compiled module does not load on this Python")
    cb = importlib.import_module("hqd._cnative")
    V, F, loops = genus2
    assert pb.automatic_loops(V, F, "pants") == cb.automatic_loops(V, F, "pants")
    assert pb.automatic_loops(V, F, "pants", True) == cb.automatic_loops(V, F, "pants", True)
    # Inputs that need converting first: float32, int32, Fortran order, lists.
    for v, f in ((V.astype(np.float32), F.astype(np.int32)), (np.asfortranarray(V), np.asfortranarray(F)),
                 (V.tolist(), F.tolist())):
        assert json.loads(pb.check_mesh(v, f)) == json.loads(cb.check_mesh(v, f)) == json.loads(pb.check_mesh(V, F))
        assert pb.automatic_loops(v, f) == cb.automatic_loops(v, f)
    for a, b in zip(pb.generate_surface(3, 6), cb.generate_surface(3, 6)):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    for a, b in zip(pb.make_torus(8, 5, 1.0, 0.3), cb.make_torus(8, 5, 1.0, 0.3)):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    args = dict(auto_mode="handles", v_method="lsq", diffusion="three-step", tolerance=1e-6, max_moves=0,
                uncut_edges=None, triangulation="auto", solver="fast")
    stages = {"pybind11": [], "ctypes": []}
    p = pb.parameterize(V, F, loops, [1.0, 2.0], progress=lambda s, f: stages["pybind11"].append(s), **args)
    c = cb.parameterize(V, F, loops, [1.0, 2.0], progress=lambda s, f: stages["ctypes"].append(s), **args)
    assert set(p) == set(c)
    for key in p:
        if isinstance(p[key], np.ndarray):
            assert p[key].dtype == c[key].dtype and p[key].shape == c[key].shape, key
            assert np.array_equal(p[key], c[key]), key
        elif key == "report_json":
            a, b = json.loads(p[key]), json.loads(c[key])
            for r in (a, b):
                r.pop("timings_s", None)
                for s in r["foliation"]["stages"]:
                    s.pop("seconds")
                r.pop("seconds_total", None)
            assert a == b
        else:
            assert p[key] == c[key], key
    assert stages["pybind11"] == stages["ctypes"] and stages["ctypes"]
    # The same errors, with the same messages.
    for call in (lambda m: m.parameterize(V[:, :2], F, **args),
                 lambda m: m.parameterize(V, F, [[0, 1, 2]], [1.0, 2.0], **args),
                 lambda m: m.parameterize(V, F, [[]], None, **args),
                 lambda m: m.parameterize(V, F, loops, **dict(args, solver="quick")),
                 lambda m: m.parameterize(V, F, loops, **dict(args, tolerance=float("inf"))),
                 lambda m: m.parameterize(V, F, loops, **dict(args, tolerance=float("nan"))),
                 lambda m: m.automatic_loops(V, F, "pant"),
                 lambda m: m.make_torus(2, 5, 1.0, 0.3)):
        with pytest.raises(Exception) as ep:
            call(pb)
        with pytest.raises(Exception) as ec:
            call(cb)
        assert type(ep.value).__name__ == type(ec.value).__name__ and str(ep.value) == str(ec.value)
    for m in (pb, cb):   # (pybind11 cuts its message at the NUL)
        with pytest.raises(m.InvalidInput, match="loop mode must be"):
            m.automatic_loops(V, F, "handles\0x")
    # Wrong argument types: TypeError from both (the messages are each binding's own).
    for call in (lambda m: m.parameterize(V, F, loops, **dict(args, auto_mode=None)),
                 lambda m: m.parameterize(V, F, loops, **dict(args, max_moves=2 ** 70)),
                 lambda m: m.automatic_loops(V, F, None),
                 lambda m: m.make_torus(2 ** 32 + 8, 5, 1.0, 0.3),
                 lambda m: m.generate_surface(2.5, 8)):
        for m in (pb, cb):
            with pytest.raises(TypeError):
                call(m)


def test_a_package_that_cannot_load_says_why(tmp_path):
    """Without the compiled module and with a broken libhqd_c.so, importing hqd raises one
    ImportError that names both."""
    import os
    import shutil
    import sys
    src = os.path.dirname(hqd.__file__)
    dst = tmp_path / "hqd"
    dst.mkdir()
    for name in ("__init__.py", "_args.py", "_cnative.py"):
        shutil.copy(os.path.join(src, name), dst / name)
    (dst / "libhqd_c.so").write_bytes(b"not a library")
    code = ("import sys; sys.path.insert(0, %r)\n"
            "try:\n    import hqd\nexcept ImportError as ex:\n    print('IMPORTERROR', ex)\n" % str(tmp_path))
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "HQD_BACKEND")}
    out = subprocess.run([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True, timeout=60).stdout
    assert "IMPORTERROR" in out, out
    assert "compiled module does not load" in out and "libhqd_c.so does not load" in out, out
