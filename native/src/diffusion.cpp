#include "hqd/diffusion.h"

#include "hqd/errors.h"
#include "hqd/fast_diffusion.h"
#include "hqd/foliation.h"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <limits>

namespace hqd {
namespace {

// Indexed binary max-heap over vertices with updatable keys.
class VertexHeap {
 public:
  explicit VertexHeap(int n) : heap_(n), pos_(n) {
    for (int i = 0; i < n; ++i) heap_[i] = {0.0, i}, pos_[i] = i;
  }
  int top() const { return heap_[0].v; }
  double top_key() const { return heap_[0].key; }
  double key(int v) const { return heap_[pos_[v]].key; }
  void update(int v, double k) {
    const int i = pos_[v];
    const double old = heap_[i].key;
    heap_[i].key = k;
    if (k > old) up(i);
    else down(i);
  }

 private:
  // Each entry holds its key: a sift reads the entries it compares, not the vertices' keys
  // elsewhere in memory (every Whitehead move updates about eight keys).  The sifts move the
  // entry along its path and write it once at the end: the same places as swapping at each step.
  struct Entry {
    double key;
    int v;
  };
  void up(int i) {
    const Entry e = heap_[i];
    while (i > 0) {
      const int p = (i - 1) / 2;
      if (heap_[p].key >= e.key) break;
      heap_[i] = heap_[p];
      pos_[heap_[i].v] = i;
      i = p;
    }
    heap_[i] = e;
    pos_[e.v] = i;
  }
  void down(int i) {
    const int n = static_cast<int>(heap_.size());
    const Entry e = heap_[i];
    for (;;) {
      const int l = 2 * i + 1, r = l + 1;
      int m = i;
      double km = e.key;
      if (l < n && heap_[l].key > km) m = l, km = heap_[l].key;
      if (r < n && heap_[r].key > km) m = r;
      if (m == i) break;
      heap_[i] = heap_[m];
      pos_[heap_[i].v] = i;
      i = m;
    }
    heap_[i] = e;
    pos_[e.v] = i;
  }
  std::vector<Entry> heap_;
  std::vector<int> pos_;
};

using Clock = std::chrono::steady_clock;

class Diffuser {
 public:
  Diffuser(const Connectivity& c, const std::vector<double>& alpha, std::vector<double> F, double wmax,
           const DiffusionOptions& o, int first_stage = 1, int last_stage = 3,
           std::vector<char>* visited = nullptr, std::vector<double>* keys = nullptr)
      : c_(c), alpha_(alpha), F_(std::move(F)), o_(o), heap_(c.n_vertices), wmax_(wmax), first_(first_stage),
        last_(last_stage), visited_in_(visited), keys_out_(keys) {
    tau_ = o.tight_tolerance * wmax;
    guard_ = o.method == DiffusionMethod::ThreeStep && o.defer_pole_moves;
    threshold_ = o.tolerance * wmax;
    stage1_threshold_ = std::min(o.tolerance, o.stage1_tolerance) * wmax;
    max_moves_ = o.max_moves > 0 ? o.max_moves : 20000LL * c.n_vertices;
    energy_ = dirichlet_energy(alpha_, F_);
    visited_.assign(c.n_vertices, 0);
    marked_.assign(c.n_vertices, 0);
    stamp_.assign(c.n_vertices, 0);
    before_.reserve(64);
    saved_.reserve(64);
  }

