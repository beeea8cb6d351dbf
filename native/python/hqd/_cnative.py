"""hqd._native's calls through libhqd_c.so (native/python/hqd_c.h) with ctypes.

The compiled module _native fits one CPython (the one it was built for); this file and the C
library fit any Python 3 with numpy, such as Blender 5.1+'s 3.13.  hqd/__init__.py falls back to
it when _native does not import (HQD_BACKEND=ctypes forces it, for the tests).  Same arguments,
same results, same exceptions; ctypes releases the GIL during each call, as _native does.
"""

import ctypes
import json
import math
import os
import signal
import threading

import numpy as np

from . import _args

__all__ = ["Error", "InvalidInput", "TopologyError", "SolverError", "Cancelled",
           "parameterize", "automatic_loops", "check_mesh", "generate_surface", "make_torus"]


class Error(Exception):
    pass


class InvalidInput(Error, ValueError):
    pass


class TopologyError(Error, ValueError):
    pass


class SolverError(Error, RuntimeError):
    pass


class Cancelled(Error):
    pass


for _cls in (Error, InvalidInput, TopologyError, SolverError, Cancelled):
    _cls.__module__ = "hqd"

_ERRORS = {1: Error, 2: InvalidInput, 3: TopologyError, 4: SolverError, 5: Cancelled}
_ABI = 2

_c_ll_p = ctypes.POINTER(ctypes.c_longlong)
_c_double_p = ctypes.POINTER(ctypes.c_double)
_Progress = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_double)


def _load():
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "libhqd_c.so")
    lib = ctypes.CDLL(path)
    out = ctypes.POINTER(ctypes.c_void_p)
    err = ctypes.POINTER(ctypes.c_void_p)
    mesh = [ctypes.c_void_p, ctypes.c_longlong, ctypes.c_void_p, ctypes.c_longlong]
    lib.hqd_c_abi_version.restype = ctypes.c_int
    lib.hqd_c_version.restype = ctypes.c_char_p
    lib.hqd_parameterize.argtypes = mesh + [
        ctypes.c_void_p, ctypes.c_void_p, ctypes.c_longlong, ctypes.c_void_p, ctypes.c_longlong,
        ctypes.c_void_p, ctypes.c_longlong, ctypes.c_char_p, _Progress, ctypes.c_void_p, out, err]
    lib.hqd_automatic_loops.argtypes = mesh + [ctypes.c_char_p, ctypes.c_int, out, err]
    lib.hqd_check_mesh.argtypes = mesh + [out, err]
    lib.hqd_generate_surface.argtypes = [ctypes.c_int, ctypes.c_int, out, err]
    lib.hqd_make_torus.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_double, ctypes.c_double, out, err]
    for f in (lib.hqd_parameterize, lib.hqd_automatic_loops, lib.hqd_check_mesh, lib.hqd_generate_surface,
              lib.hqd_make_torus):
        f.restype = ctypes.c_int
    lib.hqd_result_json.argtypes = [ctypes.c_void_p]
    lib.hqd_result_json.restype = ctypes.c_char_p
    lib.hqd_result_array.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.POINTER(ctypes.c_void_p),
                                     _c_ll_p, _c_ll_p, ctypes.POINTER(ctypes.c_int)]
    lib.hqd_result_array.restype = ctypes.c_int
    lib.hqd_result_free.argtypes = [ctypes.c_void_p]
    lib.hqd_result_free.restype = None
    # Declared as c_void_p (not c_char_p) so that ctypes hands back the pointer to free.
    lib.hqd_string_free.argtypes = [ctypes.c_void_p]
    lib.hqd_string_free.restype = None
    if lib.hqd_c_abi_version() != _ABI:
        raise ImportError("libhqd_c.so has C ABI version %d, this module needs %d" % (lib.hqd_c_abi_version(), _ABI))
    return lib


_lib = _load()
__version__ = _lib.hqd_c_version().decode()


