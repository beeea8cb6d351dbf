// Benchmark of the diffusion (not a test): three-step versus GTP, Fast versus Whitehead.
//
//   bench_diffusion scaling  [--cap MOVES] [--tol T] MESH_OR_GENERATOR...
//   bench_diffusion robustness [--configs N] [--tol T] [--cap MOVES] MESH...
//   bench_diffusion compare [--configs N] [--tol T] [--cap MOVES] [--warm T] [--repair MOVES]
//                           [--sweep MOVES] [--only whitehead|fast] [--cholmod] MESH...
//   bench_diffusion series [--tol T] [--whitehead-up-to NV] [--uv] MESH_OR_GENERATOR...
//   bench_diffusion kernel [--tol T] MESH_OR_GENERATOR...
//   bench_diffusion factor [--threads N] MESH_OR_GENERATOR...
//   bench_diffusion polish [--tol T] [--start-tol T] [--polish-tol T] [--cap MOVES] MESH_OR_GENERATOR...
//   (compare and series also take --fixed-zero-spokes: the first Fast rule, --no-absorb: Fast
//   without absorbing stuck poles, --no-pole-repair: Fast without pole_repair.h, and --no-local:
//   every Fast round solving the whole mesh, --local-rounds N: N patch rounds between two
//   whole-mesh ones (FastDiffusionOptions::local_rounds), --no-first-patch: the first round
//   solving the whole mesh (FastDiffusionOptions::first_round_patch), all for
//   comparison; every mode takes --triangulation clamp|intrinsic|auto, default clamp: the input
//   triangulation, and --loops handles|tunnels|pants: that automatic system instead of the
//   shuffled configurations, and --stage1-tol T: DiffusionOptions::stage1_tolerance, 1 for
//   stage 1 stopping at the final tolerance as it did before that option)
//
// A mesh argument is a file, or "gen:G:RES" for generate_surface({G, RES}), or "gen:G:RES:S" for
// that mesh split S times at its edge midpoints (subdivide_midpoints; 4^S times the faces).
// Fast runs take the coarse-to-fine start wherever it applies (FoliateOptions::coarse_to_fine);
// --no-coarse-to-fine turns it off, for comparison, and --subdivision-only keeps only the
// subdivision route (no intrinsic coarsening, FoliateOptions::coarse_intrinsic); with --no-escape
// a run from a start is given up on any pole stage 2 leaves (FoliateOptions::escape_start_poles).
// `scaling` uses the first automatic loop of each mesh; it prints a Markdown table of vertices,
// moves, energy, seconds, poles and zeros per method.  `robustness` runs N automatic loop
// configurations per mesh and counts how many end with poles under each method.
// `compare` runs the three-step diffusion with both solvers (Whitehead, Fast) on the first N
// automatic configurations (default 1) of each mesh, each run in a child process so that its peak
// memory (ru_maxrss) is its own; it prints seconds, moves, solves, energy, the relative energy gap
// to Whitehead, the largest edge difference (relative to the largest weight), whether the zeros
// are the same vertices / faces, zeros, poles, invalid faces and peak memory.  `series` runs Fast
// (and Whitehead up to NV vertices) on each mesh, with the seconds of stage 1 among the total, and
// fits seconds ~ n^p by least squares in log-log;
// with --uv it also times natural_coordinates() on the result (loops to UVs = both).
// `kernel` times the single-vertex kernels of every Whitehead move, optimal_move and
// vertex_index (foliation.h), over every vertex of each mesh's Fast foliation: 100 passes, best
// of 3, in nanoseconds per vertex (a checksum of their outputs beside it, to compare builds).
// `factor` times the numeric LDLT factorization of each mesh's cotan Laplacian (weights clamped
// to 1e-6 of the mean, the solves' relative diagonal shift of 1e-12) in the nested-dissection
// order the solves use, on 1 to N threads (default: the machine's, at most 8;
// native/src/parallel_ldlt.h): best of 3 after one unmeasured factorization, and whether every
// thread count gives the 1-thread factor bit for bit.
// `polish` runs Fast on each mesh's first configuration at --tol, then the Whitehead solver's free
// diffusion (DiffusionMethod::Gtp: every vertex, single-vertex descent moves, no solve) at
// --polish-tol (default --tol / 100) on the triangulation Fast diffused on, from Fast's result,
// or with --start-tol from Fast stopped at that looser tolerance (another foliation of the class).
// Where Whitehead from F(0) does not converge within its move budget (30k vertices and more),
// this is the check that Fast's foliation is the one Whitehead's moves reach or stay at: the
// largest relative step on Fast's result (the stopping rule's measure), the moves and seconds
// the polish took, its energy gap to Fast's, the largest edge difference to Fast's (relative to
// the largest weight), whether the zeros are Fast's vertices / faces, and the poles.
#include "hqd/errors.h"
#include "hqd/generate.h"
#include "hqd/loop_search.h"
#include "hqd/natural_coords.h"
#include "hqd/pipeline.h"
#include "hqd/subdivision.h"

