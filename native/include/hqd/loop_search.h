// hqd/loop_search.h -- candidate loops found automatically, for tests, demos and benchmarks.
//
// Greedy homotopy generators (Erickson & Whittlesey, "Greedy optimal homotopy and homology
// generators", SODA 2005), which the paper cites for admissible curves (Sec. 5.7, [43]): from a
// root, a shortest-path tree T, a maximum spanning cotree of the remaining edges weighted by the
// length of the loop they close; the 2g edges in neither close 2g simple non-contractible loops.
// Several roots give several families; `greedy_admissible` picks disjoint, admissible subsets.
//
// `automatic_loops` builds admissible systems from them: `Handles`, g disjoint loops that do not
// separate the surface even together, chosen shortest first (one around each handle, the
// paper's Fig. 21); `Tunnels`, for each handle loop the shortest closed path crossing it once and
// no other handle loop, the g of them disjoint.  (The 3g - 3 pants system is still to come.)
#pragma once

#include "hqd/loops.h"
#include "hqd/mesh.h"

#include <string>
#include <vector>

namespace hqd {

struct LoopSearchOptions {
  int roots = 6;  ///< number of roots, spread by farthest-point sampling from vertex 0
};

/// Simple, non-contractible edge loops (vertex cycles), shortest first within each root.
std::vector<std::vector<int>> candidate_loops(const TriMesh& mesh, const Connectivity& c,
                                              const LoopSearchOptions& opts = {});

enum class AutoLoopMode {
  Handles,  ///< g short, disjoint, jointly non-separating loops
  Tunnels,  ///< g disjoint loops, the i-th crossing the i-th handle loop once
};

/// "handles" or "tunnels" -> the mode.  \throw InvalidInput naming the accepted modes.
AutoLoopMode parse_auto_loop_mode(const std::string& name);
const char* auto_loop_mode_name(AutoLoopMode mode);

struct AutoLoopOptions {
  AutoLoopMode mode = AutoLoopMode::Handles;
  int roots = 16;       ///< roots of the candidate families
  double weight = 1.0;  ///< weight of every loop
};

/// An admissible system found automatically; deterministic for a given mesh.
/// \throw TopologyError if the candidates do not contain such a system (it names the mode).
std::vector<Loop> automatic_loops(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& opts = {});

/// Up to `how_many` distinct admissible loop sets of 1 .. 3g - 3 loops (cycling through the
/// sizes), from candidate_loops taken in shuffled orders (deterministic for a given seed).  The
/// i-th loop of a set gets weight 1 + 0.5 i.  For tests and benchmarks over many configurations.
std::vector<std::vector<Loop>> admissible_configurations(const TriMesh& mesh, const Connectivity& c, int genus,
                                                         int how_many, unsigned seed);

/// Geometric length of a vertex cycle.
double loop_length(const TriMesh& mesh, const std::vector<int>& cycle);

/// Takes candidates in `order` and keeps each one that, added to those kept so far, still gives
/// a valid initial foliation (validate_loops and disjoint strips), until `count` are kept.
std::vector<Loop> greedy_admissible(const Connectivity& c, int genus, const std::vector<std::vector<int>>& candidates,
                                    const std::vector<int>& order, int count, double weight = 1.0);

}  // namespace hqd
