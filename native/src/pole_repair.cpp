// Pole repair by a regular disk (hqd/pole_repair.h states the method).
#include "hqd/pole_repair.h"

#include "hqd/foliation.h"
#include "graph_search.h"

#include <Eigen/Sparse>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace hqd {
namespace {

class DiskRepair {
 public:
  DiskRepair(const Connectivity& c, const std::vector<double>& alpha, std::vector<double>& F, double tau,
             const ClassCheck& keeps_class)
      : c_(c),
        alpha_(alpha),
        F_(F),
        tau_(tau),
        keeps_class_(keeps_class),
        in_(c.n_vertices, 0),
        face_in_(c.n_faces, 0),
        u_(c.n_vertices, 0.0),
        sign_(c.n_vertices, 0),
        run_(c.star_spoke.size(), 0) {}

  // Replaces the disk of radius r around pole p and its zero_rank-th nearest zero (growing it
  // where it breaks the boundary's indices); true if a replacement was kept.
  bool attempt(int p, int zero_rank, int r, double& energy_change) {
    if (!build_disk(p, zero_rank, r)) return clear(false);
    for (int regrown = 0;; ++regrown) {
      if (!boundary_u()) return clear(false);
      solve_interior();
      std::vector<int> broken;
      if (replace(energy_change, broken)) return clear(true);
      if (broken.empty() || regrown >= kRegrow) return clear(false);
      // Boundary vertices that the new values make singular: take them and their ring in.
      std::vector<int> order = inner_;
      order.insert(order.end(), broken.begin(), broken.end());
      for (int b : broken)
        for (int k = c_.star_begin[b]; k < c_.star_begin[b + 1]; ++k) order.push_back(c_.star_nbr[k]);
      clear(false);
      if (!grow(order) || in_[p] != kInner) return clear(false);
    }
  }

 private:
  enum : char { kOut = 0, kInner = 1, kBoundary = 2 };
  static constexpr int kRegrow = 4;  // times a disk takes in the boundary vertices it broke

  bool clear(bool result) {
    for (int v : touched_) in_[v] = kOut, sign_[v] = 0;
    for (int f : faces_) face_in_[f] = 0;
    touched_.clear(), inner_.clear(), boundary_.clear(), faces_.clear();
    return result;
  }

  // The path from p to the vertex of the zero_rank-th nearest simple zero (0: the nearest),
  // widened by r rings, grown one vertex at a time so that it stays a disk.
  bool build_disk(int p, int zero_rank, int r) {
    const int nv = c_.n_vertices;
    if (zero_.empty()) {
      // zero_[v]: 1 + the id of a simple zero at v (a zero vertex of index -1, or a corner of a
      // zero face), else 0.  A pole and a simple zero make a regular point; a double zero would
      // not.  Recomputed after every kept disk.
      zero_.assign(nv, 0);
      for (int v = 0; v < nv; ++v)
        if (vertex_index(c_, F_, v, tau_) == -1) zero_[v] = 1 + v;
      for (int f = 0; f < c_.n_faces; ++f) {
        const auto& e = c_.face_edges[f];  // a zero face, not an all-zero one (also index -1)
        if (face_index(c_, F_, f, tau_) < 0 && F_[e[0]] > tau_ && F_[e[1]] > tau_ && F_[e[2]] > tau_)
          for (int v : c_.face_vertices[f]) zero_[v] = 1 + nv + f;
      }
    }
    if (path_pole_ != p || path_rank_ != zero_rank) {  // the same for every radius
      path_pole_ = p, path_rank_ = zero_rank;
      path_ = zero_path(p, zero_rank);
    }
    if (path_.empty()) return false;
    std::vector<int> ring(nv, -1), order;
    for (int x : path_) ring[x] = 0, order.push_back(x);
    for (size_t h = 0; h < order.size(); ++h) {
      const int x = order[h];
      if (ring[x] >= r) continue;
      for (int k = c_.star_begin[x]; k < c_.star_begin[x + 1]; ++k)
        if (ring[c_.star_nbr[k]] < 0) ring[c_.star_nbr[k]] = ring[x] + 1, order.push_back(c_.star_nbr[k]);
    }
    return grow(order) && in_[p] == kInner && in_[path_.back()] == kInner;
  }

