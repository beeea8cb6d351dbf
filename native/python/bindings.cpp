// hqd._native: the thin binding layer of the library for Python (and Blender).
//
// numpy arrays in, plain dicts of numpy arrays out; the package hqd/__init__.py wraps them in a
// `Result`.  What it shares with the C ABI binding (c_api.cpp) is in binding_core.h.  All
// validation happens in the library; its exceptions become hqd.InvalidInput,
// hqd.TopologyError, hqd.SolverError and hqd.Cancelled (subclasses of hqd.Error).  The GIL is
// released while the library works and re-acquired only to call the progress callback.
#include "binding_core.h"

#include "hqd/errors.h"
#include "hqd/generate.h"
#include "hqd/loop_search.h"
#include "hqd/mesh_io.h"
#include "hqd/parameterize.h"
#include "hqd/report.h"
#include "hqd/uv_output.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

namespace py = pybind11;

namespace {

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

hqd::MeshSoup soup_from(const py::object& vertices_in, const py::object& triangles_in) {
  const py::array vin = py::array::ensure(vertices_in);
  const py::array tin = py::array::ensure(triangles_in);
  if (!vin || !tin) throw hqd::InvalidInput("vertices and triangles must be array-like");
  if (vin.ndim() != 2 || vin.shape(1) != 3)
    throw hqd::InvalidInput("vertices must have shape (V, 3), got " + shape_of(vin));
  if (tin.ndim() != 2 || tin.shape(1) != 3)
    throw hqd::InvalidInput("triangles must have shape (F, 3), got " + shape_of(tin));
  const char vk = vin.dtype().kind(), tk = tin.dtype().kind();
  if (vk != 'f' && vk != 'i' && vk != 'u') throw hqd::InvalidInput("vertices must be numbers");
  // An empty list converts to float64: accept it, the library reports "no triangles".
  if (tk != 'i' && tk != 'u' && !(tk == 'f' && tin.size() == 0))
    throw hqd::InvalidInput("triangles must be integers (vertex indices), got dtype " + std::string(py::str(tin.dtype())));
  const auto v = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(vin);
  const auto t = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(tin);
  return hqd::binding::soup_from_arrays(v.data(), v.shape(0), t.data(), t.shape(0));
}

template <class T>
py::array_t<T> array2(const std::vector<std::array<T, 2>>& rows) {
  py::array_t<T> a({static_cast<py::ssize_t>(rows.size()), py::ssize_t{2}});
  auto A = a.template mutable_unchecked<2>();
  for (size_t i = 0; i < rows.size(); ++i) A(i, 0) = rows[i][0], A(i, 1) = rows[i][1];
  return a;
}

py::array_t<double> corner_array(const hqd::CornerUvs& uv) {
  py::array_t<double> a({static_cast<py::ssize_t>(uv.size()), py::ssize_t{3}, py::ssize_t{2}});
  auto A = a.mutable_unchecked<3>();
  for (size_t f = 0; f < uv.size(); ++f)
    for (int k = 0; k < 3; ++k) A(f, k, 0) = uv[f][k][0], A(f, k, 1) = uv[f][k][1];
  return a;
}

// Calls the Python progress callback with the GIL held.  A Python exception inside it cancels
// the work and is re-raised afterwards, unchanged; so is Ctrl-C (checked at every call).
struct PythonProgress {
  py::object callback;
  std::optional<py::error_already_set> error;

  bool operator()(const hqd::Progress& p) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      error.emplace();
      return false;
    }
    if (callback.is_none()) return true;
    try {
      const py::object r = callback(p.stage, p.fraction);
      return r.is_none() || py::bool_(r);
    } catch (py::error_already_set& e) {
      error.emplace(std::move(e));
      return false;
    }
  }
};