  DiffusionResult run() {
    DiffusionResult r;
    // first_ = 1, last_ = 3 unless the Fast solver runs the stages piecewise.
    if (visited_in_ && static_cast<int>(visited_in_->size()) == c_.n_vertices) visited_ = *visited_in_;
    if (o_.method == DiffusionMethod::ThreeStep && first_ <= 1 && last_ >= 1) {
      stage_ = 1;
      timed(r.stages[0], [&] { stage1(); });
      r.foliation_graph_vertices.resize(c_.n_vertices);
      for (int v = 0; v < c_.n_vertices; ++v) r.foliation_graph_vertices[v] = visited_[v] ? 0 : 1;
      if (o_.keep_stage_values) r.after_stage1 = F_;
    }
    if (o_.method == DiffusionMethod::ThreeStep && first_ <= 2 && last_ >= 2) {
      stage_ = 2;
      timed(r.stages[1], [&] { stage2(); });
      if (o_.keep_stage_values) r.after_stage2 = F_;
    }
    if (visited_in_) *visited_in_ = visited_;
    if (last_ >= 3) {
      stage_ = 3;
      timed(r.stages[2], [&] { stage3(); });
    }
    r.energy = energy_ = dirichlet_energy(alpha_, F_);
    r.moves = moves_;
    double worst = 0.0;
    if (keys_out_) keys_out_->resize(c_.n_vertices);
    for (int v = 0; v < c_.n_vertices; ++v) {
      const double k = step_key(v);
      worst = std::max(worst, k);
      if (keys_out_) (*keys_out_)[v] = k;
    }
    r.max_gradient = worst / wmax_;
    r.converged = !capped_ && worst <= threshold_;
    r.hit_move_cap = capped_;
    r.values = std::move(F_);
    return r;
  }

 private:
  template <class Fn>
  void timed(StageStats& s, Fn fn) {
    const auto t0 = Clock::now();
    const long long m0 = moves_;
    fn();
    energy_ = dirichlet_energy(alpha_, F_);
    s.moves = moves_ - m0;
    s.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    s.energy = energy_;
  }

  // Unclipped relative step of the optimal move at v, the heap key.
  double step_key(int v) const {
    const WhiteheadMove m = optimal_move(c_, alpha_, F_, v, tau_);
    if (!m.descent) return 0.0;
    const double step = m.gradient / m.weight_sum;
    // With the pole guard, a pole that can move is never "converged", however small its step:
    // poles sit where the values are tiny (inside the foliation graph), below any tolerance.
    if (guard_ && stage_ == 3 && step <= threshold_ && index_[v] > 0) return 2.0 * threshold_;
    return step;
  }

  void apply(int v, const WhiteheadMove& m) {
    apply_move(c_, F_, v, m);
    account(m);
  }

  // Energy, move count, cap and progress for a move already applied to F_.
  void account(const WhiteheadMove& m) {
    energy_ += m.delta * (m.delta * m.weight_sum - 2.0 * m.gradient);
    ++moves_;
    if (moves_ >= max_moves_) capped_ = true;
    if (o_.progress && moves_ % o_.progress_every == 0) report();
  }

  void report() {
    Progress p;
    p.stage = o_.method == DiffusionMethod::Gtp ? "gtp" : "stage" + std::to_string(stage_);
    p.moves = moves_;
    p.energy = energy_;
    if (stage_ < 3) {
      int done = 0;
      for (char x : visited_) done += x;
      p.fraction = static_cast<double>(done) / c_.n_vertices;
    } else {
      // Log-scale progress of the largest step towards the threshold.
      const double top = std::max(heap_.top_key(), threshold_);
      if (initial_top_ <= threshold_) p.fraction = 1.0;
      else p.fraction = std::clamp(std::log(initial_top_ / top) / std::log(initial_top_ / threshold_), 0.0, 1.0);
    }
    if (!o_.progress(p)) throw Cancelled("cancelled during " + p.stage);
  }

