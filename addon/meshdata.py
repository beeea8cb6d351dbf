# The bridge between Blender meshes and the arrays `hqd` takes and returns.
#
# In:  a bpy Mesh (object mode data, or edit mode data synced with Object.update_from_editmode).
# Out: vertex positions (V, 3), triangles (T, 3) with the Blender loop (corner) of each triangle
#      corner, the triangulation diagonals (passed to hqd as `uncut_edges`), the edge loops of
#      the selection; and back: UVs per Blender loop, the zeros' vertex group, the foliation per
#      edge, seams.
#
# Nothing else in the add-on knows the bpy data layout.  Bulk data moves through
# foreach_get / foreach_set and numpy; only ngons (more than 4 corners) are handled one by one.
# Reading is pure (never changes the mesh); `write_results` is the only writer and needs
# object mode (foreach_set on loop / edge data does not work in edit mode).

import math
import re

import numpy as np

ZEROS_GROUP = "HQD_zeros"
POLES_GROUP = "HQD_poles"   # cone points of angle pi where the diffusion left poles (rare)
FOLIATION_ATTRIBUTE = "HQD_foliation"
MAX_UV_LAYERS = 8   # Blender's limit on UV maps per mesh
MAX_NAME_BYTES = 63  # Blender's limit on a layer name (longer names are cut, and then never match)


class LoopError(ValueError):
    """The selected (or seam) edges are not a union of disjoint simple closed loops."""


class MeshArrays:
    """What the add-on reads from a Mesh, as numpy arrays (indices are Blender's)."""

    def __init__(self, me):
        nv, ne, nl, npoly = len(me.vertices), len(me.edges), len(me.loops), len(me.polygons)
        co = np.empty(nv * 3, dtype=np.float64)
        me.vertices.foreach_get("co", co)
        self.co = co.reshape(nv, 3)                         # (V, 3) object-space positions
        edges = np.empty(ne * 2, dtype=np.int64)
        me.edges.foreach_get("vertices", edges)
        self.edges = edges.reshape(ne, 2)                   # (E, 2) vertex pairs
        self.edge_select = _bools(me.edges, "select", ne)   # (E,)
        self.edge_seam = _bools(me.edges, "use_seam", ne)   # (E,)
        self.loop_vert = np.empty(nl, dtype=np.int64)       # (L,) vertex of each corner
        me.loops.foreach_get("vertex_index", self.loop_vert)
        self.loop_edge = np.empty(nl, dtype=np.int64)       # (L,) edge from this corner to the next
        me.loops.foreach_get("edge_index", self.loop_edge)
        self.poly_start = np.empty(npoly, dtype=np.int64)   # (P,) first corner of each polygon
        me.polygons.foreach_get("loop_start", self.poly_start)
        self.poly_total = np.empty(npoly, dtype=np.int64)   # (P,) corner count
        me.polygons.foreach_get("loop_total", self.poly_total)
        self.edge_faces = np.bincount(self.loop_edge, minlength=ne) if nl else np.zeros(ne, np.int64)

    @property
    def num_vertices(self):
        return len(self.co)

    def signature(self):
        """Counts and a checksum of the topology: detects a mesh edited while a solve runs."""
        return (len(self.co), len(self.edges), len(self.loop_vert), len(self.poly_start),
                int(np.sum(self.loop_vert * (np.arange(len(self.loop_vert)) % 7919 + 1))))


def _bools(collection, name, n):
    out = np.zeros(n, dtype=bool)
    if n:
        collection.foreach_get(name, out)
    return out


def edge_keys(pairs, nv):
    """One int64 per undirected vertex pair (order-independent)."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    lo = np.minimum(pairs[:, 0], pairs[:, 1])
    hi = np.maximum(pairs[:, 0], pairs[:, 1])
    return lo * np.int64(nv) + hi


def edge_lookup(arrays, pairs):
    """Blender edge index of each vertex pair, -1 where the pair is not a Blender edge."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if len(pairs) == 0 or len(arrays.edges) == 0:
        return np.full(len(pairs), -1, dtype=np.int64)
    keys = edge_keys(arrays.edges, arrays.num_vertices)
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]
    q = edge_keys(pairs, arrays.num_vertices)
    pos = np.clip(np.searchsorted(sorted_keys, q), 0, len(sorted_keys) - 1)
    found = sorted_keys[pos] == q
    return np.where(found, order[pos], -1)


