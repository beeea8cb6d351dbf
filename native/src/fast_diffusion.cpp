#include "hqd/fast_diffusion.h"

#include "hqd/errors.h"
#include "hqd/foliation.h"
#include "hqd/pole_escape.h"
#include "hqd/pole_repair.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include "metis_ordering.h"
#include "parallel_ldlt.h"
#ifdef HQD_HAVE_CHOLMOD
#include <Eigen/CholmodSupport>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

namespace hqd {
namespace {

using Clock = std::chrono::steady_clock;
using SpMat = Eigen::SparseMatrix<double>;

// The signed Laplacian of the solve (fast_diffusion.h) on a fixed sparsity pattern: every vertex
// and every edge has its slot, so the whole-mesh symbolic factorization (ordering) is done once
// and only the values change between solves.  A vertex that does not move gets the identity row.
// Patch solves (step_patch) assemble and factorize their own smaller system each time, in the
// whole mesh's elimination order (with METIS; no ordering of their own).
// The solves' matrix pattern: the vertex graph's lower triangle and the diagonal.
SpMat solve_pattern(const Connectivity& c) {
  const int n = c.n_vertices;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(n + c.n_edges);
  for (int v = 0; v < n; ++v) trip.emplace_back(v, v, 0.0);
  for (int e = 0; e < c.n_edges; ++e) {
    const int i = c.edge_vertices[e][0], j = c.edge_vertices[e][1];
    if (i != j) trip.emplace_back(std::max(i, j), std::min(i, j), 0.0);
  }
  SpMat H(n, n);
  H.setFromTriplets(trip.begin(), trip.end());
  H.makeCompressed();
  return H;
}

#ifdef HQD_HAVE_METIS
// Nested dissection suits mesh Laplacians: on gen:2:70 (30k vertices) the factorizations
// took 5.1 s against 11.7 s with AMD, same solves (docs/benchmarks.md).
using WholeOrdering = detail::SerialMetisOrdering;
#else
using WholeOrdering = Eigen::AMDOrdering<int>;
#endif
using Permutation = Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>;

// SimplicialLDLT (factorized on threads, parallel_ldlt.h) that can also take its ordering from
// outside (the same one it would compute: WholeOrdering on the same pattern), so that the
// ordering can be made on another thread.
class WholeLdlt : public detail::ParallelLdlt<WholeOrdering> {
 public:
  using detail::ParallelLdlt<WholeOrdering>::ParallelLdlt;  // without METIS, patches use it too
  WholeLdlt() = default;
  // P.indices()[v]: v's position.  As analyzePattern(a) with that ordering.
  void analyze_preordered(const SpMat& a, const Permutation& P) {
    m_P = P;
    m_Pinv = P.inverse();
    CholMatrixType ap(a.rows(), a.cols());
    ap.selfadjointView<Eigen::Upper>() = a.selfadjointView<Eigen::Lower>().twistedBy(m_P);
    analyzePattern_preordered(ap, true);
  }
};

bool is_permutation_of(const std::vector<int>& pos, int n) {
  if (static_cast<int>(pos.size()) != n) return false;
  std::vector<char> seen(n, 0);
  for (int p : pos) {
    if (p < 0 || p >= n || seen[p]) return false;
    seen[p] = 1;
  }
  return true;
}

class Stepper {
 public:
  Stepper(const Connectivity& c, const std::vector<double>& alpha, double tau, FastFactorization factorization,
          bool zero_spokes, const std::vector<int>& preset_order = {})
      : c_(c), alpha_(alpha), tau_(tau), n_(c.n_vertices), zero_spokes_(zero_spokes) {
#ifdef HQD_HAVE_CHOLMOD
    cholmod_ = factorization == FastFactorization::Cholmod;
#else
    (void)factorization;
#endif
    // Star entry of each edge at each of its ends (edge_vertices order).
    epos_.assign(c.n_edges, {-1, -1});
    for (int v = 0; v < n_; ++v)
      for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) {
        const int e = c.star_spoke[k];
        const int side = (c.edge_vertices[e][0] == v && epos_[e][0] < 0) ? 0 : 1;
        epos_[e][side] = k;
      }
    H_ = solve_pattern(c);
    auto slot = [&](int row, int col) {
      const int* inner = H_.innerIndexPtr();
      const int b = H_.outerIndexPtr()[col], e = H_.outerIndexPtr()[col + 1];
      return static_cast<int>(std::lower_bound(inner + b, inner + e, row) - inner);
    };
    diag_slot_.resize(n_);
    for (int v = 0; v < n_; ++v) diag_slot_[v] = slot(v, v);
    edge_slot_.assign(c.n_edges, -1);
    for (int e = 0; e < c.n_edges; ++e) {
      const int i = c.edge_vertices[e][0], j = c.edge_vertices[e][1];
      if (i != j) edge_slot_[e] = slot(std::max(i, j), std::min(i, j));
    }
    if (cholmod_) {
#ifdef HQD_HAVE_CHOLMOD
#ifdef HQD_HAVE_METIS
      std::lock_guard<std::mutex> lock(detail::metis_mutex());  // CHOLMOD may order with METIS
#endif
      llt_.analyzePattern(H_);
#endif
    } else if (is_permutation_of(preset_order, n_)) {
      Permutation P(n_);
      for (int v = 0; v < n_; ++v) P.indices()[v] = preset_order[v];
      ldlt_.analyze_preordered(H_, P);
    } else {
      ldlt_.analyzePattern(H_);
    }
    // The whole mesh's elimination order, kept for the patch solves: restricted to a patch, a
    // nested-dissection order is still one (the whole graph's separators cut the patch too), so
    // with METIS a patch is factorized in that order instead of being ordered anew.  (A
    // minimum-degree order restricted is not one: without METIS, patches keep their own AMD.)
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> P;
    if (cholmod_) {
      const SpMat full = H_.selfadjointView<Eigen::Lower>();
      Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> Pinv;
      Ldlt::OrderingType()(full, Pinv);
      P = Pinv.inverse();
    } else {
      P = ldlt_.permutationP();
    }
    if (P.size() != n_) P.setIdentity(n_);  // no ordering (METIS failed): the natural one
    order_.resize(n_);
    for (int v = 0; v < n_; ++v) order_[P.indices()[v]] = v;
    sign_.assign(c.star_spoke.size(), 0);
    free_.assign(n_, 0);
    dF_.assign(c.n_edges, 0.0);
  }