#include "parallel_ldlt.h"
#ifdef HQD_HAVE_METIS
#include "metis_ordering.h"
#endif

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

using namespace hqd;

namespace {

LoadedMesh load(const std::string& arg) {
  if (arg.rfind("gen:", 0) == 0) {
    int g = 0, res = 0;
    int splits = 0;
    const int n = std::sscanf(arg.c_str(), "gen:%d:%d:%d", &g, &res, &splits);
    if (n < 2 || splits < 0 || splits > 4) throw InvalidInput("bad generator spec " + arg);
    MeshSoup s = soup_of(generate_surface({g, res}));
    for (int i = 0; i < splits; ++i) s = subdivide_midpoints(s, build_connectivity(build_mesh(s)));
    return load_mesh(s);
  }
  return load_mesh(arg);
}

std::string label(const std::string& arg) {
  const auto slash = arg.find_last_of('/');
  return slash == std::string::npos ? arg : arg.substr(slash + 1);
}

// --loops handles|tunnels|pants: every mode runs that automatic system (one configuration)
// instead of the shuffled admissible configurations.
std::string g_loops;

std::vector<std::vector<Loop>> configurations(const LoadedMesh& m, int how_many, unsigned seed) {
  const Connectivity c = build_connectivity(m.mesh);
  if (!g_loops.empty()) return {automatic_loops(m.mesh, c, m.report.genus, {parse_auto_loop_mode(g_loops)})};
  return admissible_configurations(m.mesh, c, m.report.genus, how_many, seed);
}

// The triangulation every run diffuses on (--triangulation; default clamp: the tables in
// docs/benchmarks.md measure the diffusion on the input triangulation, where Whitehead and Fast
// see the same mesh and weights).
Triangulation g_triangulation = Triangulation::Clamp;

// --stage1-tol T: DiffusionOptions::stage1_tolerance (stage 1 stops at min(tol, T)); 1 gives
// the rule before it existed, stage 1 stopping at the final tolerance.
double g_stage1_tolerance = DiffusionOptions{}.stage1_tolerance;

FoliateResult run(const LoadedMesh& m, const std::vector<Loop>& loops, DiffusionMethod method, double tol, long long cap,
                  DiffusionSolver solver = DiffusionSolver::Whitehead) {
  FoliateOptions o;
  o.diffusion.method = method;
  o.diffusion.solver = solver;
  o.diffusion.tolerance = tol;
  o.diffusion.stage1_tolerance = g_stage1_tolerance;
  o.diffusion.max_moves = cap;
  o.triangulation = g_triangulation;
  return foliate(m.mesh, m.report, loops, o);
}

int scaling(const std::vector<std::string>& meshes, double tol, long long cap) {
  std::printf("| mesh | genus | vertices | method | moves | moves/vertex | energy | seconds | converged | poles | zeros |\n");
  std::printf("|---|---:|---:|---|---:|---:|---:|---:|---|---:|---:|\n");
  for (const auto& arg : meshes) {
    const auto m = load(arg);
    const auto configs = configurations(m, 1, 1);
    if (configs.empty()) continue;
    for (auto method : {DiffusionMethod::ThreeStep, DiffusionMethod::Gtp}) {
      const auto r = run(m, configs[0], method, tol, cap);
      std::printf("| %s | %d | %d | %s | %lld | %.0f | %.9g | %.2f | %s | %zu | %zu |\n", label(arg).c_str(),
                  m.report.genus, m.report.vertices, method == DiffusionMethod::Gtp ? "gtp" : "three-step",
                  r.diffusion.moves, static_cast<double>(r.diffusion.moves) / m.report.vertices, r.diffusion.energy,
                  r.seconds_total, r.diffusion.converged ? "yes" : (cap > 0 && r.diffusion.moves >= cap ? "no (cap)" : "no (stalled)"), r.singularities.poles.size(),
                  r.singularities.zeros.size());
      std::fflush(stdout);
    }
  }
  return 0;
}

int robustness(const std::vector<std::string>& meshes, int n, double tol, long long cap) {
  std::printf("| mesh | genus | configurations | three-step with poles | GTP with poles | three-step not converged | GTP not converged | GTP energy above three-step (>1e-4 rel.) |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|\n");
  int total = 0, tp = 0, gp = 0;
  for (const auto& arg : meshes) {
    const auto m = load(arg);
    const auto configs = configurations(m, n, 7);
    int t_poles = 0, g_poles = 0, t_nc = 0, g_nc = 0, g_higher = 0;
    for (const auto& loops : configs) {
      const auto t = run(m, loops, DiffusionMethod::ThreeStep, tol, cap);
      const auto g = run(m, loops, DiffusionMethod::Gtp, tol, cap);
      t_poles += !t.singularities.poles.empty();
      g_poles += !g.singularities.poles.empty();
      t_nc += !t.diffusion.converged;
      g_nc += !g.diffusion.converged;
      g_higher += g.diffusion.energy > t.diffusion.energy * (1 + 1e-4);
    }
    std::printf("| %s | %d | %zu | %d | %d | %d | %d | %d |\n", label(arg).c_str(), m.report.genus, configs.size(), t_poles,
                g_poles, t_nc, g_nc, g_higher);
    std::fflush(stdout);
    total += static_cast<int>(configs.size());
    tp += t_poles;
    gp += g_poles;
  }
  std::printf("| **all** | | %d | %d | %d | | | |\n", total, tp, gp);
  return 0;
}


// One run of foliate() in a child process, so that its peak memory is its own.
struct Outcome {
  bool ok = false;
  double seconds = 0.0;        // foliate(), loops to foliation
  double solve_seconds = 0.0;  // Fast: assembling and factorizing
  double stage1_seconds = 0.0; // stage 1 (Fast: its sweeps and their solves)
  long long moves = 0;
  int solves = 0, rounds = 0;
  double energy = 0.0;
  bool converged = false;
  int poles = 0, invalid = 0;
  std::vector<std::pair<int, int>> zeros;  // (is_face, id) on the triangulation diffused on
  std::vector<double> values;              // on the triangulation diffused on
  double peak_mib = 0.0;
  bool fell_back = false;      // Fast redone by Whitehead
  int coarse_levels = 0;       // FoliateResult::coarse_levels (solves and rounds are the top level's)
  double uv_seconds = -1.0;    // --uv: natural_coordinates() after foliate(); < 0 if not run
  double qc_mean = 0.0;        // --uv
};

template <class T>
void put(int fd, const T* p, size_t n) {
  const char* c = reinterpret_cast<const char*>(p);
  size_t left = n * sizeof(T);
  while (left > 0) {
    const ssize_t w = ::write(fd, c, left);
    if (w <= 0) _exit(3);
    c += w;
    left -= static_cast<size_t>(w);
  }
}
template <class T>
bool get(int fd, T* p, size_t n) {
  char* c = reinterpret_cast<char*>(p);
  size_t left = n * sizeof(T);
  while (left > 0) {
    const ssize_t r = ::read(fd, c, left);
    if (r <= 0) return false;
    c += r;
    left -= static_cast<size_t>(r);
  }
  return true;
}

Outcome run_child(const LoadedMesh& m, const std::vector<Loop>& loops, const FoliateOptions& o, bool uv = false) {
  int fds[2];
  if (::pipe(fds) != 0) throw SolverError("pipe failed");
  std::fflush(stdout);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    try {
      const auto r = foliate(m.mesh, m.report, loops, o);
      const auto& sing = r.intrinsic ? r.working_singularities : r.singularities;
      const auto& vals = r.intrinsic ? r.working_values : r.diffusion.values;
      double uv_seconds = -1.0, qc_mean = 0.0;
      // (On an intrinsic triangulation with flips the UVs need parameterize()'s transfer: not timed here.)
      if (uv && r.singularities.poles.empty() && !(r.intrinsic && !r.working.flips.empty())) {
        // Loops to UVs: the natural coordinates as parameterize() runs them (the paper's dual
        // weights are not needed for the default lsq v).
        const auto t0 = std::chrono::steady_clock::now();
        NaturalCoordsOptions co;  // as parameterize() sets it
        co.vertex_order = r.diffusion.elimination_order;
        const auto nc = natural_coordinates(m.mesh, r.conn, r.diffusion.values, r.singularities.zeros, r.tau, co);
        uv_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        qc_mean = nc.metrics.qc_mean;
      }
      const double d[6] = {r.seconds_total, r.diffusion.solve_seconds, r.diffusion.energy, r.diffusion.stages[0].seconds,
                           uv_seconds, qc_mean};
      const long long l[9] = {r.diffusion.moves, r.diffusion.solves, r.diffusion.rounds, r.diffusion.converged,
                              static_cast<long long>(sing.poles.size()), sing.invalid_faces,
                              static_cast<long long>(sing.zeros.size()), r.diffusion.fell_back, r.coarse_levels};
      put(fds[1], d, 6);
      put(fds[1], l, 9);
      for (const auto& z : sing.zeros) {
        const int zz[2] = {z.is_face ? 1 : 0, z.id};
        put(fds[1], zz, 2);
      }
      const long long nv = static_cast<long long>(vals.size());
      put(fds[1], &nv, 1);
      put(fds[1], vals.data(), vals.size());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      _exit(2);
    }
    ::close(fds[1]);
    _exit(0);
  }
  ::close(fds[1]);
  Outcome out;
  double d[6];
  long long l[9];
  if (get(fds[0], d, 6) && get(fds[0], l, 9)) {
    out.coarse_levels = static_cast<int>(l[8]);
    out.uv_seconds = d[4];
    out.qc_mean = d[5];
    out.fell_back = l[7] != 0;
    out.seconds = d[0];
    out.solve_seconds = d[1];
    out.stage1_seconds = d[3];
    out.energy = d[2];
    out.moves = l[0];
    out.solves = static_cast<int>(l[1]);
    out.rounds = static_cast<int>(l[2]);
    out.converged = l[3] != 0;
    out.poles = static_cast<int>(l[4]);
    out.invalid = static_cast<int>(l[5]);
    out.zeros.resize(l[6]);
    bool ok = true;
    for (auto& z : out.zeros) {
      int zz[2];
      ok = ok && get(fds[0], zz, 2);
      z = {zz[0], zz[1]};
    }
    long long nv = 0;
    ok = ok && get(fds[0], &nv, 1);
    out.values.resize(nv);
    ok = ok && get(fds[0], out.values.data(), out.values.size());
    out.ok = ok;
  }
  ::close(fds[0]);
  int status = 0;
  struct rusage ru;
  ::wait4(pid, &status, 0, &ru);
  out.ok = out.ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  out.peak_mib = ru.ru_maxrss / 1024.0;  // kilobytes on Linux
  std::sort(out.zeros.begin(), out.zeros.end());
  return out;
}

