// The C ABI of libhqd_c.so (native/python/hqd_c.h), called as C would: error codes and messages
// for bad arguments (never a crash), a genus-1 and a genus-2 run whose arrays have the shapes the
// header promises and the math of the result (index sum 4 - 4g, UVs in the unit square).
#include "hqd_c.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace {

struct Mesh {
  std::vector<double> v;
  std::vector<long long> t;
};

// Takes ownership of a result; frees it at scope end.
struct Owned {
  hqd_result* r = nullptr;
  ~Owned() { hqd_result_free(r); }
};

Mesh mesh_of(hqd_result* r) {
  const void* data = nullptr;
  long long rows = 0, cols = 0;
  int is_int = -1;
  Mesh m;
  EXPECT_EQ(hqd_result_array(r, "vertices", &data, &rows, &cols, &is_int), 0);
  EXPECT_EQ(cols, 3);
  EXPECT_EQ(is_int, 0);
  m.v.assign(static_cast<const double*>(data), static_cast<const double*>(data) + rows * cols);
  EXPECT_EQ(hqd_result_array(r, "triangles", &data, &rows, &cols, &is_int), 0);
  EXPECT_EQ(is_int, 1);
  m.t.assign(static_cast<const long long*>(data), static_cast<const long long*>(data) + rows * cols);
  return m;
}

// The error code and message of a failed call (message freed).  `message` by reference: it is
// read after the call has set it (an argument's value could be taken before the call runs).
std::pair<int, std::string> failure(int code, char*& message) {
  std::string text = message ? message : "";
  hqd_string_free(message);
  message = nullptr;
  return {code, text};
}

int stop_at_stage3(void* user, const char* stage, double) {
  ++*static_cast<int*>(user);
  return std::string(stage) != "stage3";
}

}  // namespace

TEST(CApi, VersionAndBadArguments) {
  EXPECT_EQ(hqd_c_abi_version(), HQD_C_ABI_VERSION);
  EXPECT_STRNE(hqd_c_version(), "");
  hqd_result* r = nullptr;
  char* err = nullptr;
  auto [code, text] = failure(hqd_make_torus(2, 5, 1.0, 0.3, &r, &err), err);
  EXPECT_EQ(code, HQD_INVALID_INPUT);
  EXPECT_EQ(text, "make_torus: nu 2 < 3");
  EXPECT_EQ(r, nullptr);
  // NULL arrays with sizes, a NULL result slot, a vertex out of range, unknown options.
  EXPECT_EQ(failure(hqd_check_mesh(nullptr, 3, nullptr, 1, &r, &err), err).first, HQD_INVALID_INPUT);
  EXPECT_EQ(failure(hqd_check_mesh(nullptr, 0, nullptr, 0, nullptr, &err), err).first, HQD_INVALID_INPUT);
  const double v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const long long t[3] = {0, 1, 7};
  const auto oob = failure(hqd_check_mesh(v, 3, t, 1, &r, &err), err);
  EXPECT_EQ(oob.first, HQD_INVALID_INPUT);
  EXPECT_EQ(oob.second, "triangle 0 refers to vertex 7, but there are 3 vertices");
  Owned torus;
  ASSERT_EQ(hqd_make_torus(24, 10, 1.0, 0.4, &torus.r, &err), HQD_OK);
  const Mesh m = mesh_of(torus.r);
  const long long nv = static_cast<long long>(m.v.size() / 3), nt = static_cast<long long>(m.t.size() / 3);
  auto run = [&](const char* options, long long n_loops, const long long* sizes) {
    return failure(hqd_parameterize(m.v.data(), nv, m.t.data(), nt, nullptr, sizes, n_loops, nullptr, -1, nullptr, 0,
                                    options, nullptr, nullptr, &r, &err),
                   err);
  };
  EXPECT_EQ(run("{\"solver\": \"quick\"}", -1, nullptr).second, "solver must be 'fast' or 'whitehead', got 'quick'");
  EXPECT_EQ(run("{\"speed\": 1}", -1, nullptr).second, "unknown option 'speed'");
  EXPECT_EQ(run("{\"tolerance\": \"small\"}", -1, nullptr).first, HQD_INVALID_INPUT);
  EXPECT_EQ(run("[1", -1, nullptr).first, HQD_INVALID_INPUT);
  const long long sizes[1] = {3};
  EXPECT_EQ(run("{}", 1, sizes).second, "missing arrays");
  EXPECT_EQ(r, nullptr);
  // A genus-0 mesh: a topology error naming the genus.
  Owned octa;
  const double ov[18] = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
  const long long ot[24] = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  const auto g0 = failure(hqd_automatic_loops(ov, 6, ot, 8, "handles", 0, &octa.r, &err), err);
  EXPECT_EQ(g0.first, HQD_TOPOLOGY_ERROR) << g0.second;
  EXPECT_NE(g0.second.find("genus"), std::string::npos) << g0.second;
}