# ------------------------------------------------------------------------------------------
# Triangulation.  Quads take their Delaunay diagonal (opposite angles summing to at most pi);
# ngons are ear-clipped in their best-fit plane, then Delaunay flips run on the diagonals
# inside the polygon.  Every corner of a triangle records the Blender loop it came from, so
# UVs go back per corner without a search.

class Triangulation:
    def __init__(self, triangles, tri_loops, tri_poly, diagonals, diagonal_poly):
        self.triangles = triangles          # (T, 3) vertex indices, oriented like their polygon
        self.tri_loops = tri_loops          # (T, 3) Blender loop index of each triangle corner
        self.tri_poly = tri_poly            # (T,) polygon of each triangle
        self.diagonals = diagonals          # (K, 2) vertex pairs added inside polygons (never cut)
        self.diagonal_poly = diagonal_poly  # (K,) polygon of each diagonal


def _angle(p, a, b):
    """Angle at p of the triangle (p, a, b), rows broadcast; robust near 0 and pi."""
    u = a - p
    v = b - p
    return np.arctan2(np.linalg.norm(np.cross(u, v), axis=-1), np.sum(u * v, axis=-1))


def triangulate(arrays):
    co, loop_vert = arrays.co, arrays.loop_vert
    start, total = arrays.poly_start, arrays.poly_total
    tri_loops, tri_poly, diagonals, diagonal_poly = [], [], [], []

    tri = np.flatnonzero(total == 3)
    if len(tri):
        tri_loops.append(start[tri, None] + np.arange(3))
        tri_poly.append(tri)

    quad = np.flatnonzero(total == 4)
    if len(quad):
        c = start[quad, None] + np.arange(4)             # (Q, 4) loops
        p = co[loop_vert[c]]                             # (Q, 4, 3)
        # Diagonal 0-2 is Delaunay when the angles at corners 1 and 3 sum to at most pi.
        # Ties (planar rectangles) keep 0-2 so the result does not depend on rounding.
        sum13 = _angle(p[:, 1], p[:, 0], p[:, 2]) + _angle(p[:, 3], p[:, 2], p[:, 0])
        use13 = sum13 > math.pi + 1e-9
        v = loop_vert[c]
        diag02 = v[:, [0, 2]]
        diag13 = v[:, [1, 3]]
        # A diagonal that is already an edge of the mesh (or another quad's diagonal) would
        # make the triangle mesh non-manifold there: take the other one.
        nv = arrays.num_vertices
        real = np.sort(edge_keys(arrays.edges, nv))
        for _ in range(2):
            chosen = np.where(use13[:, None], diag13, diag02)
            keys = edge_keys(chosen, nv)
            clash = _in_sorted(keys, real)
            uniq, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
            clash |= counts[inverse] > 1
            if not clash.any():
                break
            other = edge_keys(np.where(use13[:, None], diag02, diag13), nv)
            free = ~_in_sorted(other, real) & ~np.isin(other, keys)
            use13 = np.where(clash & free, ~use13, use13)
        a = np.stack([c[:, [0, 1, 2]], c[:, [0, 2, 3]]], axis=1)
        b = np.stack([c[:, [0, 1, 3]], c[:, [1, 2, 3]]], axis=1)
        tl = np.where(use13[:, None, None], b, a)        # (Q, 2, 3)
        tri_loops.append(tl.reshape(-1, 3))
        tri_poly.append(np.repeat(quad, 2))
        diagonals.append(np.where(use13[:, None], diag13, diag02))
        diagonal_poly.append(quad)

    for poly in np.flatnonzero(total > 4):
        s, n = int(start[poly]), int(total[poly])
        local = triangulate_polygon(co[loop_vert[s:s + n]])
        tl = s + np.asarray(local, dtype=np.int64)
        tri_loops.append(tl)
        tri_poly.append(np.full(len(tl), poly, dtype=np.int64))
        diag = set()
        for t in local:
            for i, j in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
                if (j - i) % n not in (1, n - 1):
                    diag.add((min(i, j), max(i, j)))
        if diag:
            diagonals.append(loop_vert[s + np.array(sorted(diag), dtype=np.int64)])
            diagonal_poly.append(np.full(len(diag), poly, dtype=np.int64))

    if not tri_loops:
        empty = np.zeros((0, 3), dtype=np.int64)
        return Triangulation(empty, empty, np.zeros(0, np.int64), np.zeros((0, 2), np.int64),
                             np.zeros(0, np.int64))
    tri_loops = np.concatenate(tri_loops).astype(np.int64)
    tri_poly = np.concatenate(tri_poly).astype(np.int64)
    order = np.argsort(tri_poly, kind="stable")         # triangles in polygon order
    tri_loops, tri_poly = tri_loops[order], tri_poly[order]
    if diagonals:
        diagonals = np.concatenate(diagonals).astype(np.int64).reshape(-1, 2)
        diagonal_poly = np.concatenate(diagonal_poly).astype(np.int64)
    else:
        diagonals, diagonal_poly = np.zeros((0, 2), dtype=np.int64), np.zeros(0, dtype=np.int64)
    return Triangulation(loop_vert[tri_loops], tri_loops, tri_poly, diagonals, diagonal_poly)


