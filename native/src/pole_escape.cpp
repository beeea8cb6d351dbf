// Stuck poles taken away by short sequences of Whitehead moves (hqd/pole_escape.h states the
// method).
#include "hqd/pole_escape.h"

#include "hqd/errors.h"
#include "hqd/foliation.h"

#include <algorithm>
#include <string>
#include <vector>

namespace hqd {
namespace {

class Escape {
 public:
  Escape(const Connectivity& c, const std::vector<double>& alpha, std::vector<double>& F, double tau,
         const PoleEscapeOptions& opts)
      : c_(c), alpha_(alpha), F_(F), tau_(tau), opts_(opts), ring_(c.n_vertices, -1) {}

  // Searches a sequence around pole p; applies it and returns its length, or returns 0 with F
  // as it was.
  int run(int p) {
    p_ = p;
    gather();
    path_ = 0;
    save_.clear();
    left_ = opts_.max_moves_tried;
    bool found = false;
    for (int depth = 1; depth <= opts_.max_sequence_length && !found && left_ > 0; ++depth) found = search(depth, true);
    for (int v : seen_) ring_[v] = -1;
    return found ? path_ : 0;
  }
  long long moves_tried() const { return tried_; }

 private:
  // The vertices within radius + 1 rings (ring_ holds their distance), the movable ones (within
  // radius), and the faces whose index a move there can change.
  void gather() {
    seen_.assign(1, p_);
    ring_[p_] = 0;
    for (size_t i = 0; i < seen_.size(); ++i) {
      const int x = seen_[i];
      if (ring_[x] > opts_.radius) continue;
      for (int k = c_.star_begin[x]; k < c_.star_begin[x + 1]; ++k) {
        const int y = c_.star_nbr[k];
        if (ring_[y] < 0) ring_[y] = ring_[x] + 1, seen_.push_back(y);
      }
    }
    movable_.clear();
    faces_.clear();
    for (int x : seen_)
      if (ring_[x] <= opts_.radius) {
        movable_.push_back(x);
        for (int k = c_.star_begin[x]; k < c_.star_begin[x + 1]; ++k) faces_.push_back(c_.star_face[k]);
      }
    std::sort(faces_.begin(), faces_.end());
    faces_.erase(std::unique(faces_.begin(), faces_.end()), faces_.end());
  }

  bool pole_left() const {
    for (int x : seen_)
      if (vertex_index(c_, F_, x, tau_) > 0) return true;
    for (int f : faces_)
      if (!face_valid(c_, F_, f, tau_) || face_index(c_, F_, f, tau_) > 0) return true;
    return false;
  }

  // Depth-first over sequences of at most `depth` more moves; F holds the sequence so far.
  bool search(int depth, bool first) {
    for (int v : movable_) {
      if (first && ring_[v] != 1) continue;
      const int b = c_.star_begin[v], n = c_.valence(v);
      for (const auto& [s0, size] : sectors(c_, F_, v, tau_)) {
        double total = 0.0, W = 0.0, A = 0.0, dmax = 0.0;
        int snap = -1;
        bool zero_spoke = false;
        for (int k = 0; k < n; ++k) {
          const int e = c_.star_spoke[b + k];
          total += alpha_[e] * F_[e];
          W += alpha_[e];
        }
        for (int j = 0; j < size; ++j) {
          const int e = c_.star_spoke[b + (s0 + j) % n];
          if (F_[e] <= tau_) zero_spoke = true;
          A += alpha_[e] * F_[e];
          if (snap < 0 || F_[e] < dmax) dmax = F_[e], snap = (s0 + j) % n;
        }
        if (zero_spoke) continue;  // such a sector never decreases
        const int inner = size == n ? n : size - 1;
        for (int j = 0; j < inner; ++j) {
          const int k = (s0 + j) % n;
          const double event = 0.5 * (F_[c_.star_spoke[b + k]] + F_[c_.star_spoke[b + (k + 1) % n]] - F_[c_.star_rim[b + k]]);
          if (event < dmax) dmax = event, snap = -1;
        }
        if (!(dmax > tau_)) continue;
        const double optimal = W > 0.0 ? (2.0 * A - total) / W : 0.0;
        double steps[2];
        int n_steps = 0;
        if (optimal > tau_ && optimal < dmax) steps[n_steps++] = optimal;
        steps[n_steps++] = dmax;
        for (int i = 0; i < n_steps; ++i) {
          if (left_-- <= 0) return false;
          ++tried_;
          WhiteheadMove m;
          m.descent = true;  // apply_move's flag: a valid move, whichever way the energy goes
          m.sector_first = s0;
          m.sector_size = size;
          m.delta = steps[i];
          m.snap_spoke = steps[i] == dmax ? snap : -1;
          save_.resize(save_.size() + n);
          double* saved = save_.data() + save_.size() - n;
          for (int k = 0; k < n; ++k) saved[k] = F_[c_.star_spoke[b + k]];
          apply_move(c_, F_, v, m);
          ++path_;
          if (!pole_left() || (depth > 1 && search(depth - 1, false))) return true;
          --path_;
          saved = save_.data() + save_.size() - n;
          for (int k = 0; k < n; ++k) F_[c_.star_spoke[b + k]] = saved[k];
          save_.resize(save_.size() - n);
        }
      }
    }
    return false;
  }

  const Connectivity& c_;
  const std::vector<double>& alpha_;
  std::vector<double>& F_;
  const double tau_;
  const PoleEscapeOptions& opts_;
  std::vector<int> ring_;  // distance from p_ for the vertices in seen_, else -1
  std::vector<int> seen_, movable_, faces_;
  std::vector<double> save_;  // the stars' values before each move of the current sequence
  int p_ = -1, path_ = 0;
  long long left_ = 0, tried_ = 0;
};

}  // namespace

PoleEscapeResult escape_poles(const Connectivity& c, const std::vector<double>& alpha, std::vector<double>& F,
                              double tau, const PoleEscapeOptions& opts) {
  if (static_cast<int>(F.size()) != c.n_edges || static_cast<int>(alpha.size()) != c.n_edges)
    throw InvalidInput("escape_poles: " + std::to_string(F.size()) + " values and " + std::to_string(alpha.size()) +
                       " weights for " + std::to_string(c.n_edges) + " edges");
  PoleEscapeResult r;
  std::vector<int> poles;
  for (const Singularity& s : classify(c, F, tau).poles)
    if (!s.is_face) poles.push_back(s.id);
  r.poles_before = r.poles_left = static_cast<int>(poles.size());
  if (poles.empty() || opts.max_sequence_length < 1 || opts.radius < 1 || r.poles_before > opts.max_poles) return r;
  Escape e(c, alpha, F, tau, opts);
  for (int p : poles)
    if (vertex_index(c, F, p, tau) > 0) r.moves += e.run(p);  // else taken by an earlier sequence
  r.moves_tried = e.moves_tried();
  // A sequence leaves no pole near its own and changes no index elsewhere: no new pole.
  r.poles_left = 0;
  for (int p : poles) r.poles_left += vertex_index(c, F, p, tau) > 0 ? 1 : 0;
  r.escaped = r.poles_before - r.poles_left;
  return r;
}

}  // namespace hqd