struct FastKnobs {
  double warm = -1.0;      // < 0: the default
  long long repair = -1;   // < 0: the default
  long long sweep = -1;    // < 0: the default
  std::string only;        // "whitehead" or "fast": run one solver only (compare)
  FastFactorization factorization = FastFactorization::Auto;
  bool fixed_zero_spokes = false;  // --fixed-zero-spokes: the first Fast rule (comparison)
  bool no_absorb = false;          // --no-absorb: Fast without absorbing stuck poles (comparison)
  bool no_pole_repair = false;     // --no-pole-repair: Fast without pole_repair.h (comparison)
  bool no_local = false;           // --no-local: every Fast round solves the whole mesh (comparison)
  int local_rounds = -1;           // --local-rounds N: FastDiffusionOptions::local_rounds (< 0: default)
  bool no_first_patch = false;     // --no-first-patch: the first round solves the whole mesh (comparison)
  bool no_c2f = false;             // --no-coarse-to-fine: FoliateOptions::coarse_to_fine off
  bool subdivision_only = false;   // --subdivision-only: FoliateOptions::coarse_intrinsic off
  bool no_escape = false;          // --no-escape: FoliateOptions::escape_start_poles off
  bool uv = false;                 // --uv (series): also time the natural coordinates
};

FoliateOptions solver_options(DiffusionSolver solver, double tol, long long cap, const FastKnobs& k) {
  FoliateOptions o;
  o.diffusion.method = DiffusionMethod::ThreeStep;
  o.diffusion.solver = solver;
  o.diffusion.tolerance = tol;
  o.diffusion.stage1_tolerance = g_stage1_tolerance;
  o.diffusion.max_moves = cap;
  if (k.warm >= 0.0) o.diffusion.fast.warm_tolerance = k.warm;
  if (k.repair >= 0) o.diffusion.fast.repair_moves = k.repair;
  if (k.sweep >= 0) o.diffusion.fast.sweep_moves = k.sweep;
  o.diffusion.fast.factorization = k.factorization;
  o.diffusion.fast.move_zero_spoke_vertices = !k.fixed_zero_spokes;
  o.diffusion.fast.absorb_stuck_poles = !k.no_absorb;
  if (k.no_pole_repair) o.diffusion.fast.pole_repair_passes = 0;
  if (k.no_local) o.diffusion.fast.local_rounds = 0;
  if (k.local_rounds >= 0) o.diffusion.fast.local_rounds = k.local_rounds;
  if (k.no_first_patch) o.diffusion.fast.first_round_patch = false;
  o.triangulation = g_triangulation;
  o.coarse_to_fine = !k.no_c2f;
  o.coarse_intrinsic = !k.subdivision_only;
  o.escape_start_poles = !k.no_escape;
  return o;
}