py::dict parameterize(const py::object& vertices, const py::object& triangles,
                      const std::optional<std::vector<std::vector<long long>>>& loops,
                      const std::optional<std::vector<double>>& weights, const std::string& auto_mode,
                      const std::string& v_method, const std::string& diffusion, double tolerance, long long max_moves,
                      const std::optional<std::vector<std::array<long long, 2>>>& uncut_edges, const std::string& triangulation,
                      const std::string& solver, const std::string& poles, const std::string& coarse_to_fine,
                      const py::object& progress) {
  const hqd::MeshSoup soup = soup_from(vertices, triangles);
  const auto in_loops = hqd::binding::loops_from(loops ? &*loops : nullptr, weights ? &*weights : nullptr, soup.points.size());
  hqd::binding::ParameterizeArgs a;
  a.auto_mode = auto_mode;
  a.v_method = v_method;
  a.diffusion = diffusion;
  a.tolerance = tolerance;
  a.max_moves = max_moves;
  if (uncut_edges) a.uncut_edges = *uncut_edges;
  a.triangulation = triangulation;
  a.solver = solver;
  a.poles = poles;
  a.coarse_to_fine = coarse_to_fine;
  hqd::ParameterizeOptions o = hqd::binding::parameterize_options(a, soup.points.size());
  auto prog = std::make_shared<PythonProgress>();
  prog->callback = progress;
  o.foliate.diffusion.progress = [prog](const hqd::Progress& p) { return (*prog)(p); };

  hqd::binding::ParameterizeOutput po;
  {
    py::gil_scoped_release nogil;
    try {
      po = hqd::binding::run_parameterize(soup, in_loops, o);
    } catch (const hqd::Cancelled&) {
      py::gil_scoped_acquire gil;
      if (prog->error) throw std::move(*prog->error);
      throw;
    }
  }
  const hqd::ParameterizeResult& r = po.result;
  py::dict out;
  out["corner_uv"] = corner_array(po.corner_uv);
  out["corner_uv_unit"] = corner_array(po.corner_uv_unit);
  const auto nz = static_cast<py::ssize_t>(r.coords.zeros.size());
  py::array_t<long long> zv(nz), zi(nz);
  py::array_t<double> zp({nz, py::ssize_t{3}});
  for (py::ssize_t i = 0; i < nz; ++i) {
    const auto& z = r.coords.zeros[i];
    zv.mutable_at(i) = z.vertex;
    zi.mutable_at(i) = z.index;
    for (int k = 0; k < 3; ++k) zp.mutable_at(i, k) = z.position[k];
  }
  out["zero_vertices"] = zv;
  out["zero_indices"] = zi;
  out["zero_positions"] = zp;
  out["seam_edges"] = array2(po.seam_edges);
  out["edges"] = array2(po.edges);
  out["edge_values"] = py::array_t<double>(static_cast<py::ssize_t>(r.foliation.diffusion.values.size()),
                                           r.foliation.diffusion.values.data());
  py::list used;
  for (const auto& L : r.loops) used.append(py::make_tuple(L.vertices, L.weight));
  out["loops"] = used;
  out["automatic_loops"] = r.automatic_loops;
  out["report_json"] = po.report_json;
  out["warnings"] = r.warnings;
  return out;
}

py::tuple automatic_loops(const py::object& vertices, const py::object& triangles, const std::string& mode,
                          bool allow_fewer) {
  const hqd::MeshSoup soup = soup_from(vertices, triangles);
  hqd::binding::FoundLoops found;
  {
    py::gil_scoped_release nogil;
    found = hqd::binding::run_automatic_loops(soup, mode, allow_fewer);
  }
  return py::make_tuple(found.cycles, found.shortfall);
}

std::string check_mesh(const py::object& vertices, const py::object& triangles) {
  return hqd::binding::run_check_mesh(soup_from(vertices, triangles));
}

py::tuple mesh_arrays(const hqd::TriMesh& mesh) {
  const auto soup = hqd::soup_of(mesh);
  py::array_t<double> v({static_cast<py::ssize_t>(soup.points.size()), py::ssize_t{3}});
  py::array_t<long long> t({static_cast<py::ssize_t>(soup.triangles.size()), py::ssize_t{3}});
  for (size_t i = 0; i < soup.points.size(); ++i)
    for (int k = 0; k < 3; ++k) v.mutable_at(i, k) = soup.points[i][k];
  for (size_t f = 0; f < soup.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) t.mutable_at(f, k) = soup.triangles[f][k];
  return py::make_tuple(v, t);
}

