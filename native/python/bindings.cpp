// hqd._native: the thin binding layer of the library for Python (and Blender).
//
// numpy arrays in, plain dicts of numpy arrays out; the package hqd/__init__.py wraps them in a
// `Result`.  All validation happens in the library; its exceptions become hqd.InvalidInput,
// hqd.TopologyError, hqd.SolverError and hqd.Cancelled (subclasses of hqd.Error).  The GIL is
// released while the library works and re-acquired only to call the progress callback.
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
  hqd::MeshSoup soup;
  const auto V = v.unchecked<2>();
  const auto T = t.unchecked<2>();
  soup.points.resize(V.shape(0));
  for (py::ssize_t i = 0; i < V.shape(0); ++i) soup.points[i] = {V(i, 0), V(i, 1), V(i, 2)};
  soup.triangles.resize(T.shape(0));
  for (py::ssize_t f = 0; f < T.shape(0); ++f)
    for (int k = 0; k < 3; ++k) {
      const long long x = T(f, k);
      if (x < 0 || x >= static_cast<long long>(soup.points.size()))
        throw hqd::InvalidInput("triangle " + std::to_string(f) + " refers to vertex " + std::to_string(x) +
                                ", but there are " + std::to_string(soup.points.size()) + " vertices");
      soup.triangles[f][k] = static_cast<int>(x);
    }
  return soup;
}

