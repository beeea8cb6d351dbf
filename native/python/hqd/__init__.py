"""hqd: global conformal UVs for closed high-genus meshes.

Zhao, Wang & Wang, "Global Conformal Parameterization via an Implementation of Holomorphic
Quadratic Differentials": from a closed triangle mesh of genus g >= 1 and a few weighted edge
loops, a harmonic measured foliation (three-step Whitehead-move diffusion), its natural
coordinates u + i v, and a conformal map whose only cone points are the 4g - 4 zeros.

    import hqd
    r = hqd.parameterize(vertices, triangles)          # automatic loops
    r = hqd.parameterize(V, F, loops=[[0, 5, 9, ...]], weights=[1.0])
    r.corner_uv_unit   # (F, 3, 2) UVs per triangle corner, in the unit square
    r.zero_vertices    # the cone points
    r.report["uv"]["qc_mean"]

Errors: hqd.InvalidInput and hqd.TopologyError (bad mesh or loops; both ValueError),
hqd.SolverError (RuntimeError), hqd.Cancelled (the progress callback returned False); all
derive from hqd.Error.  The work runs with the GIL released.  hqd.BACKEND says how the library
is called: "pybind11" (the compiled module, CPython 3.11) or "ctypes" (libhqd_c.so, any Python).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np

import os

from . import _args

# The compiled module fits the CPython it was built for (3.11, as Blender 4.2 to 5.0); on any
# other (Blender 5.1+: 3.13) the same library is called through its C ABI with ctypes.
# HQD_BACKEND=ctypes forces that path (the tests run the suite both ways).
def _load_cnative(why=None):
    try:
        from . import _cnative
    except (ImportError, OSError) as ex:   # ctypes raises OSError for a library that does not load
        first = "the compiled module does not load (%s); " % why if why else ""
        raise ImportError("hqd: %slibhqd_c.so does not load (%s)" % (first, ex)) from ex
    return _cnative


if os.environ.get("HQD_BACKEND") == "ctypes":
    _native = _load_cnative()
else:
    try:
        from . import _native
    except ImportError as ex:
        _native = _load_cnative(ex)
BACKEND = "ctypes" if _native.__name__.endswith("_cnative") else "pybind11"
Cancelled, Error, InvalidInput = _native.Cancelled, _native.Error, _native.InvalidInput
SolverError, TopologyError = _native.SolverError, _native.TopologyError

__all__ = [
    "Error", "InvalidInput", "TopologyError", "SolverError", "Cancelled",
    "Result", "BACKEND", "parameterize", "automatic_loops", "automatic_loops_or_fewer", "check_mesh", "generate_surface", "make_torus",
]
__version__ = getattr(_native, "__version__", "0")


@dataclass
class Result:
    """What `parameterize` returns.  Triangle f's corner i is triangles[f][i] of the input."""

    corner_uv: np.ndarray        # (F, 3, 2) float64, natural units (a loop of weight w has u-period w)
    corner_uv_unit: np.ndarray   # (F, 3, 2) float64, scaled into the unit square, aspect kept
    zero_vertices: np.ndarray    # (Z,) int64, the vertex that carries each zero (cone point)
    zero_indices: np.ndarray     # (Z,) int64, -1 simple zero, -2 double zero, ...; +1 a pole (poles="cones")
    zero_positions: np.ndarray   # (Z, 3) float64, the zero's exact position (inside a face or a vertex)
    seam_edges: np.ndarray       # (S, 2) int64, vertex pairs of the cut
    edges: np.ndarray            # (E, 2) int64, every edge of the triangle mesh
    edge_values: np.ndarray      # (E,) float64, the harmonic foliation's value on each edge
    loops: List[Tuple[List[int], float]]  # the loops used, with their weights
    automatic_loops: bool        # the loops were found automatically
    report: dict = field(repr=False)  # the same report as `hqd param --report` (less its "ok")
    warnings: List[str] = field(default_factory=list)

    def __repr__(self):  # a summary for logs, not the arrays
        uv = self.report.get("uv", {}) if isinstance(self.report, dict) else {}
        qc = uv.get("qc_mean")
        return "hqd.Result(%d faces, %d %sloops, %d zeros of index sum %d, qc_mean %s, %d seam edges, %d warnings)" % (
            len(self.corner_uv), len(self.loops), "automatic " if self.automatic_loops else "",
            int((np.asarray(self.zero_indices) < 0).sum()), int(np.asarray(self.zero_indices).sum()),
            "%.4g" % qc if isinstance(qc, (int, float)) else "?", len(self.seam_edges), len(self.warnings))