  // The path from p to its zero_rank-th nearest simple zero (p first), or empty.
  std::vector<int> zero_path(int p, int zero_rank) const {
    const int nv = c_.n_vertices;
    const std::vector<int>& zero = zero_;
    // Nearest in the transverse measure: a path along the pole's leaf crosses no leaf, so the
    // zero it reaches first is the one on (or nearest to) that leaf.  A small cost per edge
    // keeps the paths short where F is 0.
    double fmax = 0.0;
    for (double x : F_) fmax = std::max(fmax, x);
    const double per_edge = 1e-6 * fmax;
    std::vector<int> parent(nv, -2), seen;
    std::vector<double> dist(nv, INFINITY);
    using Item = std::pair<double, int>;
    std::vector<Item> heap{{0.0, p}};
    dist[p] = 0.0, parent[p] = -1;
    int z = -1;
    while (!heap.empty() && z < 0) {
      std::pop_heap(heap.begin(), heap.end(), std::greater<Item>());
      const auto [d, x] = heap.back();
      heap.pop_back();
      if (d > dist[x]) continue;
      if (zero[x] && std::find(seen.begin(), seen.end(), zero[x]) == seen.end()) {
        if (static_cast<int>(seen.size()) == zero_rank) z = x;
        seen.push_back(zero[x]);
      }
      for (int k = c_.star_begin[x]; k < c_.star_begin[x + 1]; ++k) {
        const int w = c_.star_nbr[k];
        const double dw = d + F_[c_.star_spoke[k]] + per_edge;
        if (dw < dist[w]) {
          dist[w] = dw, parent[w] = x;
          heap.push_back({dw, w});
          std::push_heap(heap.begin(), heap.end(), std::greater<Item>());
        }
      }
    }
    std::vector<int> path;
    if (z < 0) return path;
    for (int x = z; x != -1; x = parent[x]) path.push_back(x);
    std::reverse(path.begin(), path.end());
    return path;
  }

  // The disk whose interior takes in, in this order and as far as it stays a disk, the vertices
  // of `order` (order[0] first; the others once they touch it).
  bool grow(const std::vector<int>& order) {
    if (order.empty() || !add_inner(order[0])) return false;
    for (bool added = true; added;) {
      added = false;
      for (int v : order)
        if (in_[v] == kBoundary && add_inner(v)) added = true;
    }
    for (int x : touched_) (in_[x] == kInner ? inner_ : boundary_).push_back(x);
    return !boundary_.empty();
  }

  // Makes v interior if the faces touching the interior stay a disk: the faces of v's star that
  // are new must form one fan whose inner rim vertices are all outside the disk (otherwise the
  // disk would close up around a handle or touch itself).
  bool add_inner(int v) {
    const int b = c_.star_begin[v], n = c_.valence(v);
    std::vector<int> rim;  // vertices the disk gains; distinct, or the star is not a disk
    auto distinct = [&rim] {
      std::sort(rim.begin(), rim.end());
      return std::adjacent_find(rim.begin(), rim.end()) == rim.end();
    };
    if (touched_.empty()) {
      for (int k = b; k < b + n; ++k) rim.push_back(c_.star_nbr[k]);
      if (!distinct()) return false;
    } else {
      if (in_[v] != kBoundary) return false;
      int runs = 0, first = -1, in_disk = 0;
      for (int k = 0; k < n; ++k) {
        const bool here = face_in_[c_.star_face[b + k]], before = face_in_[c_.star_face[b + (k + n - 1) % n]];
        in_disk += here;
        if (!here && before) ++runs, first = k;
      }
      if (in_disk < n) {
        if (runs != 1) return false;
        // New faces first .. last lie between spokes first .. last + 1; the spokes strictly
        // inside the fan lead to its new rim vertices.
        for (int j = (first + 1) % n; !face_in_[c_.star_face[b + j]]; j = (j + 1) % n) {
          if (in_[c_.star_nbr[b + j]] != kOut) return false;
          rim.push_back(c_.star_nbr[b + j]);
        }
        if (!distinct()) return false;
      }
    }
    mark(v, kInner);
    for (int k = b; k < b + n; ++k) {
      const int f = c_.star_face[k];
      if (!face_in_[f]) face_in_[f] = 1, faces_.push_back(f);
      if (in_[c_.star_nbr[k]] == kOut) mark(c_.star_nbr[k], kBoundary);
    }
    return true;
  }

  void mark(int v, char what) {
    if (in_[v] == kOut) touched_.push_back(v);
    in_[v] = what;
  }