class _Result:
    """Owns one hqd_result; copies its arrays out as numpy arrays."""

    def __init__(self, call, *args):
        handle = ctypes.c_void_p()
        message = ctypes.c_void_p()
        code = call(*args, ctypes.byref(handle), ctypes.byref(message))
        if code != 0:
            text = ctypes.string_at(message.value).decode("utf-8", "replace") if message.value else "unknown error"
            _lib.hqd_string_free(message)
            raise _ERRORS.get(code, Error)(text)
        self.handle = handle

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        _lib.hqd_result_free(self.handle)
        return False

    def json(self):
        return json.loads(_lib.hqd_result_json(self.handle).decode())

    def array(self, name, shape=None):
        data = ctypes.c_void_p()
        rows, cols, is_int = ctypes.c_longlong(), ctypes.c_longlong(), ctypes.c_int()
        if _lib.hqd_result_array(self.handle, name.encode(), ctypes.byref(data), ctypes.byref(rows),
                                 ctypes.byref(cols), ctypes.byref(is_int)) != 0:
            raise Error("libhqd_c.so returned no array %r" % name)
        dtype = np.int64 if is_int.value else np.float64
        n = rows.value * cols.value
        if n == 0:
            a = np.zeros(n, dtype=dtype)
        else:
            a = np.frombuffer(ctypes.string_at(data.value, n * 8), dtype=dtype).copy()
        if shape is None:
            shape = (rows.value, cols.value) if cols.value != 1 else (rows.value,)
        return a.reshape(shape)


def _mesh(vertices, triangles):
    """The checks and conversions of _native's soup_from: (V, 3) numbers, (F, 3) integers.
    Returns the converted arrays (keep them alive for the call) and the call's arguments."""
    try:
        V = np.asarray(vertices)
        T = np.asarray(triangles)
    except Exception:
        raise InvalidInput("vertices and triangles must be array-like") from None
    if V.ndim != 2 or V.shape[1] != 3:
        raise InvalidInput("vertices must have shape (V, 3), got %s" % (V.shape,))
    if T.ndim != 2 or T.shape[1] != 3:
        raise InvalidInput("triangles must have shape (F, 3), got %s" % (T.shape,))
    if V.dtype.kind not in "fiu":
        raise InvalidInput("vertices must be numbers")
    if T.dtype.kind not in "iu" and not (T.dtype.kind == "f" and T.size == 0):
        raise InvalidInput("triangles must be integers (vertex indices), got dtype %s" % T.dtype)
    V = np.ascontiguousarray(V, dtype=np.float64)
    T = np.ascontiguousarray(T, dtype=np.int64)
    return (V, T), [V.ctypes.data, len(V), T.ctypes.data, len(T)]


def _pointer(a):
    return a.ctypes.data if a is not None and a.size else None


# Argument types as _native (pybind11) takes them: TypeError otherwise, never a silent change.
_int, _float, _str = _args.integer, _args.number, _args.string


class _Interrupt:
    """Ctrl-C during a call, as _native handles it: the next progress call cancels the work and
    KeyboardInterrupt is raised once it has stopped.  ctypes would instead print an exception
    raised on entering the callback and lose it, so while the call runs (main thread, default
    handler only) SIGINT just sets a flag."""

    def __init__(self):
        self.hit = False
        self.installed = False

    def __enter__(self):
        if threading.current_thread() is threading.main_thread() and \
                signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            signal.signal(signal.SIGINT, self._handler)
            self.installed = True
        return self

    def _handler(self, signum, frame):
        self.hit = True

    def __exit__(self, *exc):
        if self.installed:
            signal.signal(signal.SIGINT, signal.default_int_handler)
        return False


