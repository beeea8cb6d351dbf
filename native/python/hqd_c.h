/* hqd_c.h -- the library behind a C ABI, for Pythons the compiled module hqd._native was not
 * built for (hqd/_cnative.py loads libhqd_c.so with ctypes: Blender 5.1+ runs Python 3.13).
 *
 * The same calls as hqd._native (binding_core.h does the work for both): every function returns
 * HQD_OK or an error kind, and on error sets *error to a malloc'd one-line message (free it with
 * hqd_string_free).  Results are opaque: named arrays (row-major, float64 or int64) and a JSON
 * text, valid until hqd_result_free.  Nothing is printed; no global state; any thread.
 * Arrays in: vertices V x 3 float64, triangles F x 3 int64, row-major and contiguous. */
#ifndef HQD_C_H
#define HQD_C_H

#ifdef __cplusplus
extern "C" {
#endif

#define HQD_C_ABI_VERSION 2  /* 2: hqd_automatic_loops takes allow_fewer */

#if defined(__GNUC__)
#define HQD_C_API __attribute__((visibility("default")))
#else
#define HQD_C_API
#endif

enum {
  HQD_OK = 0,
  HQD_ERROR = 1,          /* hqd.Error (and any other failure, e.g. out of memory) */
  HQD_INVALID_INPUT = 2,  /* hqd.InvalidInput */
  HQD_TOPOLOGY_ERROR = 3, /* hqd.TopologyError */
  HQD_SOLVER_ERROR = 4,   /* hqd.SolverError */
  HQD_CANCELLED = 5       /* hqd.Cancelled: the progress callback returned 0 */
};

typedef struct hqd_result hqd_result;
/* Called from the calling thread; return nonzero to go on, 0 to cancel. */
typedef int (*hqd_progress_fn)(void* user, const char* stage, double fraction);

HQD_C_API int hqd_c_abi_version(void);
HQD_C_API const char* hqd_c_version(void);

/* hqd.parameterize.  Loops: n_loops < 0 for none (automatic loops), else loop_sizes[i] vertices
 * each, concatenated in loop_vertices; weights: n_weights < 0 for none (all 1).  uncut_edges:
 * n_uncut vertex pairs.  options_json: {"auto_mode", "v_method", "diffusion", "tolerance",
 * "max_moves", "triangulation", "solver", "poles"}, each optional; an unknown key is an error
 * naming it (hqd/_cnative.py sends "poles" only when it is not the default).  progress may be NULL.
 * Arrays: corner_uv, corner_uv_unit (F x 6), zero_vertices, zero_indices (Z), zero_positions
 * (Z x 3), seam_edges (S x 2), edges (E x 2), edge_values (E).  JSON: {"loops": [[vertices,
 * weight], ...], "automatic_loops": bool, "warnings": [...], "report_json": text}. */
HQD_C_API int hqd_parameterize(const double* vertices, long long n_vertices, const long long* triangles, long long n_triangles,
                     const long long* loop_vertices, const long long* loop_sizes, long long n_loops,
                     const double* weights, long long n_weights, const long long* uncut_edges, long long n_uncut,
                     const char* options_json, hqd_progress_fn progress, void* user, hqd_result** out, char** error);

/* hqd.automatic_loops: arrays "vertices" (all cycles concatenated) and "sizes"; JSON
 * {"shortfall": text}.  allow_fewer != 0: a pants search that gets stuck returns the loops found,
 * with the reason as shortfall (else it is an error). */
HQD_C_API int hqd_automatic_loops(const double* vertices, long long n_vertices, const long long* triangles, long long n_triangles,
                        const char* mode, int allow_fewer, hqd_result** out, char** error);

/* hqd.check_mesh: the JSON text. */
HQD_C_API int hqd_check_mesh(const double* vertices, long long n_vertices, const long long* triangles, long long n_triangles,
                   hqd_result** out, char** error);

/* hqd.generate_surface and hqd.make_torus: arrays "vertices" (V x 3) and "triangles" (F x 3). */
HQD_C_API int hqd_generate_surface(int genus, int resolution, hqd_result** out, char** error);
HQD_C_API int hqd_make_torus(int nu, int nv, double R, double r, hqd_result** out, char** error);

HQD_C_API const char* hqd_result_json(const hqd_result* result);
/* 0 and the array's data, shape and type (is_integer: int64, else float64), or -1 if no such. */
HQD_C_API int hqd_result_array(const hqd_result* result, const char* name, const void** data, long long* rows, long long* cols,
                     int* is_integer);
HQD_C_API void hqd_result_free(hqd_result* result);
HQD_C_API void hqd_string_free(char* s);

#ifdef __cplusplus
}
#endif

#endif /* HQD_C_H */