  int solves() const { return solves_; }
  /// Position of each vertex in the whole mesh's elimination order.
  std::vector<int> vertex_positions() const {
    std::vector<int> pos(n_);
    for (int k = 0; k < n_; ++k) pos[order_[k]] = k;
    return pos;
  }

  /// As step(), but only the vertices in `patch` may move.  The system is assembled and
  /// factorized over their free vertices alone (always SimplicialLDLT, whatever `factorization`
  /// says), and only the faces and vertices they touch are checked for index changes, so the
  /// factorization's cost follows the patch; the bookkeeping (free marks, dF, the energy) stays
  /// O(#E) per pass.  Unlike step(), faces away from the patch are not checked for validity:
  /// F must be valid on entry (the precondition of both).
  FixedCombinatoricsStep step_patch(std::vector<double>& F, const std::vector<int>& patch, int max_pin_rounds) {
    in_patch_.assign(n_, 0);
    for (int v : patch) in_patch_[v] = 1;
    struct Reset {
      const std::vector<int>*& p;
      ~Reset() { p = nullptr; }
    } reset{patch_};
    patch_ = &patch;
    return step(F, max_pin_rounds);
  }

  FixedCombinatoricsStep step(std::vector<double>& F, int max_pin_rounds) {
    FixedCombinatoricsStep s;
    s.energy_before = s.energy_after = dirichlet_energy(alpha_, F);
    s.free_vertices = mark_free(F);
    // Where the step can change an index: a vertex's depends on its spokes and rims (its own and
    // its neighbours' values), a face's on its corners'.
    checked_vertices_.clear();
    checked_faces_.clear();
    if (patch_) {
      std::vector<char> seen_v(n_, 0), seen_f(c_.n_faces, 0);
      for (int v : *patch_) {
        if (!free_[v]) continue;
        if (!seen_v[v]) seen_v[v] = 1, checked_vertices_.push_back(v);
        for (int k = c_.star_begin[v]; k < c_.star_begin[v + 1]; ++k) {
          const int w = c_.star_nbr[k], f = c_.star_face[k];
          if (!seen_v[w]) seen_v[w] = 1, checked_vertices_.push_back(w);
          if (!seen_f[f]) seen_f[f] = 1, checked_faces_.push_back(f);
        }
      }
    } else {
      checked_vertices_.resize(n_);
      for (int v = 0; v < n_; ++v) checked_vertices_[v] = v;
      checked_faces_.resize(c_.n_faces);
      for (int f = 0; f < c_.n_faces; ++f) checked_faces_[f] = f;
    }
    vindex_.resize(n_);
    findex_.resize(c_.n_faces);
    for (int v : checked_vertices_) vindex_[v] = vertex_index(c_, F, v, tau_);
    for (int f : checked_faces_) findex_[f] = face_index(c_, F, f, tau_);
    std::vector<int> blocking;
    std::vector<double> G(F.size());
    auto pin = [&](const std::vector<int>& vs) {
      for (int v : vs)
        if (free_[v]) {
          free_[v] = 0;
          for (int k = c_.star_begin[v]; k < c_.star_begin[v + 1]; ++k) sign_[k] = 0;
          ++s.pinned;
        }
    };
    for (int round = 0; round <= max_pin_rounds; ++round) {
      if (s.free_vertices - s.pinned == 0) return s;
      if (!(patch_ ? solve_patch(F) : solve(F))) return s;
      ++s.solves;
      // Pinning the blocking vertices and keeping the others' solved values (no new solve) is
      // tried first: usually still a descent, and far cheaper than a factorization.  If it is
      // not, or does not settle in a few passes, the system is solved again with the pins.
      for (int pass = 0; pass < 8; ++pass) {
        if (pass > 0) update_dF();
        for (int e = 0; e < c_.n_edges; ++e) G[e] = std::abs(F[e] + dF_[e]);
        blocking.clear();
        find_blocking(G, blocking);
        if (blocking.empty()) {
          const double after = dirichlet_energy(alpha_, G);
          // Not a descent: solve again with the pins.  (At a fixed-combinatorics optimum the step
          // is ~0 and rounding can raise the energy by an ulp; that is no reason to re-solve.)
          if (!(after <= s.energy_before * (1.0 + 1e-12))) break;
          F.swap(G);
          s.energy_after = after;
          s.taken = true;
          s.free_vertices -= s.pinned;
          return s;
        }
        pin(blocking);
      }
    }
    return s;
  }