  // Stage 1 (Algorithm 1): every vertex may move, but a critical move is undone and its vertex
  // marked non-movable until a neighbour moves.  Ends when no unvisited, unmarked vertex can move.
  void stage1() {
    long long active = 0;  // unvisited, unmarked, above the stage-1 threshold
    auto is_active = [&](int v) { return !visited_[v] && !marked_[v] && heap_.key(v) > stage1_threshold_; };
    auto rekey = [&](int v, double k) {
      active -= is_active(v);
      heap_.update(v, marked_[v] ? 0.0 : k);
      active += is_active(v);
    };
    for (int v = 0; v < c_.n_vertices; ++v) rekey(v, step_key(v));
    while (active > 0 && !capped_) {
      const int v = heap_.top();
      const WhiteheadMove m = optimal_move(c_, alpha_, F_, v, tau_);
      if (!m.descent) {
        rekey(v, 0.0);
        continue;
      }
      const int b = c_.star_begin[v], n = c_.valence(v);
      before_.resize(n);
      saved_.resize(n);
      for (int k = 0; k < n; ++k) {
        before_[k] = vertex_index(c_, F_, c_.star_nbr[b + k], tau_);
        saved_[k] = F_[c_.star_spoke[b + k]];
      }
      const int before_v = guard_ ? vertex_index(c_, F_, v, tau_) : 0;
      apply_move(c_, F_, v, m);
      // Critical: a neighbouring pole becomes regular.  With the guard, also: a non-pole
      // (the vertex or a neighbour) becomes a pole.
      bool critical = guard_ && before_v <= 0 && vertex_index(c_, F_, v, tau_) > 0;
      for (int k = 0; k < n && !critical; ++k) {
        const int after = vertex_index(c_, F_, c_.star_nbr[b + k], tau_);
        critical = (before_[k] > 0 && after == 0) || (guard_ && before_[k] <= 0 && after > 0);
      }
      if (critical) {
        for (int k = 0; k < n; ++k) F_[c_.star_spoke[b + k]] = saved_[k];  // exact undo
        active -= is_active(v);
        marked_[v] = 1;
        heap_.update(v, 0.0);
        continue;
      }
      account(m);  // the move is already in F_
      active -= is_active(v);
      visited_[v] = 1;
      rekey(v, step_key(v));
      for (int k = 0; k < n; ++k) {
        const int u = c_.star_nbr[b + k];
        active -= is_active(u);
        marked_[u] = 0;
        active += is_active(u);
        rekey(u, step_key(u));
      }
    }
  }

  // Stage 2: moves inside the foliation graph, on the vertices still unvisited, critical moves
  // allowed, until every vertex is visited or none left has a positive gradient.  "Positive"
  // is literal here (above rounding, not above the convergence tolerance): the foliation graph
  // carries tiny values, and stopping at the tolerance would leave its vertices as poles.
  // With the pole guard, a vertex that is still a pole after its move stays in the heap.
  void stage2() {
    const double positive = 1e3 * std::numeric_limits<double>::epsilon() * wmax_;
    auto key = [&](int v) {
      const bool eligible = !visited_[v] || (guard_ && vertex_index(c_, F_, v, tau_) > 0);
      return eligible ? step_key(v) : 0.0;
    };
    // A pole with no move at all (one tight corner, next to a zero face) is stuck for good.
    auto stuck = [&](int u) { return vertex_index(c_, F_, u, tau_) > 0 && !optimal_move(c_, alpha_, F_, u, tau_).descent; };
    std::vector<int> ring;
    std::vector<char> stuck_before;
    for (int v = 0; v < c_.n_vertices; ++v) heap_.update(v, key(v));
    while (!capped_ && heap_.top_key() > positive) {
      const int v = heap_.top();
      const WhiteheadMove m = optimal_move(c_, alpha_, F_, v, tau_);
      if (guard_) {
        // With the guard, a move that leaves a new stuck pole is deferred until a neighbour moves.
        ring.assign(1, v);
        for (int k = c_.star_begin[v]; k < c_.star_begin[v + 1]; ++k) ring.push_back(c_.star_nbr[k]);
        stuck_before.clear();
        for (int u : ring) stuck_before.push_back(stuck(u));
        std::vector<double> saved;
        for (int k = c_.star_begin[v]; k < c_.star_begin[v + 1]; ++k) saved.push_back(F_[c_.star_spoke[k]]);
        apply_move(c_, F_, v, m);
        bool bad = false;
        for (size_t i = 0; i < ring.size() && !bad; ++i) bad = !stuck_before[i] && stuck(ring[i]);
        for (int k = c_.star_begin[v], i = 0; k < c_.star_begin[v + 1]; ++k, ++i) F_[c_.star_spoke[k]] = saved[i];
        if (bad) {
          heap_.update(v, 0.0);
          continue;
        }
      }
      apply(v, m);
      visited_[v] = 1;
      heap_.update(v, key(v));
      for (int k = c_.star_begin[v]; k < c_.star_begin[v + 1]; ++k) heap_.update(c_.star_nbr[k], key(c_.star_nbr[k]));
    }
  }