def _in_sorted(values, sorted_array):
    if len(sorted_array) == 0:
        return np.zeros(len(values), dtype=bool)
    pos = np.clip(np.searchsorted(sorted_array, values), 0, len(sorted_array) - 1)
    return sorted_array[pos] == values


def triangulate_polygon(points):
    """Triangles (as corner indices 0..n-1, oriented like the polygon) of one polygon.

    Ear clipping in the plane of the polygon's Newell normal, then Lawson flips of the inner
    diagonals toward Delaunay (3D angles, the ones the cotangent weights see), flipping only
    where the quad is strictly convex in the plane so every diagonal stays inside the polygon.
    A polygon whose projection is not simple falls back to a fan from corner 0 (still flipped).
    """
    pts = np.asarray(points, dtype=np.float64)
    n = len(pts)
    nrm = np.zeros(3)
    for i in range(n):
        a, b = pts[i], pts[(i + 1) % n]
        nrm += np.array([(a[1] - b[1]) * (a[2] + b[2]), (a[2] - b[2]) * (a[0] + b[0]),
                         (a[0] - b[0]) * (a[1] + b[1])])
    length = np.linalg.norm(nrm)
    if length > 0:
        nrm /= length
        axis = np.eye(3)[int(np.argmin(np.abs(nrm)))]
        u = np.cross(nrm, axis)
        u /= np.linalg.norm(u)
        w = np.cross(nrm, u)
        xy = np.stack([(pts - pts[0]) @ u, (pts - pts[0]) @ w], axis=1)
        tris = _ear_clip(xy)
    else:
        xy = None
        tris = None
    if tris is None:
        tris = [(0, i, i + 1) for i in range(1, n - 1)]
    if xy is not None:
        tris = _delaunay_flips(tris, pts, xy, n)
    return tris


def _cross2(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _ear_clip(xy):
    n = len(xy)
    idx = list(range(n))
    tris = []
    scale = max(float(np.ptp(xy[:, 0])), float(np.ptp(xy[:, 1])), 1e-300)
    eps = 1e-12 * scale * scale
    guard = 0
    while len(idx) > 3:
        m = len(idx)
        found = False
        for k in range(m):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % m]
            a, b, c = xy[i0], xy[i1], xy[i2]
            if _cross2(a, b, c) <= eps:
                continue                                    # reflex or flat corner
            inside = False
            for j in idx:
                if j in (i0, i1, i2):
                    continue
                p = xy[j]
                if (_cross2(a, b, p) >= -eps and _cross2(b, c, p) >= -eps and
                        _cross2(c, a, p) >= -eps):
                    inside = True
                    break
            if inside:
                continue
            tris.append((i0, i1, i2))
            del idx[k]
            found = True
            break
        guard += 1
        if not found or guard > 4 * n:
            return None
    tris.append((idx[0], idx[1], idx[2]))
    return tris