 private:
  // A vertex is free with exactly two prongs (tight corners between positive spokes, or isolated
  // zero spokes, the latter only with zero_spokes_); its spokes from the first prong to the
  // second get -1, the others +1.
  int mark_free(const std::vector<double>& F) {
    int count = 0;
    std::vector<char> tight, zero;
    bool any_zero_spoke = false;
    for (int v = 0; v < n_; ++v) {
      const int b = c_.star_begin[v], n = c_.valence(v);
      for (int k = 0; k < n; ++k) sign_[b + k] = 0;
      free_[v] = 0;
      if (patch_ && !in_patch_[v]) continue;
      tight.assign(n, 0);
      zero.assign(n, 0);
      int nz = 0;
      for (int k = 0; k < n; ++k) {
        const double a0 = F[c_.star_spoke[b + k]], a1 = F[c_.star_spoke[b + (k + 1) % n]];
        zero[k] = a0 <= tau_;
        nz += zero[k];
        tight[k] = std::abs(F[c_.star_rim[b + k]] - a0 - a1) <= tau_;
      }
      // Prongs (ALGORITHM.md Sec. 1): a tight corner between two positive spokes, or a zero
      // spoke (only isolated ones: a run of zero spokes means a flat (0, 0, 0) face).  A vertex
      // with exactly two prongs is regular: u is a function near it with v a regular point, and
      // u_v -> u_v + x moves it (see the zero-spoke signs below).
      if (nz == n) continue;
      int prongs = 0;
      bool ok = true;
      for (int k = 0; k < n; ++k) {
        if (zero[k]) {
          ++prongs;
          if (zero[(k + 1) % n]) ok = false;
        } else if (tight[k] && !zero[(k + 1) % n]) {
          ++prongs;
        }
      }
      if (!ok || prongs != 2) continue;
      if (nz > 0 && !zero_spokes_) continue;
      free_[v] = 1;
      ++count;
      any_zero_spoke = any_zero_spoke || nz > 0;
      // Start after the first prong; positive spokes up to the second prong get -1, the rest +1.
      int start = -1;
      for (int k = 0; k < n && start < 0; ++k) {
        if (zero[k]) start = (k + 1) % n;
        else if (tight[k] && !zero[(k + 1) % n]) start = (k + 1) % n;
      }
      signed char sg = -1;
      for (int i = 0; i < n; ++i) {
        const int k = (start + i) % n;
        if (zero[k]) {
          sg = 1;
          continue;
        }
        sign_[b + k] = sg;
        if (tight[k] && !zero[(k + 1) % n]) sg = 1;
      }
    }
    if (!any_zero_spoke) return count;
    // A zero spoke vw lies along the level set of u through v and w: after the moves it is
    // |g_v x_v - g_w x_w| in u's gauge.  On a face (v, w, k) (F_vk = F_wk, one sign relation
    // sigma = sign(u_k - u_v) for both), g_v = -a_vk sigma and g_w = -b_wk sigma, with a, b the
    // signs of the spokes vk at v and wk at w; so dF_vw = -a_vk x_v + b_wk x_w up to a sign.
    for (int e = 0; e < c_.n_edges; ++e) {
      if (F[e] > tau_) continue;
      const int v = c_.edge_vertices[e][0], w = c_.edge_vertices[e][1];
      if (v == w || (!free_[v] && !free_[w])) continue;
      const int f = c_.edge_faces[e][0];
      int cv = -1, cw = -1;
      for (int i = 0; i < 3; ++i) {
        if (c_.face_vertices[f][i] == v && c_.face_edges[f][i] != e) cv = i;
        if (c_.face_vertices[f][i] == w && c_.face_edges[f][i] != e) cw = i;
      }
      const int e_vk = c_.face_edges[f][cw], e_wk = c_.face_edges[f][cv];
      auto entry = [&](int edge, int at) { return epos_[edge][c_.edge_vertices[edge][0] == at ? 0 : 1]; };
      if (free_[v]) sign_[entry(e, v)] = static_cast<signed char>(-sign_[entry(e_vk, v)]);
      if (free_[w]) sign_[entry(e, w)] = static_cast<signed char>(sign_[entry(e_wk, w)]);
    }
    return count;
  }

