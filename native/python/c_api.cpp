// libhqd_c: the C ABI of hqd_c.h over binding_core.h.  Only conversion and error codes here.
#include "hqd_c.h"

#include "binding_core.h"

#include "hqd/errors.h"
#include "hqd/generate.h"
#include "hqd/mesh_io.h"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <new>
#include <string>
#include <vector>

struct hqd_result {
  struct Array {
    std::vector<double> real;
    std::vector<long long> integer;
    long long rows = 0, cols = 1;
    bool is_integer = false;
  };
  std::map<std::string, Array> arrays;
  std::string json = "{}";

  void put(const std::string& name, std::vector<double> values, long long cols) {
    Array& a = arrays[name];
    a.rows = cols > 0 ? static_cast<long long>(values.size()) / cols : 0;
    a.cols = cols;
    a.real = std::move(values);
  }
  void put(const std::string& name, std::vector<long long> values, long long cols) {
    Array& a = arrays[name];
    a.rows = cols > 0 ? static_cast<long long>(values.size()) / cols : 0;
    a.cols = cols;
    a.integer = std::move(values);
    a.is_integer = true;
  }
};

namespace {

char* copy_string(const std::string& s) {
  char* out = static_cast<char*>(std::malloc(s.size() + 1));
  if (out) std::memcpy(out, s.c_str(), s.size() + 1);
  return out;
}

// Runs f, which fills a new result; translates the library's exceptions into error codes.
template <class F>
int guarded(hqd_result** out, char** error, F&& f) {
  if (out) *out = nullptr;
  if (error) *error = nullptr;
  auto fail = [&](int code, const std::string& message) {
    if (error) *error = copy_string(message);
    return code;
  };
  if (!out) return fail(HQD_INVALID_INPUT, "no place for the result (out is NULL)");
  try {
    auto r = std::make_unique<hqd_result>();
    f(*r);
    *out = r.release();
    return HQD_OK;
  } catch (const hqd::InvalidInput& e) {
    return fail(HQD_INVALID_INPUT, e.what());
  } catch (const hqd::TopologyError& e) {
    return fail(HQD_TOPOLOGY_ERROR, e.what());
  } catch (const hqd::SolverError& e) {
    return fail(HQD_SOLVER_ERROR, e.what());
  } catch (const hqd::Cancelled& e) {
    return fail(HQD_CANCELLED, e.what());
  } catch (const hqd::Error& e) {
    return fail(HQD_ERROR, e.what());
  } catch (const nlohmann::json::exception& e) {
    return fail(HQD_INVALID_INPUT, std::string("options: ") + e.what());
  } catch (const std::bad_alloc&) {
    return fail(HQD_ERROR, "out of memory");
  } catch (const std::exception& e) {
    return fail(HQD_ERROR, std::string("internal error: ") + e.what());
  }
}

hqd::MeshSoup soup_of_arrays(const double* vertices, long long n_vertices, const long long* triangles, long long n_triangles) {
  if (n_vertices < 0 || n_triangles < 0) throw hqd::InvalidInput("negative array sizes");
  if ((n_vertices > 0 && !vertices) || (n_triangles > 0 && !triangles)) throw hqd::InvalidInput("missing arrays");
  return hqd::binding::soup_from_arrays(vertices, n_vertices, triangles, n_triangles);
}

void put_mesh(hqd_result& r, const hqd::TriMesh& mesh) {
  const auto soup = hqd::soup_of(mesh);
  std::vector<double> v;
  std::vector<long long> t;
  for (const auto& p : soup.points) v.insert(v.end(), {p[0], p[1], p[2]});
  for (const auto& f : soup.triangles) t.insert(t.end(), {f[0], f[1], f[2]});
  r.put("vertices", std::move(v), 3);
  r.put("triangles", std::move(t), 3);
}

std::vector<double> flat(const hqd::CornerUvs& uv) {
  std::vector<double> out;
  out.reserve(uv.size() * 6);
  for (const auto& f : uv)
    for (const auto& z : f) out.insert(out.end(), {z[0], z[1]});
  return out;
}

std::vector<long long> flat(const std::vector<std::array<long long, 2>>& pairs) {
  std::vector<long long> out;
  for (const auto& p : pairs) out.insert(out.end(), {p[0], p[1]});
  return out;
}

}  // namespace