def _delaunay_flips(tris, pts, xy, n):
    tris = [tuple(t) for t in tris]
    boundary = {(i, (i + 1) % n) for i in range(n)}
    for _ in range(n * n):
        flipped = False
        owner = {}
        for ti, t in enumerate(tris):
            for k in range(3):
                owner[(t[k], t[(k + 1) % 3])] = (ti, t[(k + 2) % 3])
        for (a, b), (t1, c) in owner.items():
            if (a, b) in boundary or (b, a) in boundary or (b, a) not in owner:
                continue
            t2, d = owner[(b, a)]
            # Quad a, d, b, c (counter-clockwise); diagonal a-b, candidate c-d.
            opposite = float(_angle(pts[c], pts[a], pts[b]) + _angle(pts[d], pts[b], pts[a]))
            if opposite <= math.pi + 1e-9:
                continue
            if not (_cross2(xy[a], xy[d], xy[b]) > 0 and _cross2(xy[d], xy[b], xy[c]) > 0 and
                    _cross2(xy[b], xy[c], xy[a]) > 0 and _cross2(xy[c], xy[a], xy[d]) > 0):
                continue
            tris[t1] = (a, d, c)
            tris[t2] = (d, b, c)
            flipped = True
            break
        if not flipped:
            break
    return tris


# ------------------------------------------------------------------------------------------
# Edge loops of a selection.

def canonical_cycle(cycle):
    """The cycle started at its smallest vertex, heading to the smaller of its two neighbours."""
    cycle = [int(v) for v in cycle]
    k = cycle.index(min(cycle))
    c = cycle[k:] + cycle[:k]
    if len(c) > 2 and c[-1] < c[1]:
        c = [c[0]] + c[:0:-1]
    return c


def loop_key(cycle):
    """A string naming a loop independently of its start and direction."""
    return ",".join(str(v) for v in canonical_cycle(cycle))


def loops_from_edges(arrays, mask, what="selected"):
    """The closed loops made by the edges where `mask` is True, in canonical form.

    \\throw LoopError if the edges are not a union of disjoint simple closed loops along faces.
    """
    sel = np.flatnonzero(mask)
    if len(sel) == 0:
        return []
    loose = sel[arrays.edge_faces[sel] == 0]
    if len(loose):
        raise LoopError("%d of the %s edges belong to no face (e.g. edge %d); loops must run "
                        "along the surface" % (len(loose), what, loose[0]))
    pairs = arrays.edges[sel]
    nv = arrays.num_vertices
    deg = np.bincount(pairs.ravel(), minlength=nv)
    many = np.flatnonzero(deg > 2)
    if len(many):
        raise LoopError("the %s edge loops cross or touch at vertex %d (%d %s edges meet there); "
                        "select disjoint simple closed loops (deselect all for automatic loops)"
                        % (what, many[0], deg[many[0]], what))
    ends = np.flatnonzero(deg == 1)
    if len(ends):
        raise LoopError("the %s edges are not closed loops: %d open ends (e.g. vertex %d)"
                        % (what, len(ends), ends[0]))
    nbr = np.full((nv, 2), -1, dtype=np.int64)
    fill = np.zeros(nv, dtype=np.int64)
    for a, b in pairs.tolist():
        nbr[a, fill[a]] = b
        fill[a] += 1
        nbr[b, fill[b]] = a
        fill[b] += 1
    seen = np.zeros(nv, dtype=bool)
    loops = []
    for s in np.flatnonzero(deg == 2).tolist():
        if seen[s]:
            continue
        cycle = [s]
        seen[s] = True
        prev, cur = s, int(min(nbr[s]))
        while cur != s:
            cycle.append(cur)
            seen[cur] = True
            a, b = nbr[cur]
            nxt = int(b) if a == prev else int(a)
            prev, cur = cur, nxt
        loops.append(canonical_cycle(cycle))
    return loops


def loop_edge_mask(arrays, loops):
    """Edge mask of the Blender edges along the given vertex cycles.

    \\throw LoopError if a step of a cycle is not an edge of the mesh.
    """
    mask = np.zeros(len(arrays.edges), dtype=bool)
    for n, cycle in enumerate(loops):
        c = np.asarray(cycle, dtype=np.int64)
        idx = edge_lookup(arrays, np.stack([c, np.roll(c, -1)], axis=1))
        if (idx < 0).any():
            k = int(np.flatnonzero(idx < 0)[0])
            raise LoopError("loop %d steps from vertex %d to %d, which are not joined by an edge"
                            % (n, c[k], c[(k + 1) % len(c)]))
        mask[idx] = True
    return mask