  // u on the boundary, from the sectors of its regular vertices; false if it does not close up.
  bool boundary_u() {
    for (int b : boundary_) {
      if (vertex_index(c_, F_, b, tau_) != 0) return false;
      const auto s = sectors(c_, F_, b, tau_);
      if (s.size() != 2) return false;
      const int n = c_.valence(b), b0 = c_.star_begin[b];
      for (int k = b0; k < b0 + n; ++k)
        if (F_[c_.star_spoke[k]] <= tau_) return false;
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < s[i].second; ++j) run_[b0 + (s[i].first + j) % n] = i == 0 ? 1 : -1;
    }
    auto slot = [&](int b, int e) {  // the spoke of b along edge e (edges may be multiple)
      for (int k = c_.star_begin[b]; k < c_.star_begin[b + 1]; ++k)
        if (c_.star_spoke[k] == e) return k;
      return -1;
    };
    const double tol = 1e3 * tau_;
    std::vector<int> stack{boundary_[0]};
    sign_[boundary_[0]] = 1;
    u_[boundary_[0]] = 0.0;
    while (!stack.empty()) {
      const int a = stack.back();
      stack.pop_back();
      for (int k = c_.star_begin[a]; k < c_.star_begin[a + 1]; ++k) {
        const int b = c_.star_nbr[k], e = c_.star_spoke[k];
        // Walk the disk's boundary only (one face of e in the disk): a chord, both faces in it,
        // could have the pole on one side and the zero on the other.
        if (in_[b] != kBoundary || face_in_[c_.edge_faces[e][0]] + face_in_[c_.edge_faces[e][1]] != 1) continue;
        const double du = sign_[a] * run_[k] * F_[e];
        const int sb = -sign_[a] * run_[k] * run_[slot(b, e)];  // e leaves b the other way
        if (!sign_[b]) {
          sign_[b] = sb, u_[b] = u_[a] + du;
          stack.push_back(b);
        } else if (sign_[b] != sb || std::abs(u_[b] - u_[a] - du) > tol) {
          return false;
        }
      }
    }
    for (int b : boundary_)
      if (!sign_[b]) return false;
    // Chords keep their values: u must agree with them.
    for (int a : boundary_)
      for (int k = c_.star_begin[a]; k < c_.star_begin[a + 1]; ++k) {
        const int b = c_.star_nbr[k], e = c_.star_spoke[k];
        if (in_[b] == kBoundary && face_in_[c_.edge_faces[e][0]] && face_in_[c_.edge_faces[e][1]] &&
            std::abs(std::abs(u_[a] - u_[b]) - F_[e]) > tol)
          return false;
      }
    return true;
  }

  void solve_interior() {
    std::vector<int> local(c_.n_vertices, -1);
    for (size_t i = 0; i < inner_.size(); ++i) local[inner_[i]] = static_cast<int>(i);
    std::vector<Eigen::Triplet<double>> t;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(inner_.size()));
    for (int x : inner_)
      for (int k = c_.star_begin[x]; k < c_.star_begin[x + 1]; ++k) {
        const int w = c_.star_nbr[k];
        const double a = alpha_[c_.star_spoke[k]];
        t.emplace_back(local[x], local[x], a);
        if (in_[w] == kInner) t.emplace_back(local[x], local[w], -a);
        else rhs[local[x]] += a * u_[w];
      }
    Eigen::SparseMatrix<double> A(rhs.size(), rhs.size());
    A.setFromTriplets(t.begin(), t.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
    const Eigen::VectorXd x = ldlt.solve(rhs);
    for (int v : inner_) u_[v] = x[local[v]];
  }

  // Writes the new values; keeps them if they lower the energy and add no pole, else restores F
  // and lists in `broken` the boundary vertices whose index the new values changed.
  bool replace(double& energy_change, std::vector<int>& broken) {
    std::vector<std::pair<int, double>> saved;
    double dE = 0.0;
    for (int x : inner_)
      for (int k = c_.star_begin[x]; k < c_.star_begin[x + 1]; ++k) {
        const int e = c_.star_spoke[k], w = c_.star_nbr[k];
        if (in_[w] == kInner && w < x) continue;  // once per edge
        const double value = std::abs(u_[x] - u_[w]);
        if (!std::isfinite(value)) return false;
        saved.emplace_back(e, F_[e]);
        dE += alpha_[e] * (value * value - F_[e] * F_[e]);
      }
    auto poles = [&] {
      int n = 0;
      for (int v : touched_) n += vertex_index(c_, F_, v, tau_) > 0;
      return n;
    };
    const int before = poles();
    std::vector<int> index_before;
    for (int b : boundary_) index_before.push_back(vertex_index(c_, F_, b, tau_));
    for (int x : inner_)
      for (int k = c_.star_begin[x]; k < c_.star_begin[x + 1]; ++k) F_[c_.star_spoke[k]] = std::abs(u_[x] - u_[c_.star_nbr[k]]);
    bool valid = true;
    for (int f : faces_) valid = valid && face_valid(c_, F_, f, tau_);
    if (valid && dE < 0.0 && poles() <= before && (!keeps_class_ || keeps_class_(F_))) {
      energy_change = dE;
      zero_.clear();
      path_pole_ = -1;
      return true;
    }
    for (size_t i = 0; i < boundary_.size(); ++i)
      if (vertex_index(c_, F_, boundary_[i], tau_) != index_before[i]) broken.push_back(boundary_[i]);
    for (const auto& [e, value] : saved) F_[e] = value;
    return false;
  }