  // Stage 3 (and the whole GTP baseline): free diffusion until every step is below threshold.
  // With the pole guard (three-step), a move that would turn a non-pole into a pole is applied
  // only as the first of a short chain in which the new pole makes its own optimal move, and so
  // on, until no new pole is left (the pole walks and vanishes); if the chain does not close
  // within kChain moves, the move is deferred until a neighbour of v moves.
  static constexpr int kChain = 256;
  static constexpr int kMaxPoles = 4;

  void stage3() {
    if (guard_) {
      index_.resize(c_.n_vertices);  // kept up to date by pole_free_chain
      stuck_before_.assign(c_.n_vertices, 0);
      for (int v = 0; v < c_.n_vertices; ++v) index_[v] = vertex_index(c_, F_, v, tau_);
    }
    for (int v = 0; v < c_.n_vertices; ++v) heap_.update(v, step_key(v));
    initial_top_ = heap_.top_key();
    while (!capped_ && heap_.top_key() > threshold_) {
      const int v = heap_.top();
      const WhiteheadMove m = optimal_move(c_, alpha_, F_, v, tau_);
      if (!guard_) {
        apply(v, m);
        rekey_around(v);
        continue;
      }
      if (!pole_free_chain(v, m)) {
        heap_.update(v, 0.0);  // deferred until a neighbour moves
        continue;
      }
      for (const auto& [x, mx] : chain_) {  // already in F_
        account(mx);
        rekey_around(x);
      }
    }
  }

  void rekey_around(int v) {
    visited_[v] = 1;
    heap_.update(v, step_key(v));
    for (int k = c_.star_begin[v]; k < c_.star_begin[v + 1]; ++k) heap_.update(c_.star_nbr[k], step_key(c_.star_nbr[k]));
  }

  // Applies the chain starting with (v, m) and returns true if it leaves no new pole ("new"
  // relative to the indices before the chain); otherwise restores F_ and returns false.
  bool pole_free_chain(int v, const WhiteheadMove& m) {
    chain_.clear();
    journal_.clear();
    ++generation_;
    noted_.clear();
    auto note = [&](int y) {
      if (stamp_[y] == generation_) return;
      stamp_[y] = generation_;
      noted_.push_back(y);
      if (index_[y] > 0) stuck_before_[y] = !optimal_move(c_, alpha_, F_, y, tau_).descent;
    };
    auto push = [&](int x, const WhiteheadMove& mx) {
      note(x);
      for (int k = c_.star_begin[x]; k < c_.star_begin[x + 1]; ++k) note(c_.star_nbr[k]);
      journal_.push_back({x, static_cast<int>(saved_.size())});
      for (int k = c_.star_begin[x]; k < c_.star_begin[x + 1]; ++k) saved_.push_back(F_[c_.star_spoke[k]]);
      apply_move(c_, F_, x, mx);
      chain_.emplace_back(x, mx);
    };
    saved_.clear();
    push(v, m);
    for (int step = 0; step < kChain; ++step) {
      int pole = -1, count = 0;
      now_index_.clear();
      bool new_stuck = false;  // a pole that could move and now cannot
      for (int y : noted_) {
        now_index_.push_back(vertex_index(c_, F_, y, tau_));
        if (now_index_.back() <= 0) continue;
        if (index_[y] <= 0) {
          pole = y;
          ++count;
        } else if (!stuck_before_[y] && !optimal_move(c_, alpha_, F_, y, tau_).descent) {
          new_stuck = true;
        }
      }
      if (new_stuck) break;
      if (count == 0) {
        for (size_t i = 0; i < noted_.size(); ++i) index_[noted_[i]] = now_index_[i];
        return true;
      }
      if (count > kMaxPoles) break;
      const WhiteheadMove mp = optimal_move(c_, alpha_, F_, pole, tau_);
      if (!mp.descent) {
        if (o_.absorb_stuck_poles && absorb(pole, push)) continue;
        break;
      }
      push(pole, mp);
    }
    for (auto it = journal_.rbegin(); it != journal_.rend(); ++it) {
      int i = it->second;
      for (int k = c_.star_begin[it->first]; k < c_.star_begin[it->first + 1]; ++k) F_[c_.star_spoke[k]] = saved_[i++];
    }
    return false;
  }