def move_loops_off_diagonals(arrays, tri, loops):
    """Loops of the triangle mesh rerouted onto Blender edges.

    A step along a triangulation diagonal (a, b) is replaced by the shorter way around its
    polygon's boundary from a to b whose inner corners no loop uses; this moves the loop across
    part of one face, so its homotopy class is kept.  \\throw LoopError when no such way exists.
    """
    if len(tri.diagonals) == 0:
        return [list(map(int, c)) for c in loops]
    nv = arrays.num_vertices
    owner = dict(zip(edge_keys(tri.diagonals, nv).tolist(), tri.diagonal_poly.tolist()))
    used = set(v for c in loops for v in c)
    out = []
    for n, cycle in enumerate(loops):
        new = []
        m = len(cycle)
        for k in range(m):
            a, b = int(cycle[k]), int(cycle[(k + 1) % m])
            new.append(a)
            key = min(a, b) * nv + max(a, b)
            if key not in owner:
                continue
            poly = owner[key]
            s, cnt = int(arrays.poly_start[poly]), int(arrays.poly_total[poly])
            ring = arrays.loop_vert[s:s + cnt].tolist()
            ia, ib = ring.index(a), ring.index(b)
            fwd = [ring[(ia + j) % cnt] for j in range(1, (ib - ia) % cnt)]
            bwd = [ring[(ia - j) % cnt] for j in range(1, (ia - ib) % cnt)]
            for path in sorted((fwd, bwd), key=len):
                if not any(v in used for v in path):
                    break
            else:
                raise LoopError("automatic loop %d crosses polygon %d along a diagonal and cannot "
                                "be moved onto its edges; triangulate the mesh or select loops by "
                                "hand" % (n, poly))
            new.extend(path)
            used.update(path)
        out.append(canonical_cycle(new))
    return out


# ------------------------------------------------------------------------------------------
# Solver input: the triangle soup without loose vertices (hqd rejects unreferenced vertices).

class SolverInput:
    def __init__(self, arrays, tri):
        nv = arrays.num_vertices
        used = np.zeros(nv, dtype=bool)
        used[tri.triangles.ravel()] = True
        self.to_mesh = np.flatnonzero(used)                  # compact index -> Blender vertex
        self.to_compact = np.full(nv, -1, dtype=np.int64)    # Blender vertex -> compact, -1 loose
        self.to_compact[self.to_mesh] = np.arange(len(self.to_mesh))
        self.vertices = np.ascontiguousarray(arrays.co[self.to_mesh])
        self.triangles = np.ascontiguousarray(self.to_compact[tri.triangles])
        self.uncut_edges = np.ascontiguousarray(self.to_compact[tri.diagonals]).reshape(-1, 2)

    def loops_to_compact(self, loops):
        return [self.to_compact[np.asarray(c, dtype=np.int64)].tolist() for c in loops]

    def loops_to_mesh(self, loops):
        return [self.to_mesh[np.asarray(c, dtype=np.int64)].tolist() for c in loops]

    def mesh_vertex_ids(self, message):
        """`message` (from the library) with its vertex ids made Blender's: the library numbers
        only the vertices faces use, so they differ wherever the mesh has loose vertices.  Ids
        out of range, and counts ("and 3 more"), are left as they are."""
        n = len(self.to_mesh)

        def one(m):
            k = int(m.group(0))
            return str(int(self.to_mesh[k])) if k < n else m.group(0)

        def ids(m):
            return m.group(1) + _ID.sub(one, m.group(2))
        return _VERTEX_IDS.sub(ids, message)


_ID = re.compile(r"\d+(?!\d| more)")
# "vertex 5", "vertices 5, 8 and 13", "vertices 5, 8, 13 and 2 more" (the count stays); not the
# library's own numbering of a cut disk's corners or a tripod's added vertices.
_VERTEX_IDS = re.compile(r"(?<!disk )(?<!tripod )(\bvert(?:ex|ices) )(\d+(?!\d| more)(?:(?:, | and )\d+(?!\d| more))*)")