def parameterize(vertices, triangles, loops=None, weights=None, *, auto_mode="handles", v_method="lsq",
                 diffusion="three-step", tolerance=1e-7, max_moves=0, uncut_edges=None, triangulation="auto",
                 solver="fast", poles="cones", coarse_to_fine="auto", progress=None):
    arrays, mesh = _mesh(vertices, triangles)
    if loops is None:
        flat = sizes = None
        n_loops = -1
    else:
        loops = [[_int("loop vertex", v, 64) for v in L] for L in loops]
        sizes = np.array([len(L) for L in loops], dtype=np.int64)
        flat = np.array([v for L in loops for v in L], dtype=np.int64)
        n_loops = len(loops)
    w = None if weights is None else np.array([_float("weight", x) for x in weights], dtype=np.float64)
    uncut = None
    if uncut_edges is not None:
        uncut = [[_int("uncut edge vertex", v, 64) for v in e] for e in uncut_edges]
        if any(len(e) != 2 for e in uncut):
            raise TypeError("uncut_edges must be vertex pairs")
        uncut = np.array(uncut, dtype=np.int64).reshape(-1, 2)
    tolerance = _float("tolerance", tolerance)
    if not (tolerance > 0.0 and math.isfinite(tolerance)):
        raise InvalidInput("tolerance must be positive and finite")   # JSON has no inf or nan
    options = {"auto_mode": _str("auto_mode", auto_mode), "v_method": _str("v_method", v_method),
               "diffusion": _str("diffusion", diffusion), "tolerance": tolerance,
               "max_moves": _int("max_moves", max_moves, 64),
               "triangulation": _str("triangulation", triangulation),
               "solver": _str("solver", solver)}
    if _str("poles", poles) != "cones":   # sent only when asked for: a library older than it still serves the default
        options["poles"] = poles
    if _str("coarse_to_fine", coarse_to_fine) != "auto":   # likewise
        options["coarse_to_fine"] = coarse_to_fine
    options = json.dumps(options).encode()
    raised = []
    interrupt = _Interrupt()

    def on_progress(_user, stage, fraction):
        # A Python exception here cancels the work; it is raised again afterwards, unchanged.
        try:
            if interrupt.hit:
                return 0
            if progress is None:
                return 1
            r = progress(stage.decode(), fraction)
            return 1 if r is None or bool(r) else 0
        except BaseException as ex:  # noqa: B902 - re-raised unchanged below
            raised.append(ex)
            return 0

    callback = _Progress(on_progress)
    try:
        with interrupt, _Result(_lib.hqd_parameterize, *mesh, _pointer(flat), _pointer(sizes), n_loops,
                                _pointer(w), -1 if w is None else len(w), _pointer(uncut),
                                0 if uncut is None else len(uncut), options, callback, None) as r:
            F = len(arrays[1])
            info = r.json()
            out = {
                "corner_uv": r.array("corner_uv", (F, 3, 2)),
                "corner_uv_unit": r.array("corner_uv_unit", (F, 3, 2)),
                "zero_vertices": r.array("zero_vertices", (-1,)),
                "zero_indices": r.array("zero_indices", (-1,)),
                "zero_positions": r.array("zero_positions", (-1, 3)),
                "seam_edges": r.array("seam_edges", (-1, 2)),
                "edges": r.array("edges", (-1, 2)),
                "edge_values": r.array("edge_values", (-1,)),
                "loops": [(list(v), float(x)) for v, x in info["loops"]],
                "automatic_loops": bool(info["automatic_loops"]),
                "report_json": info["report_json"],
                "warnings": list(info["warnings"]),
            }
    except Cancelled:
        if not (raised or interrupt.hit):
            raise
        out = None
    if raised:
        ex = raised.pop()
        raise ex
    if interrupt.hit:
        raise KeyboardInterrupt
    return out


def automatic_loops(vertices, triangles, mode="handles", allow_fewer=False):
    arrays, mesh = _mesh(vertices, triangles)
    mode = _str("mode", mode)
    if "\0" in mode:
        raise InvalidInput("loop mode must be handles, tunnels or pants, got '%s'" % mode)
    with _Result(_lib.hqd_automatic_loops, *mesh, mode.encode(), int(bool(allow_fewer))) as r:
        flat = r.array("vertices", (-1,)).tolist()
        sizes = r.array("sizes", (-1,)).tolist()
        shortfall = r.json()["shortfall"]
    del arrays
    out, at = [], 0
    for n in sizes:
        out.append(flat[at:at + n])
        at += n
    return out, shortfall


def check_mesh(vertices, triangles):
    arrays, mesh = _mesh(vertices, triangles)
    with _Result(_lib.hqd_check_mesh, *mesh) as r:
        text = _lib.hqd_result_json(r.handle).decode()
    del arrays
    return text


def _mesh_arrays(r):
    return r.array("vertices", (-1, 3)), r.array("triangles", (-1, 3))


def generate_surface(genus=2, resolution=16):
    with _Result(_lib.hqd_generate_surface, _int("genus", genus), _int("resolution", resolution)) as r:
        return _mesh_arrays(r)


def make_torus(nu=32, nv=16, R=1.0, r=0.4):
    with _Result(_lib.hqd_make_torus, _int("nu", nu), _int("nv", nv), _float("R", R), _float("r", r)) as res:
        return _mesh_arrays(res)