int compare(const std::vector<std::string>& meshes, int n, double tol, long long cap, const FastKnobs& k) {
  std::printf("| mesh | genus | vertices | loops | solver | seconds | moves | moves/vertex | solves | rounds | energy | "
              "energy gap | max edge diff | same zeros | zeros | poles | invalid faces | converged | peak MiB |\n");
  std::printf("|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---|---:|\n");
  for (const auto& arg : meshes) {
    const auto m = load(arg);
    const auto configs = configurations(m, n, 1);
    for (const auto& loops : configs) {
      const Outcome w = k.only == "fast" ? Outcome{} : run_child(m, loops, solver_options(DiffusionSolver::Whitehead, tol, cap, k));
      const Outcome f = k.only == "whitehead" ? Outcome{} : run_child(m, loops, solver_options(DiffusionSolver::Fast, tol, cap, k));
      double wmax = 0.0;
      for (const auto& L : loops) wmax = std::max(wmax, L.weight);
      for (const Outcome* o : {&w, &f}) {
        const bool fast = o == &f;
        if (!k.only.empty() && k.only != (fast ? "fast" : "whitehead")) continue;
        if (!o->ok) {
          std::printf("| %s | %d | %d | %zu | %s | failed | | | | | | | | | | | | | |\n", label(arg).c_str(), m.report.genus,
                      m.report.vertices, loops.size(), fast ? "fast" : "whitehead");
          continue;
        }
        double diff = 0.0;
        if (w.ok && o->values.size() == w.values.size())
          for (size_t e = 0; e < w.values.size(); ++e) diff = std::max(diff, std::abs(o->values[e] - w.values[e]) / wmax);
        const double gap = w.ok ? (o->energy - w.energy) / w.energy : 0.0;
        std::printf("| %s | %d | %d | %zu | %s | %.3f | %lld | %.1f | %d | %d | %.12g | %.2e | %.2e | %s | %zu | %d | %d | %s | %.0f |\n",
                    label(arg).c_str(), m.report.genus, m.report.vertices, loops.size(), fast ? "fast" : "whitehead",
                    o->seconds, o->moves, static_cast<double>(o->moves) / m.report.vertices, o->solves, o->rounds,
                    o->energy, gap, diff, fast ? (w.ok && o->zeros == w.zeros ? "yes" : "no") : "-", o->zeros.size(),
                    o->poles, o->invalid, o->converged ? "yes" : "no", o->peak_mib);
      }
      if (w.ok && f.ok && w.seconds > 0.0) std::printf("| | | | | speed-up | %.1fx | | | | | | | | | | | | | |\n", w.seconds / f.seconds);
      std::fflush(stdout);
    }
  }
  return 0;
}