# ------------------------------------------------------------------------------------------
# Results back onto the mesh.

class MeshOutput:
    """Everything `write_results` writes, computed and checked before anything is written."""

    def __init__(self, arrays, tri, solver_input, result, mark_seams):
        n_loops = len(arrays.loop_vert)
        corner = np.asarray(result.corner_uv_unit, dtype=np.float64).reshape(-1, 3, 2)
        if corner.shape[0] != len(tri.tri_loops):
            raise ValueError("hqd returned UVs for %d triangles, the mesh has %d"
                             % (corner.shape[0], len(tri.tri_loops)))
        bad = ~np.isfinite(corner)
        if bad.any():
            raise ValueError("hqd returned %d non-finite UV coordinates; nothing was written"
                             % int(bad.sum()))
        flat_loops = tri.tri_loops.reshape(-1)
        flat_uv = corner.reshape(-1, 2)
        loop_uv = np.zeros((n_loops, 2), dtype=np.float64)
        loop_uv[flat_loops] = flat_uv
        covered = np.zeros(n_loops, dtype=bool)
        covered[flat_loops] = True
        if not covered.all():
            raise ValueError("%d polygon corners got no UV" % int((~covered).sum()))
        # Corners shared by two triangles of one polygon must agree (diagonals are never cut).
        self.diagonal_mismatch = float(np.abs(loop_uv[flat_loops] - flat_uv).max()) if len(flat_uv) else 0.0
        self.loop_uv = loop_uv                                   # (L, 2)

        zeros = np.asarray(result.zero_vertices, dtype=np.int64).reshape(-1)
        index = np.asarray(result.zero_indices, dtype=np.int64).reshape(-1)
        if len(index) != len(zeros):
            raise ValueError("hqd returned %d zero indices for %d zeros" % (len(index), len(zeros)))
        ok = (zeros >= 0) & (zeros < len(solver_input.to_mesh))
        self.dropped_zeros = int((~ok).sum())
        # Blender vertices by the summed index of what sits there: the zeros (< 0), the poles the
        # diffusion left (> 0, cone points of angle pi); a pole merged with a zero (0) is neither.
        where = solver_input.to_mesh[zeros[ok]]
        verts, inverse = np.unique(where, return_inverse=True)
        total = np.zeros(len(verts), dtype=np.int64)
        np.add.at(total, inverse, index[ok])
        self.zero_vertices = verts[total < 0]
        self.pole_vertices = verts[total > 0]

        values = np.asarray(result.edge_values, dtype=np.float64).reshape(-1)
        lib_edges = np.asarray(result.edges, dtype=np.int64).reshape(-1, 2)
        if len(values) != len(lib_edges):
            raise ValueError("hqd returned %d edge values for %d edges" % (len(values), len(lib_edges)))
        if not np.isfinite(values).all():
            raise ValueError("hqd returned %d non-finite foliation values; nothing was written"
                             % int((~np.isfinite(values)).sum()))
        idx = edge_lookup(arrays, solver_input.to_mesh[lib_edges]) if len(lib_edges) else np.zeros(0, np.int64)
        foliation = np.zeros(len(arrays.edges), dtype=np.float64)   # loose edges: 0
        real = idx >= 0                                             # diagonals are not edges
        foliation[idx[real]] = values[real]
        self.foliation = foliation                                  # (E,)

        self.seams = None
        self.seams_missing = 0
        if mark_seams:
            seam_pairs = np.asarray(result.seam_edges, dtype=np.int64).reshape(-1, 2)
            sidx = edge_lookup(arrays, solver_input.to_mesh[seam_pairs]) if len(seam_pairs) else np.zeros(0, np.int64)
            seams = np.zeros(len(arrays.edges), dtype=bool)
            seams[sidx[sidx >= 0]] = True
            self.seams_missing = int((sidx < 0).sum())
            self.seams = seams