  // Assembles H and g for the current free set and solves H x = -g; fills dF_.
  bool solve(const std::vector<double>& F) {
    double* val = H_.valuePtr();
    std::fill(val, val + H_.nonZeros(), 0.0);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n_);
    for (int e = 0; e < c_.n_edges; ++e) {
      const int i = c_.edge_vertices[e][0], j = c_.edge_vertices[e][1];
      const double a = sign_[epos_[e][0]], b = sign_[epos_[e][1]], w = alpha_[e];
      if (a == 0.0 && b == 0.0) continue;
      if (i == j) {
        val[diag_slot_[i]] += w * (a + b) * (a + b);
        g[i] += w * F[e] * (a + b);
        continue;
      }
      val[diag_slot_[i]] += w * a * a;
      val[diag_slot_[j]] += w * b * b;
      val[edge_slot_[e]] += w * a * b;
      g[i] += w * F[e] * a;
      g[j] += w * F[e] * b;
    }
    // Non-moving vertices: identity rows.  Moving ones: a relative shift of the diagonal makes a
    // balanced (orientable, zero-free) component definite; its kernel vector does not change F,
    // and refinement steps against the unshifted matrix remove the shift's bias.
    const double shift = cholmod_ ? 1e-9 : 1e-12;
    Eigen::VectorXd diag(n_);
    for (int v = 0; v < n_; ++v) {
      double& d = val[diag_slot_[v]];
      if (!free_[v]) d = 1.0;
      diag[v] = d;
      if (free_[v]) d *= 1.0 + shift;
    }
    ++solves_;
    Eigen::VectorXd x;
    auto solve_with = [&](const Eigen::VectorXd& b) -> Eigen::VectorXd {
#ifdef HQD_HAVE_CHOLMOD
      if (cholmod_) return llt_.solve(b);
#endif
      return ldlt_.solve(b);
    };
    if (cholmod_) {
#ifdef HQD_HAVE_CHOLMOD
      llt_.factorize(H_);
      if (llt_.info() != Eigen::Success) return false;
#endif
    } else {
      ldlt_.factorize(H_);
      if (ldlt_.info() != Eigen::Success) return false;
    }
    x = solve_with(-g);
    for (int v = 0; v < n_; ++v)
      if (free_[v]) val[diag_slot_[v]] = diag[v];
    for (int it = 0; it < 3; ++it) {
      const Eigen::VectorXd r = -g - H_.selfadjointView<Eigen::Lower>() * x;
      x += solve_with(r);
    }
    if (!x.allFinite()) return false;
    x_ = std::move(x);
    update_dF();
    return true;
  }

  // solve() on the free vertices of the patch alone: a system of their size, numbered in the
  // whole mesh's elimination order (order_) and factorized anew (the patch changes from round
  // to round).  A vertex that does not move has no signs, so its terms vanish.
  bool solve_patch(const std::vector<double>& F) {
    patch_id_.assign(n_, -1);
    int m = 0;
    for (int v : order_)
      if (in_patch_[v] && free_[v]) patch_id_[v] = m++;
    edge_seen_.assign(c_.n_edges, 0);
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(m);
    for (int v : *patch_) {
      if (patch_id_[v] < 0) continue;
      for (int k = c_.star_begin[v]; k < c_.star_begin[v + 1]; ++k) {
        const int e = c_.star_spoke[k];
        if (edge_seen_[e]) continue;
        edge_seen_[e] = 1;
        const int i = c_.edge_vertices[e][0], j = c_.edge_vertices[e][1];
        const int pi = patch_id_[i], pj = patch_id_[j];
        const double a = sign_[epos_[e][0]], b = sign_[epos_[e][1]], w = alpha_[e];
        if (a == 0.0 && b == 0.0) continue;
        if (i == j) {
          trip.emplace_back(pi, pi, w * (a + b) * (a + b));
          g[pi] += w * F[e] * (a + b);
          continue;
        }
        if (pi >= 0) trip.emplace_back(pi, pi, w * a * a), g[pi] += w * F[e] * a;
        if (pj >= 0) trip.emplace_back(pj, pj, w * b * b), g[pj] += w * F[e] * b;
        if (pi >= 0 && pj >= 0) trip.emplace_back(std::max(pi, pj), std::min(pi, pj), w * a * b);
      }
    }
    SpMat H(m, m);
    H.setFromTriplets(trip.begin(), trip.end());
    // The relative diagonal shift and refinement of solve() with LDLT.
    SpMat shifted = H;
    for (int k = 0; k < shifted.outerSize(); ++k)
      for (SpMat::InnerIterator it(shifted, k); it; ++it)
        if (it.row() == it.col()) it.valueRef() *= 1.0 + 1e-12;
    ++solves_;
    PatchLdlt ldlt(shifted);
    if (ldlt.info() != Eigen::Success) return false;
    Eigen::VectorXd x = ldlt.solve(-g);
    for (int it = 0; it < 3; ++it) {
      const Eigen::VectorXd r = -g - H.selfadjointView<Eigen::Lower>() * x;
      x += ldlt.solve(r);
    }
    if (!x.allFinite()) return false;
    x_ = Eigen::VectorXd::Zero(n_);
    for (int v : *patch_)
      if (patch_id_[v] >= 0) x_[v] = x[patch_id_[v]];
    update_dF();
    return true;
  }

  // dF = sum_v x_v d_v for the solved x and the current signs (a pinned vertex has none).
  void update_dF() {
    for (int e = 0; e < c_.n_edges; ++e) {
      const int i = c_.edge_vertices[e][0], j = c_.edge_vertices[e][1];
      dF_[e] = sign_[epos_[e][0]] * x_[i] + sign_[epos_[e][1]] * x_[j];
    }
  }