int series(const std::vector<std::string>& meshes, double tol, long long cap, int whitehead_up_to, const FastKnobs& k) {
  std::printf("| mesh | genus | vertices | solver | seconds | stage 1 seconds | moves | moves/vertex | solves | rounds | solve seconds | energy | zeros | poles | converged | fell back | coarse levels | peak MiB |%s\n",
              k.uv ? " UV seconds | loops to UVs | qc_mean |" : "");
  std::printf("|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|---:|---:|%s\n", k.uv ? "---:|---:|---:|" : "");
  std::vector<double> lx, ly;
  for (const auto& arg : meshes) {
    const auto m = load(arg);
    const auto configs = configurations(m, 1, 1);
    if (configs.empty()) continue;
    for (auto solver : {DiffusionSolver::Whitehead, DiffusionSolver::Fast}) {
      const bool fast = solver == DiffusionSolver::Fast;
      if (!fast && m.report.vertices > whitehead_up_to) continue;
      const Outcome o = run_child(m, configs[0], solver_options(solver, tol, cap, k), k.uv);
      if (!o.ok) {
        std::printf("| %s | %d | %d | %s | failed | | | | | | | | | | | | |\n", label(arg).c_str(), m.report.genus,
                    m.report.vertices, fast ? "fast" : "whitehead");
        continue;
      }
      std::printf("| %s | %d | %d | %s | %.3f | %.3f | %lld | %.1f | %d | %d | %.3f | %.12g | %zu | %d | %s | %s | %d | %.0f |",
                  label(arg).c_str(), m.report.genus, m.report.vertices, fast ? "fast" : "whitehead", o.seconds,
                  o.stage1_seconds, o.moves,
                  static_cast<double>(o.moves) / m.report.vertices, o.solves, o.rounds, o.solve_seconds, o.energy,
                  o.zeros.size(), o.poles, o.converged ? "yes" : "no", o.fell_back ? "yes" : "no", o.coarse_levels,
                  o.peak_mib);
      if (k.uv && o.uv_seconds >= 0.0)
        std::printf(" %.3f | %.3f | %.4f |", o.uv_seconds, o.seconds + o.uv_seconds, o.qc_mean);
      else if (k.uv)
        std::printf(" - | - | - |");
      std::printf("\n");
      std::fflush(stdout);
      if (fast) {
        lx.push_back(std::log(static_cast<double>(m.report.vertices)));
        ly.push_back(std::log(o.seconds));
      }
    }
  }
  if (lx.size() >= 2) {
    double mx = 0, my = 0;
    for (size_t i = 0; i < lx.size(); ++i) mx += lx[i], my += ly[i];
    mx /= lx.size(), my /= ly.size();
    double sxy = 0, sxx = 0;
    for (size_t i = 0; i < lx.size(); ++i) sxy += (lx[i] - mx) * (ly[i] - my), sxx += (lx[i] - mx) * (lx[i] - mx);
    std::printf("\nfast: seconds ~ n^%.2f (least squares over %zu meshes)\n", sxy / sxx, lx.size());
  }
  return 0;
}

