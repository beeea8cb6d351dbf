// Pole repair by a regular disk (hqd/pole_repair.h states the method).
#include "hqd/pole_repair.h"

#include "hqd/foliation.h"
#include "graph_search.h"

#include <Eigen/Sparse>

#include <algorithm>
#include <cmath>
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
    for (int grow = 0;; ++grow) {
      if (!boundary_u()) return clear(false);
      solve_interior();
      std::vector<int> broken;
      if (replace(energy_change, broken)) return clear(true);
      if (broken.empty() || grow >= kRegrow) return clear(false);
      // Boundary vertices that the new values make singular: take them and their ring in.
      std::vector<int> seeds = inner_;
      for (int b : broken)
        for (int k = c_.star_begin[b]; k < c_.star_begin[b + 1]; ++k) seeds.push_back(c_.star_nbr[k]);
      seeds.insert(seeds.end(), broken.begin(), broken.end());
      clear(false);
      if (!finish_disk(seeds)) return clear(false);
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

  // The path from p to the vertex of the zero_rank-th nearest zero (0: the nearest), widened by
  // r rings, holes filled.
  bool build_disk(int p, int zero_rank, int r) {
    const int nv = c_.n_vertices;
    // zero[v]: 1 + the id of a zero at v (a zero vertex, or a corner of a zero face), else 0.
    std::vector<int> zero(nv, 0);
    for (int v = 0; v < nv; ++v)
      if (vertex_index(c_, F_, v, tau_) < 0) zero[v] = 1 + v;
    for (int f = 0; f < c_.n_faces; ++f)
      if (face_index(c_, F_, f, tau_) < 0)
        for (int v : c_.face_vertices[f]) zero[v] = 1 + nv + f;
    std::vector<int> parent(nv, -2), queue{p}, seen;
    parent[p] = -1;
    int z = -1;
    for (size_t h = 0; h < queue.size() && z < 0; ++h) {
      const int x = queue[h];
      if (zero[x] && std::find(seen.begin(), seen.end(), zero[x]) == seen.end()) {
        if (static_cast<int>(seen.size()) == zero_rank) z = x;
        seen.push_back(zero[x]);
      }
      for (int k = c_.star_begin[x]; k < c_.star_begin[x + 1] && z < 0; ++k)
        if (parent[c_.star_nbr[k]] == -2) parent[c_.star_nbr[k]] = x, queue.push_back(c_.star_nbr[k]);
    }
    if (z < 0) return false;
    std::vector<int> ring(nv, -1), grow;
    for (int x = z; x != -1; x = parent[x]) ring[x] = 0, grow.push_back(x);
    for (size_t h = 0; h < grow.size(); ++h) {
      const int x = grow[h];
      if (ring[x] >= r) continue;
      for (int k = c_.star_begin[x]; k < c_.star_begin[x + 1]; ++k)
        if (ring[c_.star_nbr[k]] < 0) ring[c_.star_nbr[k]] = ring[x] + 1, grow.push_back(c_.star_nbr[k]);
    }
    return finish_disk(grow);
  }

  // The disk made of `seeds` (marked interior), its holes and its boundary ring; false if it
  // is not a disk.
  bool finish_disk(const std::vector<int>& seeds) {
    const int nv = c_.n_vertices;
    for (int x : seeds) mark(x, kInner);
    // Holes: the faces away from the tube fall into components by shared edges; all but the
    // largest are enclosed by it, and their vertices join the interior.
    {
      std::vector<int> comp(c_.n_faces, -1), sizes;
      auto touches = [&](int f) {
        for (int v : c_.face_vertices[f])
          if (in_[v] == kInner) return true;
        return false;
      };
      for (int f0 = 0; f0 < c_.n_faces; ++f0) {
        if (comp[f0] >= 0 || touches(f0)) continue;
        const int id = static_cast<int>(sizes.size());
        sizes.push_back(0);
        std::vector<int> stack{f0};
        comp[f0] = id;
        while (!stack.empty()) {
          const int f = stack.back();
          stack.pop_back();
          ++sizes[id];
          for (int e : c_.face_edges[f])
            for (int g : c_.edge_faces[e])
              if (comp[g] < 0 && !touches(g)) comp[g] = id, stack.push_back(g);
        }
      }
      if (sizes.empty()) return false;
      const int big = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
      std::vector<char> outside(nv, 0);
      for (int f = 0; f < c_.n_faces; ++f)
        if (comp[f] == big)
          for (int v : c_.face_vertices[f]) outside[v] = 1;
      for (int f = 0; f < c_.n_faces; ++f)
        for (int v : c_.face_vertices[f])
          if (!outside[v] && in_[v] != kInner) mark(v, kInner);
    }
    for (int x : std::vector<int>(touched_))
      for (int k = c_.star_begin[x]; k < c_.star_begin[x + 1]; ++k)
        if (in_[c_.star_nbr[k]] == kOut) mark(c_.star_nbr[k], kBoundary);
    for (int x : touched_) (in_[x] == kInner ? inner_ : boundary_).push_back(x);
    // Faces with an interior corner; a disk has V - E + F = 1.
    std::vector<int> edges;
    for (int x : inner_)
      for (int k = c_.star_begin[x]; k < c_.star_begin[x + 1]; ++k) {
        const int f = c_.star_face[k];
        if (!face_in_[f]) face_in_[f] = 1, faces_.push_back(f);
      }
    for (int f : faces_)
      for (int e : c_.face_edges[f]) edges.push_back(e);
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    const long chi = static_cast<long>(touched_.size()) - static_cast<long>(edges.size()) + static_cast<long>(faces_.size());
    return chi == 1;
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
        if (in_[b] != kBoundary || !(face_in_[c_.edge_faces[e][0]] || face_in_[c_.edge_faces[e][1]])) continue;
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
  std::vector<int> sign_, run_;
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

bool ClassFloors::holds(const Connectivity& c, const std::vector<double>& F, double slack) const {
  for (size_t i = 0; i < odd_edges.size(); ++i)
    if (odd_path_measure(c, F, odd_edges[i]) < floor[i] - slack) return false;
  return true;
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

}  // namespace hqd