  // A pole the chain reached that has no descent move of its own: the first descent move of a
  // neighbour that leaves it with index <= 0 (typically an adjacent zero taking it in) is kept
  // in the chain; returns false, with F_ as before, if no neighbour's move does.
  template <class Push>
  bool absorb(int pole, Push& push) {
    for (int k = c_.star_begin[pole]; k < c_.star_begin[pole + 1]; ++k) {
      const int w = c_.star_nbr[k];
      const WhiteheadMove mw = optimal_move(c_, alpha_, F_, w, tau_);
      if (!mw.descent) continue;
      push(w, mw);
      if (vertex_index(c_, F_, pole, tau_) <= 0) return true;
      const auto [x, offset] = journal_.back();  // undo this move
      int i = offset;
      for (int kk = c_.star_begin[x]; kk < c_.star_begin[x + 1]; ++kk) F_[c_.star_spoke[kk]] = saved_[i++];
      saved_.resize(offset);
      journal_.pop_back();
      chain_.pop_back();
    }
    return false;
  }

  const Connectivity& c_;
  const std::vector<double>& alpha_;
  std::vector<double> F_;
  const DiffusionOptions& o_;
  VertexHeap heap_;
  double wmax_;
  int first_ = 1, last_ = 3;
  std::vector<char>* visited_in_ = nullptr;  // Fast solver: visited flags kept across calls
  std::vector<double>* keys_out_ = nullptr;  // Fast solver: the final step keys
  double tau_ = 0.0, threshold_ = 0.0, stage1_threshold_ = 0.0, energy_ = 0.0, initial_top_ = 0.0;
  long long moves_ = 0, max_moves_ = 0;
  bool capped_ = false;
  bool guard_ = false;
  int stage_ = 3;
  std::vector<char> visited_, marked_;
  std::vector<int> before_;
  std::vector<double> saved_;
  std::vector<std::pair<int, WhiteheadMove>> chain_;
  std::vector<std::pair<int, int>> journal_;  // (vertex, offset of its saved spokes in saved_)
  std::vector<int> stamp_, index_, now_index_, noted_;  // index_: vertex indices during stage 3
  std::vector<char> stuck_before_;
  int generation_ = 0;
};

}  // namespace

namespace detail {

DiffusionResult whitehead_stages(const Connectivity& c, const std::vector<double>& alpha, std::vector<double> F,
                                 double weight_max, const DiffusionOptions& opts, int first_stage, int last_stage,
                                 std::vector<char>* visited, std::vector<double>* keys) {
  Diffuser d(c, alpha, std::move(F), weight_max, opts, first_stage, last_stage, visited, keys);
  return d.run();
}

}  // namespace detail

void check_diffusion_options(const DiffusionOptions& opts) {
  if (!(opts.tolerance > 0.0 && std::isfinite(opts.tolerance))) throw InvalidInput("tolerance must be positive and finite");
  if (opts.max_moves < 0) throw InvalidInput("max_moves must be >= 0 (0: the default cap)");
}

DiffusionResult diffuse(const Connectivity& c, const std::vector<double>& alpha, std::vector<double> F0,
                        double weight_max, const DiffusionOptions& opts) {
  check_diffusion_options(opts);
  if (!(weight_max > 0.0)) throw InvalidInput("the largest loop weight must be positive");
  if (!(opts.stage1_tolerance > 0.0)) throw InvalidInput("stage1_tolerance must be positive");
  if (F0.size() != static_cast<size_t>(c.n_edges) || alpha.size() != static_cast<size_t>(c.n_edges))
    throw InvalidInput("foliation and weights must have one value per edge");
  if (opts.solver == DiffusionSolver::Fast && opts.method == DiffusionMethod::ThreeStep)
    return fast_diffuse(c, alpha, std::move(F0), weight_max, opts);
  Diffuser d(c, alpha, std::move(F0), weight_max, opts);
  return d.run();
}

}  // namespace hqd