  // The step F -> |F + dF| keeps every tight corner's identity; it is kept only if it also
  // keeps every face valid and every vertex and face index (the zeros and poles) as it was.
  // Otherwise the vertices that would change it are returned: a face's corners, a vertex with
  // its neighbours (its spokes depend on theirs).
  void find_blocking(const std::vector<double>& G, std::vector<int>& out) const {
    for (int f : checked_faces_)
      if (!face_valid(c_, G, f, tau_) || face_index(c_, G, f, tau_) != findex_[f])
        for (int v : c_.face_vertices[f]) out.push_back(v);
    for (int v : checked_vertices_)
      if (vertex_index(c_, G, v, tau_) != vindex_[v]) {
        out.push_back(v);
        for (int k = c_.star_begin[v]; k < c_.star_begin[v + 1]; ++k) out.push_back(c_.star_nbr[k]);
      }
  }

  const Connectivity& c_;
  const std::vector<double>& alpha_;
  double tau_;
  int n_;
  bool zero_spokes_;
  std::vector<std::array<int, 2>> epos_;
  SpMat H_;
  std::vector<int> diag_slot_, edge_slot_;
  using Ldlt = WholeLdlt;
#ifdef HQD_HAVE_METIS
  // Patches come numbered in the whole mesh's nested-dissection order: no ordering of their own.
  using PatchLdlt = detail::ParallelLdlt<Eigen::NaturalOrdering<int>>;
#else
  using PatchLdlt = Ldlt;
#endif
  Ldlt ldlt_;
  // Vertices in the whole mesh's elimination order: ldlt_'s, or with CHOLMOD one computed the
  // same way for the patches alone (CHOLMOD orders its own factorization).
  std::vector<int> order_;
  bool cholmod_ = false;
#ifdef HQD_HAVE_CHOLMOD
  Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower> llt_;
#endif
  std::vector<signed char> sign_;
  std::vector<char> free_;
  std::vector<double> dF_;
  Eigen::VectorXd x_;
  std::vector<int> vindex_, findex_;
  std::vector<int> checked_vertices_, checked_faces_;  // where a step can change an index
  const std::vector<int>* patch_ = nullptr;          // step_patch: the vertices that may move
  std::vector<char> in_patch_, edge_seen_;
  std::vector<int> patch_id_;
  int solves_ = 0;
};

// The stopping rule of diffusion.h (with the pole guard of stage 3): the largest unclipped
// relative step, a movable pole counting as above the threshold.
double worst_step(const Connectivity& c, const std::vector<double>& alpha, const std::vector<double>& F, double tau,
                  double threshold) {
  double worst = 0.0;
  for (int v = 0; v < c.n_vertices; ++v) {
    const WhiteheadMove m = optimal_move(c, alpha, F, v, tau);
    if (!m.descent) continue;
    double step = m.gradient / m.weight_sum;
    if (step <= threshold && vertex_index(c, F, v, tau) > 0) step = 2.0 * threshold;
    worst = std::max(worst, step);
  }
  return worst;
}

// The vertices that still move (a descent step above the threshold, or any descent at a pole,
// as in worst_step) and `rings` rings of neighbours around them: the patch of a local round.
// `keys`, if given, are worst_step's per-vertex values on F (whitehead_stages computed them for
// its convergence test), so the moving vertices are those above the threshold.
std::vector<int> moving_patch(const Connectivity& c, const std::vector<double>& alpha, const std::vector<double>& F,
                              double tau, double threshold, int rings, const std::vector<double>* keys) {
  std::vector<int> patch;
  std::vector<char> in(c.n_vertices, 0);
  const bool keyed = keys && static_cast<int>(keys->size()) == c.n_vertices;
  for (int v = 0; v < c.n_vertices; ++v) {
    if (keyed) {
      if ((*keys)[v] > threshold) in[v] = 1, patch.push_back(v);
      continue;
    }
    const WhiteheadMove m = optimal_move(c, alpha, F, v, tau);
    if (m.descent && (m.gradient / m.weight_sum > threshold || vertex_index(c, F, v, tau) > 0))
      in[v] = 1, patch.push_back(v);
  }
  size_t begin = 0;
  for (int ring = 0; ring < rings && begin < patch.size(); ++ring) {
    const size_t end = patch.size();
    for (size_t i = begin; i < end; ++i)
      for (int k = c.star_begin[patch[i]]; k < c.star_begin[patch[i] + 1]; ++k) {
        const int w = c.star_nbr[k];
        if (!in[w]) in[w] = 1, patch.push_back(w);
      }
    begin = end;
  }
  return patch;
}

}  // namespace

std::vector<int> fast_elimination_order(const Connectivity& c) {
#ifdef HQD_HAVE_METIS
  const SpMat full = solve_pattern(c).selfadjointView<Eigen::Lower>();  // as SimplicialLDLT orders it
  Permutation Pinv;
  WholeOrdering()(full, Pinv);
  if (Pinv.size() != c.n_vertices) return {};  // METIS failed (Eigen leaves it empty): order in the solver
  const Permutation P = Pinv.inverse();
  return std::vector<int>(P.indices().data(), P.indices().data() + c.n_vertices);
#else
  (void)c;
  return {};
#endif
}

FixedCombinatoricsStep fixed_combinatorics_step(const Connectivity& c, const std::vector<double>& alpha,
                                                std::vector<double>& F, double tau, int max_pin_rounds,
                                                const std::vector<int>* patch) {
  Stepper s(c, alpha, tau, FastFactorization::Auto, true);
  return patch ? s.step_patch(F, *patch, max_pin_rounds) : s.step(F, max_pin_rounds);
}

