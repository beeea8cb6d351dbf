// Automatic admissible loops (handles, tunnels): g loops, admissible, jointly non-separating,
// deterministic; the three-step diffusion from them is pole-free with zeros of index 4 - 4g.
#include "support.h"

#include "hqd/generate.h"

using namespace hqd;

namespace {

void check_system(const LoadedMesh& m, AutoLoopMode mode, bool diffuse, const std::string& name) {
  const auto c = build_connectivity(m.mesh);
  const int g = m.report.genus;
  AutoLoopOptions o;
  o.mode = mode;
  const auto loops = automatic_loops(m.mesh, c, g, o);
  ASSERT_EQ(static_cast<int>(loops.size()), g) << name;
  EXPECT_NO_THROW(initial_foliation(c, g, loops)) << name;
  EXPECT_EQ(cut_pieces(c, loops).size(), 1u) << name << ": the loops together must not separate";
  const auto again = automatic_loops(m.mesh, c, g, o);
  ASSERT_EQ(again.size(), loops.size());
  for (size_t i = 0; i < loops.size(); ++i) EXPECT_EQ(again[i].vertices, loops[i].vertices) << name;
  if (!diffuse) return;
  FoliateOptions fo;
  fo.diffusion.tolerance = 1e-5;
  const auto r = foliate(m.mesh, m.report, loops, fo);
  int zero_index = 0;
  for (const auto& z : r.singularities.zeros) zero_index += z.index;
  EXPECT_TRUE(r.singularities.poles.empty()) << name << ": " << r.singularities.poles.size() << " poles";
  EXPECT_EQ(zero_index, 4 - 4 * g) << name;
  EXPECT_TRUE(r.diffusion.converged) << name;
}

}  // namespace

TEST(AutoLoops, ProceduralGenusOneToSix) {
  for (int g = 1; g <= 6; ++g) {
    const auto m = test::load_tri_mesh(generate_surface({g, 8}));
    check_system(m, AutoLoopMode::Handles, true, "procedural g" + std::to_string(g) + " handles");
    check_system(m, AutoLoopMode::Tunnels, true, "procedural g" + std::to_string(g) + " tunnels");
  }
  const auto torus = test::load_tri_mesh(make_torus(24, 10));
  const auto c = build_connectivity(torus.mesh);
  // On a torus of radii 1 and 0.4 the handle loop is a meridian (10 edges around the tube) and
  // the tunnel loop goes around the hole (24 edges).
  EXPECT_EQ(automatic_loops(torus.mesh, c, 1, {AutoLoopMode::Handles}).front().vertices.size(), 10u);
  EXPECT_EQ(automatic_loops(torus.mesh, c, 1, {AutoLoopMode::Tunnels}).front().vertices.size(), 24u);
}

// Every closed genus >= 1 shared mesh: the systems exist and are admissible; the diffusion runs
// on the small ones (the larger ones belong to the benchmark).  Known gaps (see the issue note):
// seahorse_50k (genus 8, slivers down to 0.001 degrees) yields 7 of 8 handle loops, and
// wheel_28k (genus 11) has no tunnel system yet.
TEST(AutoLoops, SharedMeshes) {
  struct Case {
    const char* file;
    bool handles, tunnels, diffuse;
  };
  const Case cases[] = {
      {"trefoil_knot_1k.off", true, true, true}, {"bob_5k.off", true, true, false},
      {"kitten_10k.off", true, true, false},     {"rocker_arm_10k.obj", true, true, false},
      {"kitten_53k.obj", true, true, false},     {"eight_5k.off", true, true, false},
      {"sculpt_6k.off", true, true, false},      {"3holes_4k.off", true, true, true},
      {"3holes_15k.off", true, true, false},     {"genus3_7k.off", true, true, false},
      {"fertility_4k.off", true, true, true},    {"deckel_5k.off", true, true, true},
      {"fertility_23k.off", true, true, false},  {"botijo_41k.off", true, true, false},
      {"wheel_28k.off", true, false, false},
  };
  int found = 0;
  for (const auto& k : cases) {
    const auto path = test::shared_mesh(k.file);
    if (!path) continue;
    ++found;
    const auto m = load_mesh(*path);
    if (k.handles) check_system(m, AutoLoopMode::Handles, k.diffuse, std::string(k.file) + " handles");
    if (k.tunnels) check_system(m, AutoLoopMode::Tunnels, k.diffuse, std::string(k.file) + " tunnels");
  }
  if (found == 0) GTEST_SKIP() << "shared meshes not present";
}