int kernel(const std::vector<std::string>& meshes, double tol, const FastKnobs& k) {
  std::printf("| mesh | vertices | ns per vertex | checksum |\n|---|---:|---:|---|\n");
  for (const auto& arg : meshes) {
    const auto m = load(arg);
    const auto configs = configurations(m, 1, 1);
    if (configs.empty()) continue;
    const FoliateResult r = foliate(m.mesh, m.report, configs[0], solver_options(DiffusionSolver::Fast, tol, 0, k));
    const Connectivity& c = r.intrinsic ? r.working.conn : r.conn;
    const std::vector<double>& F = r.intrinsic ? r.working_values : r.diffusion.values;
    double best = std::numeric_limits<double>::infinity(), sum = 0.0;
    for (int rep = 0; rep < 3; ++rep) {
      sum = 0.0;
      const auto t0 = std::chrono::steady_clock::now();
      for (int pass = 0; pass < 100; ++pass)
        for (int v = 0; v < c.n_vertices; ++v) {
          const WhiteheadMove mv = optimal_move(c, r.alpha, F, v, r.tau);
          sum += mv.delta + mv.sector_first + mv.sector_size + vertex_index(c, F, v, r.tau);
        }
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::printf("| %s | %d | %.1f | %.17g |\n", label(arg).c_str(), c.n_vertices, best / (100.0 * c.n_vertices) * 1e9, sum);
    std::fflush(stdout);
  }
  return 0;
}

int factor(const std::vector<std::string>& meshes, int max_threads) {
#ifndef HQD_HAVE_METIS
  (void)meshes, (void)max_threads;
  std::fprintf(stderr, "error: factor needs the METIS ordering (libmetis-dev)\n");
  return 2;
#else
  using SpMat = Eigen::SparseMatrix<double>;
  using Ldlt = detail::ParallelLdlt<detail::SerialMetisOrdering>;
  if (max_threads < 1) max_threads = detail::worker_threads();
  std::printf("| mesh | vertices | entries in L |");
  for (int t = 1; t <= max_threads; ++t) std::printf(" %d thread%s ms |", t, t > 1 ? "s" : "");
  std::printf(" speedup | same factor |\n|---|---:|---:|");
  for (int t = 1; t <= max_threads; ++t) std::printf("---:|");
  std::printf("---:|---|\n");
  for (const auto& arg : meshes) {
    const auto m = load(arg);
    const Connectivity c = build_connectivity(m.mesh);
    std::vector<double> w = cotan_weights(m.mesh, c);
    double mean = 0.0;
    for (double x : w) mean += std::abs(x);
    mean /= std::max<size_t>(1, w.size());
    std::vector<Eigen::Triplet<double>> t;
    std::vector<double> diag(c.n_vertices, 0.0);
    for (int e = 0; e < c.n_edges; ++e) {
      const int i = c.edge_vertices[e][0], j = c.edge_vertices[e][1];
      const double a = std::max(w[e], 1e-6 * mean);
      t.emplace_back(std::max(i, j), std::min(i, j), -a);
      diag[i] += a, diag[j] += a;
    }
    for (int v = 0; v < c.n_vertices; ++v) t.emplace_back(v, v, diag[v] * (1.0 + 1e-12));
    SpMat A(c.n_vertices, c.n_vertices);
    A.setFromTriplets(t.begin(), t.end());
    std::vector<double> best(max_threads + 1, std::numeric_limits<double>::infinity());
    bool same = true;
    std::vector<double> L1, D1;
    for (int th = 1; th <= max_threads; ++th) {
      Ldlt p;
      p.set_threads(th);
      p.analyzePattern(A);
      p.factorize(A);  // first touch of the factor's memory, not measured
      for (int rep = 0; rep < 3; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        p.factorize(A);
        best[th] = std::min(best[th], std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      if (p.info() != Eigen::Success) throw SolverError("factor: the factorization failed on " + arg);
      const auto& L = p.matrixL().nestedExpression();
      std::vector<double> Lv(L.valuePtr(), L.valuePtr() + L.nonZeros());
      const Eigen::VectorXd D = p.vectorD();  // a copy
      std::vector<double> Dv(D.data(), D.data() + D.size());
      if (th == 1) L1 = std::move(Lv), D1 = std::move(Dv);
      else same = same && Lv.size() == L1.size() && std::memcmp(Lv.data(), L1.data(), sizeof(double) * Lv.size()) == 0 &&
                  std::memcmp(Dv.data(), D1.data(), sizeof(double) * Dv.size()) == 0;
    }
    std::printf("| %s | %d | %zu |", label(arg).c_str(), c.n_vertices, L1.size());
    for (int th = 1; th <= max_threads; ++th) std::printf(" %.1f |", best[th] * 1e3);
    std::printf(" %.2f | %s |\n", best[1] / *std::min_element(best.begin() + 1, best.end()), same ? "yes" : "no");
    std::fflush(stdout);
  }
  return 0;
#endif
}

int polish(const std::vector<std::string>& meshes, double tol, double start_tol, double polish_tol, long long cap,
           const FastKnobs& k) {
  std::printf("| mesh | genus | vertices | fast seconds | fast energy | fast zeros | fast poles | largest step | start tol | "
              "polish moves | moves/vertex | polish seconds | polished energy | energy gap to fast | max edge diff | "
              "same zeros | zeros | poles | converged |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---|\n");
  auto zeros = [](const Classification& s) {
    std::vector<std::pair<int, int>> z;
    for (const auto& x : s.zeros) z.emplace_back(x.is_face ? 1 : 0, x.id);
    std::sort(z.begin(), z.end());
    return z;
  };
  for (const auto& arg : meshes) {
    const auto m = load(arg);
    const auto configs = configurations(m, 1, 1);
    if (configs.empty()) continue;
    const FoliateResult r = foliate(m.mesh, m.report, configs[0], solver_options(DiffusionSolver::Fast, tol, 0, k));
    const Connectivity& c = r.intrinsic ? r.working.conn : r.conn;
    const std::vector<double>& F = r.intrinsic ? r.working_values : r.diffusion.values;
    const Classification fast = classify(c, F, r.tau);
    double wmax = 0.0;
    for (const auto& L : configs[0]) wmax = std::max(wmax, L.weight);
    // The stopping rule's measure on Fast's result: the largest unclipped descent step.
    double step = 0.0;
    for (int v = 0; v < c.n_vertices; ++v) {
      const WhiteheadMove mv = optimal_move(c, r.alpha, F, v, r.tau);
      if (mv.descent) step = std::max(step, mv.gradient / mv.weight_sum / wmax);
    }
    // The start: Fast's result itself, or Fast stopped early (a looser tolerance), on the same
    // triangulation.
    std::vector<double> start = F;
    if (start_tol != tol) {
      const FoliateResult s = foliate(m.mesh, m.report, configs[0], solver_options(DiffusionSolver::Fast, start_tol, 0, k));
      if (s.intrinsic != r.intrinsic || (r.intrinsic && s.working.flips.size() != r.working.flips.size())) {
        std::printf("| %s | %d | %d | | | | | | %.0e | the start is on another triangulation | | | | | | | | |\n",
                    label(arg).c_str(), m.report.genus, m.report.vertices, start_tol);
        continue;
      }
      start = r.intrinsic ? s.working_values : s.diffusion.values;
    }
    DiffusionOptions d;
    d.method = DiffusionMethod::Gtp;
    d.solver = DiffusionSolver::Whitehead;
    d.tolerance = polish_tol;
    d.max_moves = cap;
    const auto t0 = std::chrono::steady_clock::now();
    const DiffusionResult p = diffuse(c, r.alpha, std::move(start), wmax, d);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Classification after = classify(c, p.values, r.tau);
    double diff = 0.0;
    for (size_t e = 0; e < F.size(); ++e) diff = std::max(diff, std::abs(p.values[e] - F[e]) / wmax);
    std::printf("| %s | %d | %d | %.3f | %.12g | %zu | %zu | %.1e | %.0e | %lld | %.1f | %.3f | %.12g | %.2e | %.2e | %s | %zu | %zu | %s |\n",
                label(arg).c_str(), m.report.genus, m.report.vertices, r.seconds_total, r.diffusion.energy,
                fast.zeros.size(), fast.poles.size(), step, start_tol, p.moves, static_cast<double>(p.moves) / c.n_vertices,
                seconds, p.energy, (p.energy - r.diffusion.energy) / r.diffusion.energy, diff,
                zeros(fast) == zeros(after) ? "yes" : "no", after.zeros.size(), after.poles.size(), p.converged ? "yes" : "no");
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_diffusion scaling|robustness|compare|series|kernel|factor|polish [--configs N] [--tol T] [--polish-tol T] [--start-tol T] [--stage1-tol T] [--cap MOVES] "
                         "[--warm T] [--repair MOVES] [--sweep MOVES] [--only whitehead|fast] [--cholmod] [--fixed-zero-spokes] [--no-absorb] [--no-pole-repair] [--no-local] [--local-rounds N] [--no-first-patch] [--no-coarse-to-fine] [--subdivision-only] [--no-escape] [--loops MODE] [--uv] [--triangulation clamp|intrinsic|auto] [--whitehead-up-to NV] [--threads N] MESH...\n");
    return 2;
  }
  const std::string mode = argv[1];
  double tol = 1e-5;
  long long cap = 0;
  double polish_tol = 0.0;  // 0: tol / 100
  double start_tol = 0.0;   // 0: tol
  int n = -1, whitehead_up_to = 0, max_threads = 0;
  FastKnobs k;
  std::vector<std::string> meshes;
  for (int i = 2; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--tol") && i + 1 < argc) tol = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--polish-tol") && i + 1 < argc) polish_tol = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--start-tol") && i + 1 < argc) start_tol = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--cap") && i + 1 < argc) cap = std::atoll(argv[++i]);
    else if (!std::strcmp(argv[i], "--configs") && i + 1 < argc) n = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--stage1-tol") && i + 1 < argc) {
      g_stage1_tolerance = std::atof(argv[++i]);
      if (!(g_stage1_tolerance > 0.0)) {
        std::fprintf(stderr, "error: --stage1-tol must be a positive number\n");
        return 2;
      }
    }
    else if (!std::strcmp(argv[i], "--warm") && i + 1 < argc) k.warm = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--repair") && i + 1 < argc) k.repair = std::atoll(argv[++i]);
    else if (!std::strcmp(argv[i], "--whitehead-up-to") && i + 1 < argc) whitehead_up_to = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) max_threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--only") && i + 1 < argc) k.only = argv[++i];
    else if (!std::strcmp(argv[i], "--sweep") && i + 1 < argc) k.sweep = std::atoll(argv[++i]);
    else if (!std::strcmp(argv[i], "--cholmod")) k.factorization = FastFactorization::Cholmod;
    else if (!std::strcmp(argv[i], "--fixed-zero-spokes")) k.fixed_zero_spokes = true;
    else if (!std::strcmp(argv[i], "--no-absorb")) k.no_absorb = true;
    else if (!std::strcmp(argv[i], "--no-pole-repair")) k.no_pole_repair = true;
    else if (!std::strcmp(argv[i], "--no-local")) k.no_local = true;
    else if (!std::strcmp(argv[i], "--no-first-patch")) k.no_first_patch = true;
    else if (!std::strcmp(argv[i], "--no-coarse-to-fine")) k.no_c2f = true;
    else if (!std::strcmp(argv[i], "--no-escape")) k.no_escape = true;
    else if (!std::strcmp(argv[i], "--subdivision-only")) k.subdivision_only = true;
    else if (!std::strcmp(argv[i], "--local-rounds") && i + 1 < argc) k.local_rounds = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--loops") && i + 1 < argc) g_loops = argv[++i];
    else if (!std::strcmp(argv[i], "--uv")) k.uv = true;
    else if (!std::strcmp(argv[i], "--triangulation") && i + 1 < argc) {
      const std::string t = argv[++i];
      if (t == "clamp") g_triangulation = Triangulation::Clamp;
      else if (t == "intrinsic") g_triangulation = Triangulation::IntrinsicDelaunay;
      else if (t == "auto") g_triangulation = Triangulation::Auto;
      else {
        std::fprintf(stderr, "error: --triangulation must be clamp, intrinsic or auto\n");
        return 2;
      }
    }
    else if (!std::strncmp(argv[i], "--", 2)) {
      // Never a mesh name: an option given last without its value, or an unknown one.
      static const char* const kValued[] = {"--tol", "--polish-tol", "--start-tol", "--stage1-tol", "--cap", "--configs", "--warm", "--repair", "--whitehead-up-to",
                                            "--only", "--sweep", "--loops", "--triangulation", "--local-rounds", "--threads"};
      for (const char* v : kValued)
        if (!std::strcmp(argv[i], v)) {
          std::fprintf(stderr, "error: option %s needs a value\n", argv[i]);
          return 2;
        }
      std::fprintf(stderr, "error: unknown option %s\n", argv[i]);
      return 2;
    }
    else meshes.push_back(argv[i]);
  }
  try {
    if (mode == "scaling") return scaling(meshes, tol, cap);
    if (mode == "robustness") return robustness(meshes, n < 0 ? 10 : n, tol, cap);
    if (mode == "compare") return compare(meshes, n < 0 ? 1 : n, tol, cap, k);
    if (mode == "series") return series(meshes, tol, cap, whitehead_up_to, k);
    if (mode == "kernel") return kernel(meshes, tol, k);
    if (mode == "factor") return factor(meshes, max_threads);
    if (mode == "polish") {
      if (polish_tol == 0.0) polish_tol = tol / 100.0;
      if (start_tol == 0.0) start_tol = tol;
      if (!(polish_tol > 0.0) || !(start_tol > 0.0)) {
        std::fprintf(stderr, "error: --polish-tol and --start-tol must be positive numbers\n");
        return 2;
      }
      return polish(meshes, tol, start_tol, polish_tol, cap, k);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  std::fprintf(stderr, "error: unknown mode %s (scaling, robustness, compare, series, kernel, factor or polish)\n", mode.c_str());
  return 2;
}