py::tuple generate_surface(int genus, int resolution) {
  hqd::GenerateOptions o;
  o.genus = genus;
  o.resolution = resolution;
  hqd::TriMesh mesh;
  {
    py::gil_scoped_release nogil;
    mesh = hqd::generate_surface(o);
  }
  return mesh_arrays(mesh);
}

py::tuple make_torus(int nu, int nv, double R, double r) {
  return mesh_arrays(hqd::make_torus(nu, nv, R, r));
}

}  // namespace

PYBIND11_MODULE(_native, m) {
  m.doc() = "Native core of hqd: global conformal parameterization via holomorphic quadratic differentials";
  // Error < Exception; InvalidInput and TopologyError are also ValueErrors, SolverError a RuntimeError.
  static py::handle error = PyErr_NewException("hqd.Error", PyExc_Exception, nullptr);
  static py::handle invalid =
      PyErr_NewException("hqd.InvalidInput", py::make_tuple(error, py::handle(PyExc_ValueError)).release().ptr(), nullptr);
  static py::handle topology =
      PyErr_NewException("hqd.TopologyError", py::make_tuple(error, py::handle(PyExc_ValueError)).release().ptr(), nullptr);
  static py::handle solver =
      PyErr_NewException("hqd.SolverError", py::make_tuple(error, py::handle(PyExc_RuntimeError)).release().ptr(), nullptr);
  static py::handle cancelled = PyErr_NewException("hqd.Cancelled", error.ptr(), nullptr);
  m.attr("Error") = error;
  m.attr("InvalidInput") = invalid;
  m.attr("TopologyError") = topology;
  m.attr("SolverError") = solver;
  m.attr("Cancelled") = cancelled;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const hqd::InvalidInput& e) {
      PyErr_SetString(invalid.ptr(), e.what());
    } catch (const hqd::TopologyError& e) {
      PyErr_SetString(topology.ptr(), e.what());
    } catch (const hqd::SolverError& e) {
      PyErr_SetString(solver.ptr(), e.what());
    } catch (const hqd::Cancelled& e) {
      PyErr_SetString(cancelled.ptr(), e.what());
    } catch (const hqd::Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  m.def("parameterize", &parameterize, py::arg("vertices"), py::arg("triangles"), py::arg("loops") = py::none(),
        py::arg("weights") = py::none(), py::kw_only(), py::arg("auto_mode") = "handles", py::arg("v_method") = "lsq",
        py::arg("diffusion") = "three-step", py::arg("tolerance") = 1e-7, py::arg("max_moves") = 0,
        py::arg("uncut_edges") = py::none(), py::arg("triangulation") = "auto", py::arg("solver") = "fast",
        py::arg("poles") = "cones", py::arg("coarse_to_fine") = "auto", py::arg("progress") = py::none(),
        "Runs the whole method; returns a dict of numpy arrays and the report as JSON text.");
  m.def("automatic_loops", &automatic_loops, py::arg("vertices"), py::arg("triangles"), py::arg("mode") = "handles",
        py::arg("allow_fewer") = false,
        "An admissible loop system found automatically: (list of vertex cycles, shortfall text).");
  m.def("check_mesh", &check_mesh, py::arg("vertices"), py::arg("triangles"),
        "The mesh checks (counts, genus, defects) as JSON text.");
  m.def("generate_surface", &generate_surface, py::arg("genus") = 2, py::arg("resolution") = 16,
        "A smooth closed surface of the given genus (1..10): (vertices, triangles).");
  m.def("make_torus", &make_torus, py::arg("nu") = 32, py::arg("nv") = 16, py::arg("R") = 1.0, py::arg("r") = 0.4,
        "A regular torus grid (vertex i * nv + j): (vertices, triangles).");
#ifdef HQD_VERSION
  m.attr("__version__") = HQD_VERSION;
#endif
}