def check_writable(obj, uv_name, overwrite):
    """The reason the results could not be written, or "" (checked before solving)."""
    me = obj.data
    if not uv_name:
        return "the UV map name is empty"
    if len(uv_name.encode("utf-8")) > MAX_NAME_BYTES:
        return ("the UV map name is %d bytes long; Blender keeps at most %d"
                % (len(uv_name.encode("utf-8")), MAX_NAME_BYTES))
    if uv_name in (FOLIATION_ATTRIBUTE,):
        return "the UV map cannot be called %s (the foliation attribute's name)" % uv_name
    if uv_name in me.uv_layers:
        if not overwrite:
            return ("the mesh already has a UV map \"%s\"; choose another name or enable "
                    "Overwrite" % uv_name)
    elif len(me.uv_layers) >= MAX_UV_LAYERS:
        return "the mesh already has %d UV maps (Blender's limit)" % len(me.uv_layers)
    attr = me.attributes.get(uv_name)
    if attr is not None and uv_name not in me.uv_layers:
        return "the mesh has an attribute called \"%s\"; choose another UV map name" % uv_name
    return ""


def write_uvs(layer, uv):
    """(#loops, 2) UVs into a UV layer: through its `uv` attribute (Blender 3.5+), else through
    `data`, which 4.x and 5.x deprecate."""
    flat = np.ascontiguousarray(uv, dtype=np.float32).ravel()
    vectors = getattr(layer, "uv", None)
    if vectors is not None:
        vectors.foreach_set("vector", flat)
    else:
        layer.data.foreach_set("uv", flat)


def write_results(obj, output, uv_name):
    """Writes the UV map (made active for editing and for rendering: materials without a UV Map
    node read the render one), the zeros' vertex group (and the poles', if any), the foliation attribute and,
    if computed, the seams.  Object mode only; `output` was fully checked beforehand."""
    me = obj.data
    layer = me.uv_layers.get(uv_name)
    if layer is None:
        layer = me.uv_layers.new(name=uv_name, do_init=False)
    write_uvs(layer, output.loop_uv)
    me.uv_layers.active = layer
    layer.active_render = True

    for name, members in ((ZEROS_GROUP, output.zero_vertices), (POLES_GROUP, output.pole_vertices)):
        group = obj.vertex_groups.get(name)
        if group is None:
            if name == POLES_GROUP and not len(members):
                continue   # made only when there are poles; emptied when a later run has none
            group = obj.vertex_groups.new(name=name)
        else:
            group.remove(list(range(len(me.vertices))))
        if len(members):
            group.add(members.tolist(), 1.0, 'REPLACE')

    attr = me.attributes.get(FOLIATION_ATTRIBUTE)
    if attr is not None and (attr.domain != 'EDGE' or attr.data_type != 'FLOAT'):
        me.attributes.remove(attr)
        attr = None
    if attr is None:
        attr = me.attributes.new(FOLIATION_ATTRIBUTE, 'FLOAT', 'EDGE')
    attr.data.foreach_set("value", output.foliation.astype(np.float32))

    if output.seams is not None:
        me.edges.foreach_set("use_seam", output.seams)
    me.update()


def select_edges(me, mask, seams=False):
    """Selects exactly the masked edges (and their vertices), or marks exactly them as seams.
    Hidden masked edges are revealed first (Blender drops the selection of hidden elements, so
    a loop would lose edges); returns how many were.  Object mode only."""
    revealed = 0
    if seams:
        me.edges.foreach_set("use_seam", mask)
    else:
        nv = len(me.vertices)
        edges = np.empty(len(me.edges) * 2, dtype=np.int64)
        me.edges.foreach_get("vertices", edges)
        vsel = np.zeros(nv, dtype=bool)
        vsel[edges.reshape(-1, 2)[mask].ravel()] = True
        ehide = np.empty(len(me.edges), dtype=bool)
        me.edges.foreach_get("hide", ehide)
        revealed = int((ehide & mask).sum())
        if revealed:
            vhide = np.empty(nv, dtype=bool)
            me.vertices.foreach_get("hide", vhide)
            ehide[mask] = False
            vhide[vsel] = False
            me.edges.foreach_set("hide", ehide)
            me.vertices.foreach_set("hide", vhide)
        me.vertices.foreach_set("select", vsel)
        me.edges.foreach_set("select", mask)
        me.polygons.foreach_set("select", np.zeros(len(me.polygons), dtype=bool))
    me.update()
    return revealed