std::vector<hqd::Loop> loops_from(const std::optional<std::vector<std::vector<long long>>>& loops,
                                  const std::optional<std::vector<double>>& weights, size_t n_vertices) {
  std::vector<hqd::Loop> out;
  if (!loops) {
    if (weights && !weights->empty()) throw hqd::InvalidInput("weights given without loops");
    return out;
  }
  if (weights && weights->size() != loops->size())
    throw hqd::InvalidInput(std::to_string(weights->size()) + " weights for " + std::to_string(loops->size()) + " loops");
  for (size_t i = 0; i < loops->size(); ++i) {
    hqd::Loop L;
    for (long long x : (*loops)[i]) {
      if (x < 0 || x >= static_cast<long long>(n_vertices))
        throw hqd::InvalidInput("loop " + std::to_string(i) + " refers to vertex " + std::to_string(x) + ", but there are " +
                                std::to_string(n_vertices) + " vertices");
      L.vertices.push_back(static_cast<int>(x));
    }
    L.weight = weights ? (*weights)[i] : 1.0;
    out.push_back(std::move(L));
  }
  return out;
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

// The library's corner i of face f is conn.face_vertices[f][i], which may be a rotation of the
// caller's triangle; return corners in the caller's order.
hqd::CornerUvs in_input_order(const hqd::MeshSoup& soup, const hqd::Connectivity& c, const hqd::CornerUvs& uv) {
  hqd::CornerUvs out(uv.size());
  for (size_t f = 0; f < uv.size(); ++f)
    for (int i = 0; i < 3; ++i) {
      int k = 0;
      while (k < 3 && c.face_vertices[f][k] != soup.triangles[f][i]) ++k;
      if (k == 3) throw hqd::SolverError("face " + std::to_string(f) + " lost a corner");
      out[f][i] = uv[f][k];
    }
  return out;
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

hqd::DiffusionMethod diffusion_of(const std::string& s) {
  if (s == "three-step") return hqd::DiffusionMethod::ThreeStep;
  if (s == "gtp") return hqd::DiffusionMethod::Gtp;
  throw hqd::InvalidInput("diffusion must be 'three-step' or 'gtp', got '" + s + "'");
}

hqd::VMethod v_method_of(const std::string& s) {
  if (s == "lsq") return hqd::VMethod::Lsq;
  if (s == "dual") return hqd::VMethod::Dual;
  throw hqd::InvalidInput("v_method must be 'lsq' or 'dual', got '" + s + "'");
}

py::dict parameterize(const py::object& vertices, const py::object& triangles,
                      const std::optional<std::vector<std::vector<long long>>>& loops,
                      const std::optional<std::vector<double>>& weights, const std::string& auto_mode,
                      const std::string& v_method, const std::string& diffusion, double tolerance, long long max_moves,
                      const std::optional<std::vector<std::array<long long, 2>>>& uncut_edges, const std::string& triangulation,
                      const std::string& solver,
                      const py::object& progress) {
  const hqd::MeshSoup soup = soup_from(vertices, triangles);
  const auto in_loops = loops_from(loops, weights, soup.points.size());
  hqd::ParameterizeOptions o;
  o.auto_loops.mode = hqd::parse_auto_loop_mode(auto_mode);
  o.coords.v_method = v_method_of(v_method);
  o.foliate.diffusion.method = diffusion_of(diffusion);
  if (!(tolerance > 0.0)) throw hqd::InvalidInput("tolerance must be positive");
  o.foliate.diffusion.tolerance = tolerance;
  if (max_moves < 0) throw hqd::InvalidInput("max_moves must be >= 0 (0: the default cap)");
  o.foliate.diffusion.max_moves = max_moves;
  if (solver == "fast") o.foliate.diffusion.solver = hqd::DiffusionSolver::Fast;
  else if (solver == "whitehead") o.foliate.diffusion.solver = hqd::DiffusionSolver::Whitehead;
  else throw hqd::InvalidInput("solver must be 'fast' or 'whitehead', got '" + solver + "'");
  if (triangulation == "clamp") o.foliate.triangulation = hqd::Triangulation::Clamp;
  else if (triangulation == "intrinsic") o.foliate.triangulation = hqd::Triangulation::IntrinsicDelaunay;
  else if (triangulation == "auto") o.foliate.triangulation = hqd::Triangulation::Auto;
  else throw hqd::InvalidInput("triangulation must be 'auto', 'intrinsic' or 'clamp', got '" + triangulation + "'");
  if (uncut_edges)
    for (const auto& e : *uncut_edges) {
      for (long long x : e)
        if (x < 0 || x >= static_cast<long long>(soup.points.size()))
          throw hqd::InvalidInput("uncut edge refers to vertex " + std::to_string(x) + ", but there are " +
                                  std::to_string(soup.points.size()) + " vertices");
      o.uncut_edges.push_back({static_cast<int>(e[0]), static_cast<int>(e[1])});
    }
  auto prog = std::make_shared<PythonProgress>();
  prog->callback = progress;
  o.foliate.diffusion.progress = [prog](const hqd::Progress& p) { return (*prog)(p); };

  hqd::ParameterizeResult r;
  std::string report;
  hqd::CornerUvs unit;
  {
    py::gil_scoped_release nogil;
    try {
      hqd::validate_soup(soup);
      const hqd::LoadedMesh loaded = hqd::load_mesh(soup);
      r = hqd::parameterize(loaded.mesh, loaded.report, in_loops, o);
      report = hqd::parameterize_report_json(loaded.mesh, r, o).dump();
      unit = hqd::normalized_uvs(r.coords.corner_uv);
    } catch (const hqd::Cancelled&) {
      py::gil_scoped_acquire gil;
      if (prog->error) throw std::move(*prog->error);
      throw;
    }
  }
  const auto& c = r.foliation.conn;
  py::dict out;
  out["corner_uv"] = corner_array(in_input_order(soup, c, r.coords.corner_uv));
  out["corner_uv_unit"] = corner_array(in_input_order(soup, c, unit));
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
  std::vector<std::array<long long, 2>> seam, edges;
  for (int e : r.coords.seam_edges) seam.push_back({c.edge_vertices[e][0], c.edge_vertices[e][1]});
  for (const auto& e : c.edge_vertices) edges.push_back({e[0], e[1]});
  out["seam_edges"] = array2(seam);
  out["edges"] = array2(edges);
  out["edge_values"] = py::array_t<double>(static_cast<py::ssize_t>(r.foliation.diffusion.values.size()),
                                           r.foliation.diffusion.values.data());
  py::list used;
  for (const auto& L : r.loops) used.append(py::make_tuple(L.vertices, L.weight));
  out["loops"] = used;
  out["automatic_loops"] = r.automatic_loops;
  out["report_json"] = report;
  out["warnings"] = r.warnings;
  return out;
}

std::vector<std::vector<int>> automatic_loops(const py::object& vertices, const py::object& triangles,
                                              const std::string& mode) {
  const hqd::MeshSoup soup = soup_from(vertices, triangles);
  hqd::AutoLoopOptions o;
  o.mode = hqd::parse_auto_loop_mode(mode);
  std::vector<std::vector<int>> out;
  py::gil_scoped_release nogil;
  hqd::validate_soup(soup);
  const hqd::LoadedMesh loaded = hqd::load_mesh(soup);
  for (auto& L : hqd::automatic_loops(loaded.mesh, hqd::build_connectivity(loaded.mesh), loaded.report.genus, o))
    out.push_back(std::move(L.vertices));
  return out;
}

std::string check_mesh(const py::object& vertices, const py::object& triangles) {
  const hqd::MeshSoup soup = soup_from(vertices, triangles);
  hqd::validate_soup(soup);
  return hqd::mesh_report_json(hqd::check_soup(soup)).dump();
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
  if (nu < 3 || nv < 3) throw hqd::InvalidInput("make_torus needs nu, nv >= 3");
  if (!(R > r && r > 0.0)) throw hqd::InvalidInput("make_torus needs R > r > 0");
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
        py::arg("uncut_edges") = py::none(), py::arg("triangulation") = "auto", py::arg("solver") = "fast", py::arg("progress") = py::none(),
        "Runs the whole method; returns a dict of numpy arrays and the report as JSON text.");
  m.def("automatic_loops", &automatic_loops, py::arg("vertices"), py::arg("triangles"), py::arg("mode") = "handles",
        "An admissible loop system found automatically: a list of vertex cycles.");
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
