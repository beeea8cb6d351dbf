// hqd/foliation.h -- discrete measured foliations: markers, sectors, indices, Whitehead moves.
//
// Zhao, Wang & Wang, Sec. 4.2 (after Gortler-Thurston and Palmer's thesis, Ch. 4.2);
// ALGORITHM.md Sec. 1 and 3 states the definitions used here.
//
// A foliation is a value F_e >= 0 per edge (indexed like Connectivity's edges).  Every function
// here takes `tau`, the tolerance of the tight-corner and zero-value tests (1e-12 times the
// largest loop weight is the default everywhere).
#pragma once

#include "hqd/mesh.h"

#include <limits>
#include <vector>

namespace hqd {

/// Tolerance used for tight corners and zero values, relative to the largest weight.
constexpr double kTightTolerance = 1e-12;

/// True if the corner at `v` of face `f` is tight ("o"): F(opposite) = sum of the other two.
bool corner_tight(const Connectivity& c, const std::vector<double>& F, int f, int corner, double tau);
/// Triangle inequalities (non-strict, within tau) hold on face f.
bool face_valid(const Connectivity& c, const std::vector<double>& F, int f, double tau);
/// i(t) = 2 - X(t) - Z(t).
int face_index(const Connectivity& c, const std::vector<double>& F, int f, double tau);
/// i(v) = 2 - O(v) + Z(v).
int vertex_index(const Connectivity& c, const std::vector<double>& F, int v, double tau);

/// A vertex or face of non-zero index.
struct Singularity {
  bool is_face = false;
  int id = -1;
  int index = 0;
};

struct Classification {
  std::vector<Singularity> zeros;  ///< index < 0
  std::vector<Singularity> poles;  ///< index > 0
  int index_sum = 0;               ///< over all vertices and faces; equals 4 - 4g for any values
  int invalid_faces = 0;           ///< faces breaking a triangle inequality ("pole faces")
};
Classification classify(const Connectivity& c, const std::vector<double>& F, double tau);

/// Dirichlet energy sum_e alpha_e F_e^2.
double dirichlet_energy(const std::vector<double>& alpha, const std::vector<double>& F);

/// The optimal discrete Whitehead move at one vertex (ALGORITHM.md Sec. 3).
struct WhiteheadMove {
  bool descent = false;   ///< false: no allowed sector carries more than half the weighted sum
  int sector_first = 0;   ///< star position (0-based) of the first spoke of the decreasing sector
  int sector_size = 0;    ///< its number of spokes (== valence when there is no tight corner)
  double gradient = 0.0;  ///< -G = 2 A_S - sum alpha a  (> 0 for a descent)
  double weight_sum = 0.0;  ///< W = sum alpha over the spokes
  double delta = 0.0;     ///< step, min(-G / W, first event)
  bool clipped = false;   ///< delta stopped at an event (a spoke reaching 0 or a corner going tight)
  int snap_spoke = -1;    ///< star position of a spoke that reaches exactly 0, or -1
};

/// Computes the optimal move at v (does not change F).
WhiteheadMove optimal_move(const Connectivity& c, const std::vector<double>& alpha, const std::vector<double>& F,
                           int v, double tau);
/// Applies a move computed by optimal_move on the same F.
void apply_move(const Connectivity& c, std::vector<double>& F, int v, const WhiteheadMove& m);

/// The sectors at v: runs of star positions between consecutive tight corners, as
/// (first position, size).  Empty when v has exactly one tight corner (a stuck vertex);
/// one sector of all spokes when it has none.
std::vector<std::pair<int, int>> sectors(const Connectivity& c, const std::vector<double>& F, int v, double tau);

/// Class test (ALGORITHM.md Sec. 3): the smallest sum of F over closed edge paths that use the
/// edges of `odd_edges` an odd number of times.  For a loop's rungs this is the transverse
/// measure of the curves crossing the loop once; Whitehead moves keep it.  Returns +inf if no
/// such path exists (a separating loop).  With `bound`, only paths shorter than it are looked
/// for (+inf if there is none): enough to test measure >= bound, and cheaper.
double odd_path_measure(const Connectivity& c, const std::vector<double>& F, const std::vector<int>& odd_edges,
                        double bound = std::numeric_limits<double>::infinity());

}  // namespace hqd