def parameterize(
    vertices,
    triangles,
    loops: Optional[Sequence[Sequence[int]]] = None,
    weights: Optional[Sequence[float]] = None,
    *,
    auto_mode: str = "handles",
    v_method: str = "lsq",
    diffusion: str = "three-step",
    tolerance: float = 1e-7,
    max_moves: int = 0,
    uncut_edges=None,
    triangulation: str = "auto",
    solver: str = "fast",
    poles: str = "cones",
    coarse_to_fine: str = "auto",
    progress: Optional[Callable[[str, float], Optional[bool]]] = None,
) -> Result:
    """Global conformal parameterization of a closed triangle mesh of genus >= 1.

    vertices: (V, 3) floats; triangles: (F, 3) vertex indices, consistently oriented.
    loops: closed edge loops as vertex cycles (last vertex not repeated); None, [] or "auto"
        finds them automatically (`auto_mode`: "handles", "tunnels" or "pants", or the string
        "auto:MODE"; where the pants search gets stuck it continues with the loops found, and
        `warnings` says so; where a converged run from them leaves poles, the loops nearest the
        poles are rerun once at a quarter of their weight, kept if pole-free: `loops` in the
        result has the weights used, and `warnings` says so).  Given loops keep their weights.
    weights: one positive weight per loop (default 1).
    v_method: "lsq" (seamless least-squares conjugate, default) or "dual" (the paper's Alg. 3).
    diffusion: "three-step" (the paper's Algorithm 2) or "gtp" (the baseline).
    tolerance: relative step tolerance of the diffusion; max_moves: move cap (0: default).
    uncut_edges: (K, 2) vertex pairs the seam must not use (e.g. diagonals added to split quads).
    triangulation: "auto" (default: "intrinsic", or "clamp" where only that is pole-free or the
        intrinsic seam runs on an uncut edge), "intrinsic" (the whole pipeline on the intrinsic Delaunay
        triangulation, UVs written back onto the input's faces) or "clamp" (the input
        triangulation, non-positive weights clamped).
    solver: "fast" (Whitehead moves plus sparse solves with the combinatorics frozen; default)
        or "whitehead" (the paper's moves only).
    poles: what to do with poles a converged diffusion leaves (it is meant to leave none):
        "cones" (default: each one-prong vertex pole becomes a cone point of angle pi in the UVs,
        listed with the zeros with index +1, and `warnings` names them) or "error" (raise
        SolverError).  Poles of a run that did not converge, or inside faces, always raise.
    coarse_to_fine: "auto" (default: with the fast solver, the run starts from the foliation of
        coarser meshes, diffused first: the one a 1-to-4 midpoint split (e.g. Blender's
        Subdivide) was made from, else an intrinsic coarsening of the mesh;
        report["foliation"]["coarse_levels"] counts the coarse meshes), "subdivision" (only the
        former) or "off" (always from F(0)).
    progress: progress(stage, fraction) -> None/True to go on, False to cancel (raises Cancelled).
    """
    if isinstance(loops, str):  # "auto" or "auto:MODE", as the command line's --loops
        if loops != "auto" and not loops.startswith("auto:"):
            raise InvalidInput(f"loops must be vertex cycles, None, or 'auto[:MODE]', got '{loops}'")
        auto_mode = loops[5:] if loops.startswith("auto:") else auto_mode
        loops = None
    # Checked here for both backends: one line naming the argument, never a value changed.
    if loops is not None:
        loops = [[_args.index("loop %d: vertex" % i, v) for v in _args.sequence("loop %d" % i, loop)]
                 for i, loop in enumerate(_args.sequence("loops", loops))]
        if not loops:
            loops = None
    if weights is not None:
        weights = [_args.number("weight %d" % i, w) for i, w in enumerate(_args.sequence("weights", weights))]
    if isinstance(uncut_edges, np.ndarray) and uncut_edges.ndim == 2 and uncut_edges.shape[1] == 2 and \
            np.issubdtype(uncut_edges.dtype, np.integer):  # the add-on's: checked as a whole
        if len(uncut_edges) and not (uncut_edges.min() >= -2**31 and uncut_edges.max() < 2**31):
            raise TypeError("uncut_edges: a vertex does not fit in 32 bits")
        uncut_edges = [tuple(p) for p in uncut_edges.astype(np.int64).tolist()]
    elif uncut_edges is not None:
        pairs = [_args.sequence("uncut edge %d" % i, e) for i, e in enumerate(_args.sequence("uncut_edges", uncut_edges))]
        if any(len(p) != 2 for p in pairs):
            raise InvalidInput("uncut_edges must be vertex pairs, (K, 2); uncut edge %d has %d vertices"
                               % next((i, len(p)) for i, p in enumerate(pairs) if len(p) != 2))
        uncut_edges = [(_args.index("uncut edge %d: vertex" % i, a), _args.index("uncut edge %d: vertex" % i, b))
                       for i, (a, b) in enumerate(pairs)]
    tolerance = _args.number("tolerance", tolerance)
    max_moves = _args.integer("max_moves", max_moves, 64)
    for name, value in (("auto_mode", auto_mode), ("v_method", v_method), ("diffusion", diffusion),
                        ("triangulation", triangulation), ("solver", solver), ("poles", poles),
                        ("coarse_to_fine", coarse_to_fine)):
        _args.string(name, value)
    if progress is not None and not callable(progress):
        raise TypeError("progress must be callable, got %s" % type(progress).__name__)
    d = _native.parameterize(
        vertices, triangles, loops, weights,
        auto_mode=auto_mode, v_method=v_method, diffusion=diffusion, tolerance=tolerance,
        max_moves=max_moves, uncut_edges=uncut_edges, triangulation=triangulation, solver=solver,
        poles=poles, coarse_to_fine=coarse_to_fine, progress=progress,
    )
    return Result(
        corner_uv=d["corner_uv"],
        corner_uv_unit=d["corner_uv_unit"],
        zero_vertices=d["zero_vertices"],
        zero_indices=d["zero_indices"],
        zero_positions=d["zero_positions"],
        seam_edges=d["seam_edges"],
        edges=d["edges"],
        edge_values=d["edge_values"],
        loops=[(list(v), float(w)) for v, w in d["loops"]],
        automatic_loops=bool(d["automatic_loops"]),
        report=json.loads(d["report_json"]),
        warnings=list(d["warnings"]),
    )