DiffusionResult fast_diffuse(const Connectivity& c, const std::vector<double>& alpha, std::vector<double> F0,
                             double weight_max, const DiffusionOptions& opts) {
  const double tau = opts.tight_tolerance * weight_max;
  const double threshold = opts.tolerance * weight_max;
  const long long cap = opts.max_moves > 0 ? opts.max_moves : 20000LL * c.n_vertices;

  long long moves = 0;
  const std::vector<double> initial = F0;  // for the fallback
  DiffusionOptions wo = opts;
  wo.solver = DiffusionSolver::Whitehead;
  wo.absorb_stuck_poles = opts.fast.absorb_stuck_poles;
  Stepper stepper(c, alpha, tau, opts.fast.factorization, opts.fast.move_zero_spoke_vertices,
                  opts.fast.elimination_order);
  double solve_seconds = 0.0;
  auto report = [&](const char* stage, long long moves_so_far, double energy, double fraction) {
    if (!opts.progress) return;
    Progress p;
    p.stage = stage;
    p.moves = moves_so_far;
    p.energy = energy;
    p.fraction = fraction;
    if (!opts.progress(p)) throw Cancelled(std::string("cancelled during ") + stage);
  };
  auto solve = [&](std::vector<double>& X, const std::vector<int>* patch = nullptr) {
    const auto ts = Clock::now();
    const FixedCombinatoricsStep s =
        patch ? stepper.step_patch(X, *patch, opts.fast.max_pin_rounds) : stepper.step(X, opts.fast.max_pin_rounds);
    solve_seconds += std::chrono::duration<double>(Clock::now() - ts).count();
    return s;
  };

  // The Whitehead calls report their own moves: add the moves made before each call.
  if (opts.progress)
    wo.progress = [&](const Progress& p) {
      Progress q = p;
      q.moves += moves;
      return opts.progress(q);
    };

  // Stage 1: Algorithm 1 in sweeps of at most `sweep_moves` moves (the critical-move rule and
  // the visited set carried from sweep to sweep), each followed by a solve over the free
  // vertices, which carries the values across the visited region at once instead of by
  // repeated moves.  It ends when a sweep finds no unvisited, unmarked vertex to move.
  DiffusionResult r;
  std::vector<char> visited(c.n_vertices, opts.pole_free_start ? 1 : 0);
  if (!opts.pole_free_start && static_cast<int>(opts.start_region.size()) == c.n_vertices)
    for (int v = 0; v < c.n_vertices; ++v) visited[v] = opts.start_region[v] ? 0 : 1;
  const auto t1 = Clock::now();
  const long long sweep_budget = opts.fast.sweep_moves > 0 ? opts.fast.sweep_moves : c.n_vertices;
  for (int sweep = 0; sweep < (opts.pole_free_start ? 0 : opts.fast.max_sweeps); ++sweep) {
    wo.max_moves = std::max<long long>(1, std::min(sweep_budget, cap - moves));
    DiffusionResult w = detail::whitehead_stages(c, alpha, std::move(F0), weight_max, wo, 1, 1, &visited);
    F0 = std::move(w.values);
    moves += w.moves;
    if (w.moves == 0 || moves >= cap) break;
    // Only a vertex with a positive spoke can be free (below), and while the visited region is
    // small most have none: solving over them alone is the same solve, without factorizing the
    // rest of the mesh (gen:2:129 with its automatic loops: 23 sweeps, the first half of them
    // on less than half the mesh).
    std::vector<int> live;
    for (int v = 0; v < c.n_vertices; ++v)
      for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k)
        if (F0[c.star_spoke[k]] > tau) {
          live.push_back(v);
          break;
        }
    const bool part = 2 * static_cast<long long>(live.size()) < c.n_vertices;
    const FixedCombinatoricsStep st = solve(F0, part ? &live : nullptr);
    long long done = 0;
    for (char x : visited) done += x;
    report("stage1", moves, st.energy_after, static_cast<double>(done) / c.n_vertices);
  }
  r.foliation_graph_vertices.resize(c.n_vertices);
  for (int v = 0; v < c.n_vertices; ++v) r.foliation_graph_vertices[v] = visited[v] ? 0 : 1;
  if (opts.keep_stage_values) r.after_stage1 = F0;
  r.stages[0].moves = moves;
  r.stages[0].seconds = std::chrono::duration<double>(Clock::now() - t1).count();
  r.stages[0].energy = dirichlet_energy(alpha, F0);
  // Nothing more once the cap is reached: it bounds the moves in all (a budget of 1 here made
  // the count one more than the cap).
  if (!opts.pole_free_start && moves < cap) {
    wo.max_moves = cap - moves;
    DiffusionResult w = detail::whitehead_stages(c, alpha, std::move(F0), weight_max, wo, 2, 2, &visited);
    F0 = std::move(w.values);
    moves += w.moves;
    r.stages[1] = w.stages[1];
    if (opts.keep_stage_values) r.after_stage2 = F0;
  }
  bool stage2_poles = (opts.fast.escape_stage2_poles || opts.fast.stop_at_stage2_poles) &&
                      !classify(c, F0, tau).poles.empty();
  if (stage2_poles && opts.fast.escape_stage2_poles && !opts.pole_free_start && moves < cap) {
    const PoleEscapeResult e = escape_poles(c, alpha, F0, tau);
    r.escaped_poles = e.escaped;
    moves += e.moves;  // counted with stage 3's
    if (e.escaped > 0) stage2_poles = !classify(c, F0, tau).poles.empty();
  }
  if (opts.fast.stop_at_stage2_poles && stage2_poles) {
    r.rounds = 0;
    r.solves = stepper.solves();
    r.solve_seconds = solve_seconds;
    r.energy = dirichlet_energy(alpha, F0);
    r.moves = moves;
    r.max_gradient = worst_step(c, alpha, F0, tau, threshold) / weight_max;
    r.converged = false;
    r.hit_move_cap = moves >= cap;
    r.values = std::move(F0);
#ifdef HQD_HAVE_METIS
    r.elimination_order = stepper.vertex_positions();
#endif
    return r;
  }
  std::vector<double> F = std::move(F0);
  const auto t3 = Clock::now();
  bool capped = moves >= cap;

  // Whitehead stage 3 on F, to `tol`, at most `budget` moves (with `keys`: the final step keys).
  auto whitehead = [&](double tol, long long budget, std::vector<double>* keys = nullptr) {
    wo.tolerance = tol;
    wo.max_moves = std::max<long long>(1, std::min(budget, cap - moves));
    DiffusionResult w = detail::whitehead_stages(c, alpha, std::move(F), weight_max, wo, 3, 3, nullptr, keys);
    F = std::move(w.values);
    moves += w.moves;
    capped = moves >= cap;
    return w;
  };

  bool converged = false, stalled = false;
  int plateau = 0;
  size_t poles_before = std::numeric_limits<size_t>::max();  // at the end of the last pass
  double previous_energy = dirichlet_energy(alpha, F);
  if (!capped) whitehead(std::max(opts.fast.warm_tolerance, opts.tolerance), cap - moves);
  const long long repair = opts.fast.repair_moves > 0 ? opts.fast.repair_moves : std::max(1000, c.n_vertices);
  int round = 0;  // counted over every pass: max_rounds bounds them all
  ClassFloors floors;
  for (int pass = 0;; ++pass) {
  // Up to `local_rounds` rounds between two whole-mesh solves solve only the patch where the
  // repair moves left vertices moving (moving_patch): the rest of the mesh is balanced already.
  // A patch of half the mesh or more is solved as the whole mesh (its ordering is cached).
  std::vector<int> patch;
  std::vector<double> keys;  // the last round's step keys (whitehead_stages)
  int local_streak = 0;
  const bool finish_only = round >= opts.fast.max_rounds;  // no rounds left for this pass
  // The first pass's first round may solve a patch too.  Where stage 1 ran with moves, its last
  // solve covered the whole mesh or the vertices that could move, and only stage 2's moves (from
  // a start: those around its poles) and the warm Whitehead moves above came after it, so the
  // vertices still moving can be few (gen:2:70 with its handles: 348 of 29,771 from its coarse
  // start, 5,282 from F(0)) and a whole-mesh solve would mostly repeat stage 1's.  The later
  // rounds' rule decides: a patch under half the mesh is solved alone.
  if (pass == 0 && opts.fast.local_rounds > 0 && opts.fast.first_round_patch && round < opts.fast.max_rounds && !capped)
    patch = moving_patch(c, alpha, F, tau, threshold, opts.fast.local_rings, nullptr);
  for (; round < opts.fast.max_rounds && !capped && !converged; ++round) {
    const bool local = local_streak < opts.fast.local_rounds && !patch.empty() &&
                       2 * static_cast<long long>(patch.size()) < c.n_vertices;
    local_streak = local ? local_streak + 1 : 0;
    r.local_rounds += local;
    const FixedCombinatoricsStep st = solve(F, local ? &patch : nullptr);
    // The stopping rule right after the solve.  With the pole guard, the moves' first pass over
    // the mesh is that test (their step keys are worst_step's values), so a call that makes no
    // move and ends converged is a solve that converged, and their final pass gives the next
    // patch's moving vertices: two passes over the mesh fewer per round, the same run.
    const bool guard = opts.method == DiffusionMethod::ThreeStep && opts.defer_pole_moves;  // as the moves' own
    if (!guard && worst_step(c, alpha, F, tau, threshold) <= threshold) {
      converged = true;
      break;
    }
    const DiffusionResult w = whitehead(opts.tolerance, repair, guard ? &keys : nullptr);
    if (guard && w.moves == 0 && w.converged) {
      converged = true;
      break;
    }
    converged = w.converged;
    // The next round's patch, if the next round is local.
    patch.clear();
    if (local_streak < opts.fast.local_rounds && !converged)
      patch = moving_patch(c, alpha, F, tau, threshold, opts.fast.local_rings, guard ? &keys : nullptr);
    report("stage3", moves, w.energy, static_cast<double>(round + 1) / opts.fast.max_rounds);
    // Stalled: the solve changed nothing and every move left is deferred (it would create a
    // pole); further rounds would repeat this one (seen on gen:3:59: 200 identical rounds of 31
    // blocked solves each, after an ulp of energy kept every step from being taken).
    // Or on a plateau: three rounds in a row that lowered the energy by less than 1e-11 of it
    // (there, a zero pair's last move stays deferred while the rounds shave rounding).
    // Counted on whole-mesh rounds only: a local round cannot move what lies outside its patch.
    if (!local) {
      plateau = (previous_energy - w.energy <= 1e-11 * w.energy) ? plateau + 1 : 0;
      previous_energy = w.energy;
    }
    if (!converged && !local && (plateau >= 3 || (w.moves == 0 && !(st.taken && st.energy_after < st.energy_before * (1.0 - 1e-12))))) {
      stalled = true;
      ++round;
      break;
    }
  }
  // Out of rounds: plain Whitehead moves finish (the result of the paper's method).
  if (!converged && !capped && !stalled) {
    converged = whitehead(opts.tolerance, cap - moves).converged;
  }
  // Poles that no move removes (dead-end strips of the foliation graph): collapse each into a
  // zero by a regular disk (pole_repair.h), then run the rounds again.
  const size_t poles_now = classify(c, F, tau).poles.size();
  if (capped || pass >= opts.fast.pole_repair_passes || poles_now == 0) break;
  // Once the rounds are used up, a pass is a repair and the plain Whitehead finish from it; one
  // that left no fewer poles than the pass before will not do better the next time
  // (seahorse_50k's handles: 19 poles after each of passes 2 to 8, 21-85 s each;
  // docs/benchmarks.md).
  if (finish_only && poles_now >= poles_before) break;
  poles_before = poles_now;
  // The pass must leave every loop's class-test measure at least its value on F(0)
  // (pole_repair.h): checked once for the whole pass.  If some loops fall below, the pass is
  // redone with those loops checked after every disk and the others once at the end; if one of
  // the others falls below then, it is redone with every loop checked after every disk.
  if (floors.odd_edges.empty()) {
    const std::vector<double>& f0 = opts.class_reference.empty() ? initial : opts.class_reference;
    floors = opts.loop_odd_edges.empty() ? class_floors(c, f0, tau) : class_floors(c, f0, opts.loop_odd_edges);
  }
  const double slack = 1e-7 * weight_max;
  const std::vector<double> before_pass = F;
  PoleRepairResult pr = repair_poles(c, alpha, F, tau);
  std::vector<int> failed;
  if (pr.repaired > 0 && !floors.holds(c, F, slack, nullptr, &failed)) {
    std::vector<int> others;
    for (int i = 0; i < static_cast<int>(floors.odd_edges.size()); ++i)
      if (std::find(failed.begin(), failed.end(), i) == failed.end()) others.push_back(i);
    F = before_pass;
    pr = repair_poles(c, alpha, F, tau, {}, [&](const std::vector<double>& X) { return floors.holds(c, X, slack, &failed); });
    if (pr.repaired > 0 && !floors.holds(c, F, slack, &others)) {
      F = before_pass;
      pr = repair_poles(c, alpha, F, tau, {}, [&](const std::vector<double>& X) { return floors.holds(c, X, slack); });
    }
  }
  if (pr.repaired == 0) break;
  r.pole_repairs += pr.repaired;
  converged = stalled = false;
  plateau = 0;
  previous_energy = dirichlet_energy(alpha, F);
  }

  // Safety net: a run that did not converge or left a pole is redone by the paper's method
  // from F(0), so that Fast is never worse than Whitehead (seen: 1 of 3 configurations on
  // genus3_7k, a 3-loop set whose repair rounds kept deferring a pole move).
  const double worst_fast = worst_step(c, alpha, F, tau, threshold);
  // A run stopped by the move cap is returned as it is.
  // Beyond fallback_max_vertices the paper's method does not finish in practical time
  // (docs/benchmarks.md: it stalls with poles on 25k+ meshes), so the Fast result is returned as
  // it is, flagged unconverged or with its poles (parameterize names them).
  const bool poles_left = !classify(c, F, tau).poles.empty();
  const bool affordable = c.n_vertices <= opts.fast.fallback_max_vertices;
  if (opts.fast.fallback && !capped && affordable && (poles_left || worst_fast > threshold)) {
    DiffusionOptions paper = opts;
    paper.solver = DiffusionSolver::Whitehead;
    DiffusionResult p = detail::whitehead_stages(c, alpha, initial, weight_max, paper, 1, 3);
    p.moves += moves;
    p.rounds = round;
    p.solves = stepper.solves();
    p.solve_seconds = solve_seconds;
    p.fell_back = true;
    p.pole_repairs = r.pole_repairs;
    p.escaped_poles = r.escaped_poles;
    p.local_rounds = r.local_rounds;
    return p;
  }
  report("stage3", moves, dirichlet_energy(alpha, F), 1.0);
  r.rounds = round;
  r.solves = stepper.solves();
  r.solve_seconds = solve_seconds;
  r.energy = dirichlet_energy(alpha, F);
  r.moves = moves;
  r.stages[2].moves = moves - r.stages[0].moves - r.stages[1].moves;
  r.stages[2].seconds = std::chrono::duration<double>(Clock::now() - t3).count();
  r.stages[2].energy = r.energy;
  const double worst = worst_fast;
  r.max_gradient = worst / weight_max;
  r.converged = !capped && worst <= threshold;
  r.hit_move_cap = capped;
  r.values = std::move(F);
#ifdef HQD_HAVE_METIS
  r.elimination_order = stepper.vertex_positions();  // an AMD order is no use to another graph
#endif
  return r;
}

}  // namespace hqd