extern "C" {

int hqd_c_abi_version(void) { return HQD_C_ABI_VERSION; }

const char* hqd_c_version(void) {
#ifdef HQD_VERSION
  return HQD_VERSION;
#else
  return "0";
#endif
}

int hqd_parameterize(const double* vertices, long long n_vertices, const long long* triangles, long long n_triangles,
                     const long long* loop_vertices, const long long* loop_sizes, long long n_loops,
                     const double* weights, long long n_weights, const long long* uncut_edges, long long n_uncut,
                     const char* options_json, hqd_progress_fn progress, void* user, hqd_result** out, char** error) {
  return guarded(out, error, [&](hqd_result& res) {
    const hqd::MeshSoup soup = soup_of_arrays(vertices, n_vertices, triangles, n_triangles);
    // No vertex array is needed where every loop is empty (the loops' check then names them).
    if ((n_loops > 0 && !loop_sizes) || (n_weights > 0 && !weights) || (n_uncut > 0 && !uncut_edges))
      throw hqd::InvalidInput("missing arrays");
    if (n_uncut < 0) throw hqd::InvalidInput("negative array sizes");
    std::vector<std::vector<long long>> loops;
    for (long long i = 0, at = 0; i < n_loops; ++i) {
      if (loop_sizes[i] < 0) throw hqd::InvalidInput("loop " + std::to_string(i) + " has a negative size");
      if (loop_sizes[i] > 0 && !loop_vertices) throw hqd::InvalidInput("missing arrays");
      loops.emplace_back(loop_vertices + at, loop_vertices + at + loop_sizes[i]);
      at += loop_sizes[i];
    }
    std::vector<double> w(weights, weights + std::max(0LL, n_weights));
    const auto in_loops = hqd::binding::loops_from(n_loops >= 0 ? &loops : nullptr, n_weights >= 0 ? &w : nullptr,
                                                   soup.points.size());
    hqd::binding::ParameterizeArgs a;
    const nlohmann::json j = nlohmann::json::parse(options_json && *options_json ? options_json : "{}");
    if (!j.is_object()) throw hqd::InvalidInput("options must be a JSON object");
    for (const auto& [key, value] : j.items()) {
      if (key == "auto_mode") a.auto_mode = value.get<std::string>();
      else if (key == "v_method") a.v_method = value.get<std::string>();
      else if (key == "diffusion") a.diffusion = value.get<std::string>();
      else if (key == "triangulation") a.triangulation = value.get<std::string>();
      else if (key == "solver") a.solver = value.get<std::string>();
      else if (key == "poles") a.poles = value.get<std::string>();
      else if (key == "coarse_to_fine") a.coarse_to_fine = value.get<std::string>();
      else if (key == "tolerance") a.tolerance = value.get<double>();
      else if (key == "max_moves") a.max_moves = value.get<long long>();
      else throw hqd::InvalidInput("unknown option '" + key + "'");
    }
    for (long long i = 0; i < n_uncut; ++i) a.uncut_edges.push_back({uncut_edges[2 * i], uncut_edges[2 * i + 1]});
    hqd::ParameterizeOptions o = hqd::binding::parameterize_options(a, soup.points.size());
    if (progress)
      o.foliate.diffusion.progress = [progress, user](const hqd::Progress& p) {
        return progress(user, p.stage.c_str(), p.fraction) != 0;
      };
    const hqd::binding::ParameterizeOutput po = hqd::binding::run_parameterize(soup, in_loops, o);
    const hqd::ParameterizeResult& r = po.result;
    res.put("corner_uv", flat(po.corner_uv), 6);
    res.put("corner_uv_unit", flat(po.corner_uv_unit), 6);
    std::vector<long long> zv, zi;
    std::vector<double> zp;
    for (const auto& z : r.coords.zeros) {
      zv.push_back(z.vertex);
      zi.push_back(z.index);
      zp.insert(zp.end(), {z.position[0], z.position[1], z.position[2]});
    }
    res.put("zero_vertices", std::move(zv), 1);
    res.put("zero_indices", std::move(zi), 1);
    res.put("zero_positions", std::move(zp), 3);
    res.put("seam_edges", flat(po.seam_edges), 2);
    res.put("edges", flat(po.edges), 2);
    res.put("edge_values", std::vector<double>(r.foliation.diffusion.values), 1);
    nlohmann::json info;
    info["loops"] = nlohmann::json::array();
    for (const auto& L : r.loops) info["loops"].push_back({L.vertices, L.weight});
    info["automatic_loops"] = r.automatic_loops;
    info["warnings"] = r.warnings;
    info["report_json"] = po.report_json;
    res.json = info.dump();
  });
}

int hqd_automatic_loops(const double* vertices, long long n_vertices, const long long* triangles, long long n_triangles,
                        const char* mode, int allow_fewer, hqd_result** out, char** error) {
  return guarded(out, error, [&](hqd_result& res) {
    const auto found = hqd::binding::run_automatic_loops(soup_of_arrays(vertices, n_vertices, triangles, n_triangles),
                                                         mode ? mode : "handles", allow_fewer != 0);
    res.json = nlohmann::json{{"shortfall", found.shortfall}}.dump();
    std::vector<long long> all, sizes;
    for (const auto& L : found.cycles) {
      all.insert(all.end(), L.begin(), L.end());
      sizes.push_back(static_cast<long long>(L.size()));
    }
    res.put("vertices", std::move(all), 1);
    res.put("sizes", std::move(sizes), 1);
  });
}

int hqd_check_mesh(const double* vertices, long long n_vertices, const long long* triangles, long long n_triangles,
                   hqd_result** out, char** error) {
  return guarded(out, error, [&](hqd_result& res) {
    res.json = hqd::binding::run_check_mesh(soup_of_arrays(vertices, n_vertices, triangles, n_triangles));
  });
}

int hqd_generate_surface(int genus, int resolution, hqd_result** out, char** error) {
  return guarded(out, error, [&](hqd_result& res) {
    hqd::GenerateOptions o;
    o.genus = genus;
    o.resolution = resolution;
    put_mesh(res, hqd::generate_surface(o));
  });
}

int hqd_make_torus(int nu, int nv, double R, double r, hqd_result** out, char** error) {
  return guarded(out, error, [&](hqd_result& res) {
    put_mesh(res, hqd::make_torus(nu, nv, R, r));
  });
}

const char* hqd_result_json(const hqd_result* result) { return result ? result->json.c_str() : "{}"; }

int hqd_result_array(const hqd_result* result, const char* name, const void** data, long long* rows, long long* cols,
                     int* is_integer) {
  if (!result || !name) return -1;
  const auto it = result->arrays.find(name);
  if (it == result->arrays.end()) return -1;
  const auto& a = it->second;
  if (data) *data = a.is_integer ? static_cast<const void*>(a.integer.data()) : static_cast<const void*>(a.real.data());
  if (rows) *rows = a.rows;
  if (cols) *cols = a.cols;
  if (is_integer) *is_integer = a.is_integer ? 1 : 0;
  return 0;
}

void hqd_result_free(hqd_result* result) { delete result; }

void hqd_string_free(char* s) { std::free(s); }

}  // extern "C"