def automatic_loops(vertices, triangles, mode: str = "handles") -> List[List[int]]:
    """An admissible loop system found automatically ("handles", "tunnels" or "pants"), as vertex cycles."""
    cycles, _ = _native.automatic_loops(vertices, triangles, _args.string("mode", mode), False)
    return [list(c) for c in cycles]


def automatic_loops_or_fewer(vertices, triangles, mode: str = "handles") -> Tuple[List[List[int]], str]:
    """automatic_loops, except that where the pants search gets stuck (loops too crowded for a
    splitting loop to pass) it returns the admissible loops found so far, fewer than 3g - 3, and a
    warning saying so; the warning is "" when the system is complete."""
    cycles, shortfall = _native.automatic_loops(vertices, triangles, _args.string("mode", mode), True)
    return [list(c) for c in cycles], shortfall


def check_mesh(vertices, triangles) -> dict:
    """The mesh checks: counts, genus, boundary / non-manifold / degenerate elements."""
    return json.loads(_native.check_mesh(vertices, triangles))


def generate_surface(genus: int = 2, resolution: int = 16) -> Tuple[np.ndarray, np.ndarray]:
    """A smooth closed genus-g surface (g = 1..10), Delaunay-friendly: (vertices, triangles)."""
    return _native.generate_surface(int(genus), int(resolution))


def make_torus(nu: int = 32, nv: int = 16, R: float = 1.0, r: float = 0.4) -> Tuple[np.ndarray, np.ndarray]:
    """A regular torus grid with nu x nv vertices (vertex i * nv + j): (vertices, triangles)."""
    return _native.make_torus(int(nu), int(nv), float(R), float(r))
