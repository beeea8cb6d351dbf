# Loading the native module `hqd` (the C++ library's Python package).
#
# The packaged add-on carries it as the subpackage `hqd_uv/hqd/` (built by addon/CMakeLists.txt
# from build/python/hqd); a development checkout falls back to a top-level `hqd` on sys.path
# (PYTHONPATH=build/python).  Loading never raises: on failure `module` is None and `error`
# says why, so the panel can show it and the operators' poll() can refuse (glTF's Draco pattern).

import importlib
import os

module = None       # the hqd package once loaded
error = ""          # one line: why it could not be loaded
origin = ""         # where it was loaded from (shown in the panel and the preferences)
_tried = False      # load() imports once; the panels call it on every redraw

# What the add-on calls; a module without these is reported as incompatible.
_REQUIRED = ("parameterize", "automatic_loops", "automatic_loops_or_fewer", "check_mesh", "Error", "InvalidInput",
             "TopologyError", "SolverError", "Cancelled")


def _vendored_dir():
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "hqd")


def load(retry=False):
    """Import the module once; returns it or None (then `error` is set)."""
    global module, error, origin, _tried
    if module is not None or (_tried and not retry):
        return module
    _tried = True
    error = ""
    if os.path.isfile(os.path.join(_vendored_dir(), "__init__.py")):
        # The bundled copy: a failure here (wrong Python version, missing library) is the
        # real reason, do not hide it behind a search of sys.path.
        try:
            mod = importlib.import_module(".hqd", __package__)
        except Exception as ex:  # ImportError, OSError from the loader, ...
            error = "the bundled hqd module does not load: %s" % _one_line(ex)
            return None
    else:
        try:
            mod = importlib.import_module("hqd")
        except Exception as ex:
            error = ("the hqd module is not bundled with the add-on and not on sys.path (%s); "
                     "build the target hqd_addon and install build/hqd_uv.zip" % _one_line(ex))
            return None
    missing = [name for name in _REQUIRED if not hasattr(mod, name)]
    if missing:
        error = "the hqd module at %s is incompatible (missing %s)" % (
            getattr(mod, "__file__", "?"), ", ".join(missing))
        return None
    module = mod
    origin = os.path.dirname(getattr(mod, "__file__", "") or "")
    return module


def available():
    return load() is not None


def version():
    return getattr(module, "__version__", "?") if module is not None else ""


def backend():
    """How the library is called: "pybind11" (the compiled module) or "ctypes" (libhqd_c.so)."""
    return getattr(module, "BACKEND", "pybind11") if module is not None else ""


def _one_line(ex):
    text = str(ex).strip().splitlines()
    return "%s: %s" % (type(ex).__name__, text[0] if text else "")