TEST(CApi, ParameterizesGenusTwoWithProgressAndCancel) {
  Owned surface;
  char* err = nullptr;
  ASSERT_EQ(hqd_generate_surface(2, 10, &surface.r, &err), HQD_OK);
  const Mesh m = mesh_of(surface.r);
  const long long nv = static_cast<long long>(m.v.size() / 3), nt = static_cast<long long>(m.t.size() / 3);
  Owned loops;
  ASSERT_EQ(hqd_automatic_loops(m.v.data(), nv, m.t.data(), nt, "handles", 0, &loops.r, &err), HQD_OK);
  const void *lv = nullptr, *ls = nullptr;
  long long rows = 0, cols = 0, n_loops = 0;
  int is_int = 0;
  ASSERT_EQ(hqd_result_array(loops.r, "vertices", &lv, &rows, &cols, &is_int), 0);
  ASSERT_EQ(hqd_result_array(loops.r, "sizes", &ls, &n_loops, &cols, &is_int), 0);
  ASSERT_EQ(n_loops, 2);
  const double weights[2] = {1.0, 2.0};
  int calls = 0;
  Owned out;
  ASSERT_EQ(hqd_parameterize(m.v.data(), nv, m.t.data(), nt, static_cast<const long long*>(lv),
                             static_cast<const long long*>(ls), n_loops, weights, 2, nullptr, 0, "{\"tolerance\": 1e-6}",
                             nullptr, nullptr, &out.r, &err),
            HQD_OK)
      << (err ? err : "");
  const void* data = nullptr;
  ASSERT_EQ(hqd_result_array(out.r, "corner_uv_unit", &data, &rows, &cols, &is_int), 0);
  EXPECT_EQ(rows, nt);
  EXPECT_EQ(cols, 6);
  EXPECT_EQ(is_int, 0);
  const double* uv = static_cast<const double*>(data);
  for (long long i = 0; i < rows * cols; ++i) {
    ASSERT_TRUE(std::isfinite(uv[i]));
    EXPECT_GE(uv[i], -1e-12);
    EXPECT_LE(uv[i], 1 + 1e-12);
  }
  ASSERT_EQ(hqd_result_array(out.r, "zero_indices", &data, &rows, &cols, &is_int), 0);
  EXPECT_EQ(is_int, 1);
  long long index_sum = 0;
  for (long long i = 0; i < rows; ++i) index_sum += static_cast<const long long*>(data)[i];
  EXPECT_EQ(index_sum, -4);
  EXPECT_EQ(hqd_result_array(out.r, "no such array", &data, &rows, &cols, &is_int), -1);
  const std::string json = hqd_result_json(out.r);
  EXPECT_NE(json.find("\"report_json\""), std::string::npos);
  EXPECT_NE(json.find("\"automatic_loops\":false"), std::string::npos) << json.substr(0, 200);
  // The progress callback is called, and returning 0 cancels with HQD_CANCELLED and no result.
  hqd_result* none = nullptr;
  const auto cancelled =
      failure(hqd_parameterize(m.v.data(), nv, m.t.data(), nt, nullptr, nullptr, -1, nullptr, -1, nullptr, 0, nullptr,
                               stop_at_stage3, &calls, &none, &err),
              err);
  EXPECT_EQ(cancelled.first, HQD_CANCELLED) << cancelled.second;
  EXPECT_EQ(none, nullptr);
  EXPECT_GT(calls, 0);
}
