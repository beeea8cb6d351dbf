#include "hqd/pipeline.h"

#include "parallel.h"

#include "hqd/coarsening.h"
#include "hqd/errors.h"
#include "hqd/fast_diffusion.h"
#include "hqd/subdivision.h"

#include <chrono>
#include <cmath>
#include <array>
#include <atomic>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <sstream>
#include <system_error>

namespace hqd {

namespace {

// Raises non-positive weights to `ratio` times the mean absolute weight; returns how many were
// negative (zeros are raised too and counted in `clamped`).
int clamp_weights(std::vector<double>& alpha, double ratio, int& clamped) {
  double mean_abs = 0.0;
  for (double a : alpha) mean_abs += std::abs(a);
  mean_abs /= std::max<size_t>(1, alpha.size());
  const double floor = ratio * mean_abs;
  int negative = 0;
  clamped = 0;
  for (double& a : alpha)
    if (!(a > 0.0)) {  // the energy is convex only with positive weights (ALGORITHM.md Sec. 1)
      ++clamped;
      negative += a < 0.0 ? 1 : 0;
      a = floor;
    }
  return negative;
}

// Coarse meshes are used down to this size: below it the coarse foliation is too far from the
// fine one to save a solve.
constexpr int kMinCoarseVertices = 200;

// A run from a coarse start stops at this fraction of the requested step tolerance.  The start's
// zeros sit an edge or so from their places, and the moves that put them there can be smaller
// than the requested step: at 1e-7 on gen:2:17 split once, the run from the start stopped 5e-10
// above the minimum energy with a zero left where the map's qc_mean is 1.26 (1.09 from F(0));
// at 1e-9 it costs one or two solves more.
constexpr double kStartTolerance = 1e-2;

// A run from a coarse start meets the requested stopping rule: converged at the tighter
// tolerance, or stopped (not by the move cap) with no step above the requested one.
bool meets_requested_rule(const DiffusionResult& r, double tolerance) {
  return r.converged || (!r.hit_move_cap && r.max_gradient <= tolerance);
}

// The options of a coarse run: only a start (a failed one is dropped, not redone), reported as
// one progress stage of its own.
DiffusionOptions coarse_options(const FoliateOptions& opts) {
  DiffusionOptions d = opts.diffusion;
  d.fast.fallback = false;
  // No pole repair on a coarse mesh: its disk keeps the class only where the pole and the zero
  // lie on one leaf, which it cannot always tell (pole_repair.h), and coarse meshes leave stuck
  // poles more often.  On genus 4 (generate_surface({4, 30})) a coarse repair took the fine run
  // to an energy 9e-4 below the one both solvers reach from F(0).  A stuck pole is left to the
  // next finer level's stages 1 and 2 instead (docs/algorithm-notes.md Sec. 14).
  d.fast.pole_repair_passes = 0;
  // Nor the escape (pole_escape.h): with it deckel_5k got a start whose fine run failed, 0.45 s
  // later (docs/benchmarks.md, "Stuck poles escaped").
  d.fast.escape_stage2_poles = false;
  d.fast.elimination_order.clear();  // the caller's is for the mesh itself, not its coarse levels
  d.loop_odd_edges.clear();
  d.class_reference.clear();
  d.pole_free_start = false;
  if (opts.diffusion.progress) {
    const ProgressCallback outer = opts.diffusion.progress;
    d.progress = [outer](const Progress& p) {
      Progress q = p;
      q.stage = "coarse";
      q.fraction = p.stage == "stage1" ? 0.3 * p.fraction : p.stage == "stage2" ? 0.3 + 0.1 * p.fraction : 0.4 + 0.6 * p.fraction;
      return outer(q);
    };
  }
  return d;
}

// A foliation carried across edge flips is the same foliation, but its values can show a pole
// beside a zero where a flip put both prongs of a regular vertex into one triangle (the vertex
// then has one tight corner; coarsening.h).  Such a start is used as it is, and stages 1 and 2
// (Whitehead moves, which keep the class) run only around its poles: `d` gets
// pole_free_start, or start_region (the vertices within kStartPoleRings rings of a pole).
// Returns false if F is not valid.  (The pole repair's disk would collapse most pairs at once,
// but it keeps the class only where the pair lies on one leaf, which it cannot always tell:
// docs/algorithm-notes.md Sec. 14.)
constexpr int kStartPoleRings = 6;
constexpr int kStartRounds = 20;
constexpr int kMaxPassedPoles = 4;
// The level ratios of the intrinsic coarsenings tried in turn (FoliateOptions::coarse_attempts):
// which flips a level ends with decides where pole-zero pairs are carried, so a start whose run
// ends with a pole often has a sibling that does not (docs/benchmarks.md, "Other coarsenings").
constexpr std::array<double, 4> kCoarseningRatios{0.25, 0.35, 0.15, 0.3};
double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

bool start_options(const Connectivity& c, const std::vector<double>& F, double tau, DiffusionOptions& d) {
  const Classification k = classify(c, F, tau);
  if (k.invalid_faces > 0) return false;
  d.pole_free_start = k.poles.empty();
  d.start_region.clear();
  if (d.pole_free_start) return true;
  std::vector<int> ring;
  d.start_region.assign(c.n_vertices, 0);
  for (const auto& p : k.poles) {
    const int v = p.is_face ? c.face_vertices[p.id][0] : p.id;
    if (!d.start_region[v]) d.start_region[v] = 1, ring.push_back(v);
  }
  for (int r = 0; r < kStartPoleRings; ++r) {
    std::vector<int> next;
    for (int v : ring)
      for (int j = c.star_begin[v]; j < c.star_begin[v + 1]; ++j)
        if (!d.start_region[c.star_nbr[j]]) d.start_region[c.star_nbr[j]] = 1, next.push_back(c.star_nbr[j]);
    ring = std::move(next);
  }
  return true;
}

// Per loop, the edges a function of crossing counts is odd on.
std::vector<int> odd_edges(const std::vector<double>& count) {
  std::vector<int> odd;
  for (int e = 0; e < static_cast<int>(count.size()); ++e)
    if (std::llround(count[e]) % 2 != 0) odd.push_back(e);
  return odd;
}

std::vector<double> soup_lengths(const MeshSoup& soup, const Connectivity& conn) {
  std::vector<double> len(conn.n_edges);
  for (int e = 0; e < conn.n_edges; ++e) {
    const auto& p = soup.points[conn.edge_vertices[e][0]];
    const auto& q = soup.points[conn.edge_vertices[e][1]];
    len[e] = std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
  }
  return len;
}

// FoliateOptions::coarse_intrinsic: the coarse-to-fine start on a mesh that is not a 1-to-4
// split (coarsening.h).  The loops' crossing counts and F(0) are carried down the coarsening
// (exactly: the removal rule keeps their class); the coarsest level diffuses from its F(0),
// each finer one from the level below's foliation, prolonged (start_options).  A level whose
// run from that start fails (misses the requested stopping rule, or keeps more than
// kMaxPassedPoles poles) is run again from its own F(0); a level whose run from F(0) fails is
// dropped, and the next finer level starts from its own F(0).  Empty if the mesh does not
// coarsen or the finest coarse level was dropped.  The
// result lives on conn's edges and can show poles: pairs carried across flips, or one the coarse
// run left stuck (start_options; foliate_on redoes a run that still ends with one from F(0)).
std::vector<double> intrinsic_start(const Connectivity& conn, const std::vector<double>& length,
                                    const std::vector<std::vector<int>>& curves, const std::vector<double>& weights,
                                    const FoliateOptions& opts, double wmax, double tau, double level_ratio,
                                    int& levels) {
  levels = 0;
  std::vector<std::vector<double>> functions(1 + curves.size(), std::vector<double>(conn.n_edges, 0.0));
  for (size_t i = 0; i < curves.size(); ++i)
    for (int e : curves[i]) functions[0][e] += weights[i], functions[1 + i][e] += 1.0;
  CoarseningOptions co;
  co.min_vertices = kMinCoarseVertices;
  co.level_ratio = level_ratio;
  if (opts.diffusion.progress)  // the coarsening reports as the start's beginning, and can be cancelled
    co.keep_going = [&opts] {
      Progress p;
      p.stage = "coarse";
      return opts.diffusion.progress(p);
    };
  Coarsening cz;
  try {
    cz = coarsen_intrinsic(conn, length, functions, co);
  } catch (const InvalidInput&) {  // a face too thin for its lengths: no start, F(0) as before
    return {};
  } catch (const SolverError&) {
    return {};
  }
  const int K = static_cast<int>(cz.levels.size());
  if (K == 0) return {};
  const DiffusionOptions base = coarse_options(opts);
  std::vector<double> F;
  int used = 0;  // levels whose foliation F carries
  for (int k = K - 1; k >= 0; --k) {
    const CoarseLevel& L = cz.levels[k];
    DiffusionOptions d = base;
    for (size_t i = 1; i < L.functions.size(); ++i) d.loop_odd_edges.push_back(odd_edges(L.functions[i]));
    std::vector<double> alpha = cotan_weights_from_lengths(L.conn, L.length);
    int clamped = 0;
    clamp_weights(alpha, opts.min_cotan_weight_ratio, clamped);
    if (!F.empty() && !start_options(L.conn, F, tau, d)) F.clear(), used = 0;
    if (!F.empty()) {
      d.class_reference = L.functions[0];
      d.tolerance *= kStartTolerance;
    }
    const bool from_start = !F.empty();
    DiffusionResult r = diffuse(L.conn, alpha, from_start ? std::move(F) : L.functions[0], wmax, d);
    // A run that keeps a stuck pole or two is still a foliation of the class (no repair was
    // made), and the next finer level leads them away in its stages 1 and 2 (start_options):
    // gen:3:33 with the benchmark's loop, 3 solves on the input mesh against 70.  More than
    // kMaxPassedPoles make a poor start (wheel_28k: 11 and 21 on two levels, 9.6 s of stages 1
    // and 2 on the input mesh, then redone from F(0)).
    auto failed = [&] {
      const Classification kc = classify(L.conn, r.values, tau);
      return !meets_requested_rule(r, opts.diffusion.tolerance) || kc.invalid_faces > 0 ||
             static_cast<int>(kc.poles.size()) > kMaxPassedPoles;
    };
    // Where the run from the level below's start fails, this level's own F(0) usually does
    // not: deckel_5k's handles, whose finest coarse level (1,250 vertices) kept 6 poles from
    // its start, got no start at all and ran from F(0) on the input (54 rounds, 117 solves).
    // The levels below are then not carried (the start counts from this level).
    bool bad = failed();
    if (from_start && bad) {
      DiffusionOptions own = base;
      own.loop_odd_edges = d.loop_odd_edges;
      r = diffuse(L.conn, alpha, L.functions[0], wmax, own);
      used = 0;
      bad = failed();
    }
    if (bad) {
      F.clear();  // the next finer level starts from its own F(0)
      used = 0;
      continue;
    }
    F = prolong_intrinsic(cz, k, r.values, tau);
    ++used;
  }
  levels = used;
  return F;
}

// FoliateOptions::coarse_to_fine.  `curves` (per loop, the cyclic sequence of conn's edges its
// dual curve crosses) are restricted to the coarse mesh that `soup` is the 1-to-4 split of
// (restrict_curve); F(0) there is the weights times their crossing counts.  The diffusion runs
// there (on its input triangulation with clamped weights, itself started from the next coarser
// mesh), and its foliation comes back prolonged onto conn's edges.  A mesh that is no such split
// is coarsened intrinsically instead (intrinsic_start) if opts.coarse_intrinsic.  Empty if there
// is no coarse mesh, or its run does not meet the requested stopping rule pole-free.  `levels`
// counts the coarse meshes used.  (subdivision.h, coarsening.h)
std::vector<double> coarse_start(const MeshSoup& soup, const Connectivity& conn, const std::vector<std::vector<int>>& curves,
                                 const std::vector<double>& weights, const FoliateOptions& opts, double wmax, double tau,
                                 int attempt, int& levels, bool& another) {
  levels = 0;
  another = false;
  const std::optional<SubdivisionLevel> level = unsubdivide(conn, soup);
  if (!level) {
    if (!opts.coarse_intrinsic) return {};
    another = attempt + 1 < std::min<int>(opts.coarse_attempts, kCoarseningRatios.size());
    return intrinsic_start(conn, soup_lengths(soup, conn), curves, weights, opts, wmax, tau, kCoarseningRatios[attempt],
                           levels);
  }
  if (attempt > 0) return {};  // a subdivision mesh's coarse meshes are what they are
  if (static_cast<int>(level->fine_vertex.size()) < kMinCoarseVertices) return {};
  const TriMesh coarse = build_mesh(level->coarse);  // unsubdivide built it once already
  const Connectivity cc = build_connectivity(coarse);
  DiffusionOptions d = coarse_options(opts);
  std::vector<std::vector<int>> curves_c;
  std::vector<double> F0c(cc.n_edges, 0.0);
  for (size_t i = 0; i < curves.size(); ++i) {
    curves_c.push_back(restrict_curve(conn, curves[i], *level, cc));
    std::vector<double> count(cc.n_edges, 0.0);
    for (int e : curves_c.back()) count[e] += 1.0;
    for (int e = 0; e < cc.n_edges; ++e) F0c[e] += weights[i] * count[e];
    d.loop_odd_edges.push_back(odd_edges(count));
  }
  std::vector<double> alpha = cotan_weights(coarse, cc);
  int clamped = 0;
  clamp_weights(alpha, opts.min_cotan_weight_ratio, clamped);
  int sub = 0;
  bool unused = false;
  std::vector<double> start = coarse_start(level->coarse, cc, curves_c, weights, opts, wmax, tau, 0, sub, unused);
  if (!start.empty() && !start_options(cc, start, tau, d)) start.clear(), sub = 0;
  if (!start.empty()) {
    d.class_reference = F0c;
    d.tolerance *= kStartTolerance;
  }
  const DiffusionResult r = diffuse(cc, alpha, start.empty() ? F0c : std::move(start), wmax, d);
  if (!meets_requested_rule(r, opts.diffusion.tolerance)) return {};
  const Classification kc = classify(cc, r.values, tau);
  if (!kc.poles.empty() || kc.invalid_faces > 0) return {};
  std::vector<double> F = prolong_foliation(cc, r.values, *level, conn);
  const Classification k = classify(conn, F, tau);
  if (k.invalid_faces > 0 || !k.poles.empty()) return {};
  levels = sub + 1;
  return F;
}

// The coarse start of one foliate() call, computed once: Triangulation::Auto runs twice on the
// same input, and the start (on the input's edges) does not depend on the triangulation.
struct CoarseStart {
  std::vector<std::vector<double>> values;  // per attempt made; empty: none
  std::vector<int> levels;
  bool another = true;  // a further attempt can be made
};

// One coarse start, as coarse_start returns it.
struct StartEntry {
  std::vector<double> values;
  int levels = 0;
  bool another = false;
};

// The next coarse start, computed on a second thread while the diffusion runs from the one
// before (the diffusion uses one thread).  It is the same coarse_start call the attempt loop
// would make next, so the same start.  The caller's progress callback is called from the
// caller's thread only: the worker's reports are kept in `state`, and passed on while the
// caller waits for the start.  It is cancelled once a run from the start before ends pole-free;
// the destructor cancels and waits, so nothing it reads goes away while it runs.
struct PendingStart {
  struct State {
    std::atomic<bool> stop{false};
    std::mutex mutex;
    Progress last;  // the worker's latest report
  };
  int attempt = -1;
  std::future<StartEntry> result;
  std::shared_ptr<State> state = std::make_shared<State>();
  void cancel() {
    if (!result.valid()) return;
    state->stop.store(true);
    try {
      result.get();
    } catch (...) {  // Cancelled, or whatever the start would have thrown: it is not used
    }
    attempt = -1;
    state = std::make_shared<State>();
  }
  // Waits for the start, passing the worker's reports on to `progress` (if any) every 0.1 s;
  // \throw Cancelled (after cancelling the worker) if that returns false.
  StartEntry get(const ProgressCallback& progress) {
    while (progress && result.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
      Progress p;
      {
        std::lock_guard<std::mutex> lock(state->mutex);
        p = state->last;
      }
      if (p.stage.empty()) p.stage = "coarse";
      if (!progress(p)) {
        cancel();
        throw Cancelled("cancelled during coarse");
      }
    }
    attempt = -1;
    StartEntry e = result.get();
    state = std::make_shared<State>();  // the next pending start's reports start afresh
    return e;
  }
  // Asks the worker to stop at its next progress call, without waiting.
  void stop_soon() {
    if (result.valid()) state->stop.store(true);
  }
  ~PendingStart() { cancel(); }
};

FoliateResult foliate_on(const TriMesh& mesh, const MeshReport& report, const std::vector<Loop>& loops,
                         const FoliateOptions& opts, CoarseStart& cache);

}  // namespace

bool poles_can_be_cones(const FoliateResult& r) {
  const auto& s = r.intrinsic && !r.working.flips.empty() ? r.working_singularities : r.singularities;
  if (s.poles.empty()) return true;
  if (!r.diffusion.converged) return false;
  for (const auto& p : s.poles)
    if (p.is_face || p.index != 1) return false;
  return true;
}

namespace {

// The singularities the result's poles count on (the working triangulation's, as in the report).
const Classification& counted_singularities(const FoliateResult& r) {
  return r.intrinsic && !r.working.flips.empty() ? r.working_singularities : r.singularities;
}

// For each vertex of `conn`, the loop whose vertices are fewest edges away (a breadth-first
// search from every loop's vertices at once, seeded in loop order: ties go to the lower index).
std::vector<int> nearest_loop(const Connectivity& conn, const std::vector<Loop>& loops) {
  std::vector<int> owner(conn.n_vertices, -1), queue;
  queue.reserve(conn.n_vertices);
  for (size_t i = 0; i < loops.size(); ++i)
    for (int v : loops[i].vertices)
      if (v >= 0 && v < conn.n_vertices && owner[v] < 0) owner[v] = static_cast<int>(i), queue.push_back(v);
  for (size_t k = 0; k < queue.size(); ++k) {
    const int v = queue[k];
    for (int j = conn.star_begin[v]; j < conn.star_begin[v + 1]; ++j) {
      const int w = conn.star_nbr[j];
      if (owner[w] < 0) owner[w] = owner[v], queue.push_back(w);
    }
  }
  return owner;
}

std::string weight_text(double w) {
  std::ostringstream out;
  out << w;
  return out.str();
}

}  // namespace

FoliateResult foliate_with_pole_relief(const TriMesh& mesh, const MeshReport& report, std::vector<Loop>& loops,
                                       const FoliateOptions& opts, const PoleRelief& relief) {
  if (relief.rounds > 0 && !(relief.factor > 0.0 && relief.factor < 1.0))
    throw InvalidInput("the pole relief's factor must be in (0, 1), got " + std::to_string(relief.factor));
  FoliateResult first = foliate(mesh, report, loops, opts);
  if (relief.rounds <= 0) return first;
  FoliateOptions rerun = opts;
  if (opts.diffusion.progress)
    rerun.diffusion.progress = [outer = opts.diffusion.progress](const Progress& p) {
      Progress q = p;
      q.stage = "rerun " + p.stage;
      return outer(q);
    };
  double seconds = first.seconds_total;
  std::vector<Loop> tried = loops;
  std::vector<char> lowered(loops.size(), 0);
  FoliateResult last;
  int reruns = 0;
  // "loop 10 (1 -> 0.25)": every loop lowered so far, with its weight before and now.
  auto lowered_text = [&] {
    std::string which;
    int n = 0;
    for (size_t i = 0; i < tried.size(); ++i)
      if (lowered[i])
        which += std::string(n++ ? ", " : "") + "loop " + std::to_string(i) + " (" + weight_text(loops[i].weight) +
                 " -> " + weight_text(tried[i].weight) + ")";
    return which;
  };
  for (int round = 0; round < relief.rounds; ++round) {
    const FoliateResult& r = round == 0 ? first : last;
    const Classification& s = counted_singularities(r);
    if (s.poles.empty() || !poles_can_be_cones(r)) break;  // none, or not a converged run's stuck vertex poles
    const std::vector<int> owner = nearest_loop(r.conn, tried);
    std::vector<char> hit(tried.size(), 0);
    for (const auto& p : s.poles)
      if (owner[p.id] >= 0) hit[owner[p.id]] = 1;
    for (size_t i = 0; i < tried.size(); ++i)
      if (hit[i]) tried[i].weight *= relief.factor, lowered[i] = 1;
    last = foliate(mesh, report, tried, rerun);
    seconds += last.seconds_total;
    ++reruns;
    if (!counted_singularities(last).poles.empty()) continue;
    const size_t poles = counted_singularities(first).poles.size();
    last.warnings.insert(last.warnings.begin(),
                         "the automatic loops at their weights left " + std::to_string(poles) +
                             (poles == 1 ? " pole" : " poles") + "; with a lower weight on the loops nearest to " +
                             (poles == 1 ? "it" : "them") + ", " + lowered_text() + ", the foliation is pole-free");
    last.seconds_total = seconds;
    loops = std::move(tried);
    return last;
  }
  if (reruns > 0) {
    const size_t left = counted_singularities(last).poles.size();
    first.warnings.insert(first.warnings.begin(),
                          "with the loops nearest the poles lowered, " + lowered_text() + ", the " +
                              (reruns == 1 ? std::string("rerun") : std::to_string(reruns) + " reruns") + " left " +
                              std::to_string(left) + (left == 1 ? " pole" : " poles") +
                              (last.diffusion.converged ? "" : " and did not converge") +
                              "; the run at the loops' own weights is kept");
  }
  first.seconds_total = seconds;
  return first;
}

bool auto_keeps_clamped(const FoliateResult& intrinsic, const FoliateResult& clamped) {
  return clamped.singularities.poles.empty() || (!poles_can_be_cones(intrinsic) && poles_can_be_cones(clamped));
}

FoliateResult foliate(const TriMesh& mesh, const MeshReport& report, const std::vector<Loop>& loops,
                      const FoliateOptions& opts) {
  check_diffusion_options(opts.diffusion);
  CoarseStart cache;
  if (opts.triangulation == Triangulation::Auto) {
    const auto t0 = std::chrono::steady_clock::now();
    FoliateOptions o = opts;
    o.triangulation = Triangulation::IntrinsicDelaunay;
    FoliateResult r = foliate_on(mesh, report, loops, o, cache);
    const size_t poles = r.working_singularities.poles.size();
    if (!r.intrinsic || r.working.flips.empty() || poles == 0) return r;
    o.triangulation = Triangulation::Clamp;
    FoliateResult c = foliate_on(mesh, report, loops, o, cache);
    const size_t clamped_poles = c.singularities.poles.size();
    // auto_keeps_clamped (seahorse_50k from its handles: 27 intrinsic poles against 44
    // clamped; wheel_28k: 3 against 2, both mappable, the intrinsic map qc p95 1.64 and 85
    // flipped faces against 5.19 and 333).
    FoliateResult& kept = auto_keeps_clamped(r, c) ? c : r;
    kept.warnings.insert(kept.warnings.begin(),
                         "the diffusion on the intrinsic Delaunay triangulation left " + std::to_string(poles) +
                             (&kept == &c ? " poles; the input triangulation with clamped weights was used"
                                          : " poles there, and the input triangulation with clamped weights " +
                                                std::to_string(clamped_poles) + "; the intrinsic one was kept"));
    kept.seconds_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return std::move(kept);
  }
  return foliate_on(mesh, report, loops, opts, cache);
}

namespace {

FoliateResult foliate_on(const TriMesh& mesh, const MeshReport& report, const std::vector<Loop>& loops,
                         const FoliateOptions& opts, CoarseStart& cache) {
  const auto t0 = std::chrono::steady_clock::now();
  FoliateResult r;
  r.conn = build_connectivity(mesh);
  InitialFoliation init = initial_foliation(r.conn, report.genus, loops);
  double wmax = 0.0;
  for (const auto& L : init.loops) wmax = std::max(wmax, L.weight);
  r.tau = opts.diffusion.tight_tolerance * wmax;
  const auto t_intrinsic = std::chrono::steady_clock::now();
  const std::vector<double> input_alpha = cotan_weights(mesh, r.conn);
  for (double a : input_alpha) r.input_non_delaunay_edges += 2.0 * a < -opts.intrinsic.delaunay_tolerance ? 1 : 0;
  const Connectivity* work = &r.conn;
  if (opts.triangulation == Triangulation::IntrinsicDelaunay) {
    r.intrinsic = true;
    r.working = intrinsic_delaunay(r.conn, edge_lengths(mesh, r.conn), opts.intrinsic);
    // No flip: the input is already Delaunay; keep its own weights, so results are unchanged.
    r.alpha = r.working.flips.empty() ? input_alpha : r.working.alpha;
    init.values = carry_forward(r.working, std::move(init.values));
    work = &r.working.conn;
    if (r.working.refused_flips > 0)
      r.warnings.push_back(std::to_string(r.working.refused_flips) +
                           " edges could not be flipped to Delaunay (a flip would leave a vertex with fewer than 3 edges)");
  } else {
    r.alpha = input_alpha;
  }
  r.seconds_intrinsic = seconds_since(t_intrinsic);

  const bool fast = opts.diffusion.solver == DiffusionSolver::Fast && opts.diffusion.method == DiffusionMethod::ThreeStep;
  const bool starts = opts.coarse_to_fine && fast;
  std::vector<std::vector<int>> curves;
  std::vector<double> weights;
  for (const auto& L : init.loops) curves.push_back(L.rungs), weights.push_back(L.weight);
  // The k-th coarse start, on the input's edges (computed once per foliate() call: Auto runs
  // twice on the same input, and the start does not depend on the triangulation); empty if
  // there is none.
  auto compute_start = [&mesh, &r, &curves, &weights, wmax](const FoliateOptions& o, int k) {
    StartEntry e;
    e.values = coarse_start(soup_of(mesh), r.conn, curves, weights, o, wmax, r.tau, k, e.levels, e.another);
    return e;
  };
  PendingStart pending;  // after the locals it reads, so it is cancelled before they go
  auto make_start = [&](int k) {
    while (static_cast<int>(cache.values.size()) <= k) {
      const int next = static_cast<int>(cache.values.size());
      const auto t_start = std::chrono::steady_clock::now();  // for a pending one, only the wait
      StartEntry e;
      if (pending.attempt == next) {
        e = pending.get(opts.diffusion.progress);
      } else {
        e = compute_start(opts, next);
      }
      cache.values.push_back(std::move(e.values));
      cache.levels.push_back(e.levels);
      cache.another = e.another;
      r.seconds_start += seconds_since(t_start);
    }
  };
  // With a second thread, the coarse start of attempt k is computed there while this thread
  // runs the attempt before (so a start that ends with a pole costs less than its coarsening and
  // coarse runs over again), after `before` if given; a no-op unless attempt k may be made and
  // is not made or pending yet.  The same coarse_start call, so the same start.
  auto prefetch_start = [&](int k, std::function<void()> before) {
    if (detail::worker_threads() < 2 || pending.result.valid() || static_cast<int>(cache.values.size()) > k ||
        !cache.another || k >= std::min<int>(opts.coarse_attempts, kCoarseningRatios.size()) || !opts.coarse_intrinsic)
      return false;
    FoliateOptions o = opts;
    const std::shared_ptr<PendingStart::State> state = pending.state;
    o.diffusion.progress = [state](const Progress& p) {
      std::lock_guard<std::mutex> lock(state->mutex);
      state->last = p;
      return !state->stop.load();
    };
    try {
      pending.result = std::async(std::launch::async, [compute_start, o, k, state, before = std::move(before)] {
        detail::BackgroundThread mark;
        if (before) before();
        if (state->stop.load()) throw Cancelled("coarse start not needed");
        return compute_start(o, k);
      });
    } catch (const std::system_error&) {  // no thread to be had: computed here when needed
      return false;
    }
    pending.attempt = k;
    return true;
  };
  // Fast orders the working mesh for its solves (METIS: 1.7 s at 300k vertices); with a coarse
  // start to compute, that runs on a second thread meanwhile (the same order, so the same run),
  // and the second attempt's start after it.  (CHOLMOD orders its own factorization: no use for
  // it there.)
  std::future<std::vector<int>> order;
  if (starts && cache.values.empty() && opts.diffusion.fast.elimination_order.empty() &&
      opts.diffusion.fast.factorization != FastFactorization::Cholmod && detail::worker_threads() > 1) {
    auto promise = std::make_shared<std::promise<std::vector<int>>>();
    order = promise->get_future();
    auto ordering = [promise, work] {
      try {
        promise->set_value(fast_elimination_order(*work));
      } catch (...) {
        promise->set_exception(std::current_exception());
      }
    };
    if (!prefetch_start(1, ordering)) {
      try {
        order = std::async(std::launch::async, [work] {
          detail::BackgroundThread mark;
          return fast_elimination_order(*work);
        });
      } catch (const std::system_error&) {  // no thread: the solver orders the mesh itself (the same order)
        order = {};
      }
    }
  } else if (starts) {
    prefetch_start(1, nullptr);
  }
  if (starts) make_start(0);  // meanwhile
  auto start_of = [&](int k) {
    make_start(k);
    std::vector<double> start = cache.values[k];
    if (!start.empty() && r.intrinsic) start = carry_forward(r.working, std::move(start));
    return start;
  };
  double mean_abs = 0.0;
  for (double a : r.alpha) mean_abs += std::abs(a);
  mean_abs /= std::max<size_t>(1, r.alpha.size());
  const double floor = opts.min_cotan_weight_ratio * mean_abs;
  const int negative = clamp_weights(r.alpha, opts.min_cotan_weight_ratio, r.clamped_edges);
  if (negative > 0)
    r.warnings.push_back(std::to_string(negative) + " edges with negative cotangent weight were clamped to " +
                         std::to_string(floor) + (r.intrinsic ? "" : " (the mesh is not Delaunay)"));

  r.loops = init.loops;
  r.initial = init.values;
  // The class test's odd sets, one per loop: its rungs, carried to the working triangulation as
  // the normal coordinates of its dual curve alone (whole numbers; a flip keeps them so).
  for (const auto& L : init.loops) {
    std::vector<double> crossings(r.conn.n_edges, 0.0);
    for (int e : L.rungs) crossings[e] = 1.0;
    if (work != &r.conn) crossings = carry_forward(r.working, std::move(crossings));
    std::vector<int> odd;
    for (int e = 0; e < static_cast<int>(crossings.size()); ++e)
      if (static_cast<long long>(std::llround(crossings[e])) % 2 != 0) odd.push_back(e);
    r.loop_odd_edges.push_back(std::move(odd));
  }
  const auto t_diffusion = std::chrono::steady_clock::now();
  const double first_start = r.seconds_start;
  DiffusionOptions dopts = opts.diffusion;
  dopts.loop_odd_edges = r.loop_odd_edges;
  if (order.valid()) dopts.fast.elimination_order = order.get();
  // From a coarse start, tried in turn with other coarsenings while a run from one ends with a
  // pole (or the start is not valid on the working triangulation: start_options); then, or
  // where there is no start, from F(0).
  bool from_start = false;
  for (int k = 0; starts && !from_start && (k == 0 || (k < static_cast<int>(cache.values.size()) || cache.another)); ++k) {
    std::vector<double> start = start_of(k);
    // No start (no coarsening, or a coarse run that did not finish or kept too many poles): the
    // other coarsenings' runs would cost as much and fail as often (wheel_28k: 13 s for four).
    if (start.empty()) break;
    ++r.coarse_attempts;
    DiffusionOptions s = dopts;
    if (!start_options(*work, start, r.tau, s)) continue;
    s.class_reference = init.values;
    s.tolerance *= kStartTolerance;
    s.fast.fallback = false;  // a failed run from the start is redone from F(0) below, as before
    // No pole repair from a coarse start either (coarse_options): a pole it leaves stuck is
    // redone from F(0), where the repair runs as before.
    s.fast.pole_repair_passes = 0;
    // A pole stages 1 and 2 leave beside the zeros a flip put there is taken away by a few
    // Whitehead moves where they can (pole_escape.h).  Stage 3 does not remove one either (31
    // runs measured): a run with a pole left is given up there, before its rounds (botijo_41k's
    // pants: 2.9 s of rounds in two attempts).
    s.fast.escape_stage2_poles = opts.escape_start_poles;
    s.fast.stop_at_stage2_poles = true;
    // From a start the rounds are few (0 to 5 on the meshes measured); a run still going after
    // kStartRounds is one that will not finish pole-free, and is cut short (wheel_28k: 12 s lost
    // to it without the cap).
    s.fast.max_rounds = std::min(s.fast.max_rounds, kStartRounds);
    prefetch_start(k + 1, nullptr);  // for the case this run ends with a pole
    DiffusionResult d = diffuse(*work, r.alpha, std::move(start), wmax, s);
    if (meets_requested_rule(d, opts.diffusion.tolerance) && classify(*work, d.values, r.tau).poles.empty()) {
      const auto t_cancel = std::chrono::steady_clock::now();
      pending.cancel();  // the next start is not needed; waiting for it to stop counts as start time
      r.seconds_start += seconds_since(t_cancel);
      d.converged = true;
      r.diffusion = std::move(d);
      r.coarse_levels = cache.levels[k];
      from_start = true;
    }
  }
  // A start still pending here is not needed (start 0 was empty, so there are no attempts):
  // it stops at its next progress call or coarsening pass, and is waited for below.
  pending.stop_soon();
  r.coarse_redone = starts && !from_start && r.coarse_attempts > 0;
  if (!from_start) r.diffusion = diffuse(*work, r.alpha, std::move(init.values), wmax, dopts);
  {
    const auto t_cancel = std::chrono::steady_clock::now();
    pending.cancel();  // done before r is returned: the worker reads r.conn
    r.seconds_start += seconds_since(t_cancel);
  }
  r.seconds_diffusion = seconds_since(t_diffusion) - (r.seconds_start - first_start);  // starts apart
  if (r.intrinsic) {
    r.working_values = r.diffusion.values;
    r.working_singularities = classify(r.working.conn, r.working_values, r.tau);
    r.diffusion.values = carry_back(r.working, std::move(r.diffusion.values));
  }
  r.singularities = classify(r.conn, r.diffusion.values, r.tau);
  if (!r.diffusion.converged)
    r.warnings.push_back(std::string(r.diffusion.hit_move_cap
                                         ? "diffusion stopped at the move cap before converging"
                                         : "diffusion stalled: the moves left would create a pole and were deferred") +
                         " (largest relative step " + std::to_string(r.diffusion.max_gradient) + ")");
  // The poles of the foliation the diffusion computed (on the intrinsic triangulation if it ran
  // there); those that only the values carried back onto the input show are named as such.
  const bool on_working = r.intrinsic && !r.working.flips.empty();
  const size_t poles = (on_working ? r.working_singularities : r.singularities).poles.size();
  if (poles > 0)
    r.warnings.push_back(std::to_string(poles) + " poles remain: the foliation is not harmonic");
  else if (!r.singularities.poles.empty())
    r.warnings.push_back("the values carried back onto the input's edges show " +
                         std::to_string(r.singularities.poles.size()) +
                         " poles where the foliation on the intrinsic triangulation has none (the input is not Delaunay)");
  r.seconds_total = seconds_since(t0);
  return r;
}

}  // namespace

std::array<double, 3> singularity_position(const TriMesh& mesh, const Connectivity& c, const Singularity& s) {
  OpenMesh::Vec3d p(0, 0, 0);
  if (s.is_face) {
    for (int v : c.face_vertices[s.id]) p += mesh.point(OpenMesh::VertexHandle(v));
    p /= 3.0;
  } else {
    p = mesh.point(OpenMesh::VertexHandle(s.id));
  }
  return {p[0], p[1], p[2]};
}

}  // namespace hqd