  const Connectivity& c_;
  const std::vector<double>& alpha_;
  std::vector<double>& F_;
  double tau_;
  const ClassCheck& keeps_class_;
  std::vector<char> in_, face_in_;
  std::vector<double> u_;
  std::vector<int> sign_, run_, zero_;
  int path_pole_ = -1, path_rank_ = -1;  // path_: from path_pole_ to its path_rank_-th zero
  std::vector<int> path_;
  std::vector<int> touched_, inner_, boundary_, faces_;
};

}  // namespace

PoleRepairResult repair_poles(const Connectivity& c, const std::vector<double>& alpha, std::vector<double>& F,
                              double tau, const PoleRepairOptions& opts, const ClassCheck& keeps_class) {
  PoleRepairResult result;
  std::vector<int> poles;
  for (int v = 0; v < c.n_vertices; ++v)
    if (vertex_index(c, F, v, tau) > 0) poles.push_back(v);
  result.poles_before = static_cast<int>(poles.size());
  if (result.poles_before > opts.max_poles) return result;
  DiskRepair disk(c, alpha, F, tau, keeps_class);
  for (int p : poles) {
    if (vertex_index(c, F, p, tau) <= 0) continue;  // an earlier disk took it in
    bool kept = false;
    for (int zero = 0; zero < opts.zeros_tried && !kept; ++zero)
      for (int r = 1; r <= opts.max_radius && !kept; ++r) {
        double dE = 0.0;
        if ((kept = disk.attempt(p, zero, r, dE))) {
          ++result.repaired;
          result.energy_change += dE;
        }
      }
  }
  return result;
}

bool ClassFloors::holds(const Connectivity& c, const std::vector<double>& F, double slack,
                        const std::vector<int>* loops, std::vector<int>* failed) const {
  if (failed) failed->clear();
  const int n = loops ? static_cast<int>(loops->size()) : static_cast<int>(odd_edges.size());
  bool ok = true;
  for (int j = 0; j < n; ++j) {
    const int i = loops ? (*loops)[j] : j;
    if (odd_path_measure(c, F, odd_edges[i], floor[i] - slack) >= floor[i] - slack) continue;
    ok = false;
    if (!failed) return false;
    failed->push_back(i);
  }
  return ok;
}

ClassFloors class_floors(const Connectivity& c, const std::vector<double>& F0, double tau) {
  // A strip face (w, w, 0) joins its two rungs; the rungs of one loop form one component.
  detail::DisjointSets sets(c.n_edges);
  for (int f = 0; f < c.n_faces; ++f) {
    int first = -1;
    for (int e : c.face_edges[f]) {
      if (F0[e] <= tau) continue;
      if (first < 0) first = e;
      else sets.unite(first, e);
    }
  }
  ClassFloors out;
  std::vector<int> slot(c.n_edges, -1);
  for (int e = 0; e < c.n_edges; ++e) {
    if (F0[e] <= tau) continue;
    const int root = sets.find(e);
    if (slot[root] < 0) slot[root] = static_cast<int>(out.odd_edges.size()), out.odd_edges.emplace_back();
    out.odd_edges[slot[root]].push_back(e);
  }
  for (const auto& odd : out.odd_edges) out.floor.push_back(odd_path_measure(c, F0, odd));
  return out;
}

ClassFloors class_floors(const Connectivity& c, const std::vector<double>& F0,
                         const std::vector<std::vector<int>>& loop_odd_edges) {
  ClassFloors out;
  out.odd_edges = loop_odd_edges;
  for (const auto& odd : out.odd_edges) out.floor.push_back(odd_path_measure(c, F0, odd));
  return out;
}

}  // namespace hqd
