// Many loop configurations on genus 2-4 meshes (shared and procedural): the three-step
// diffusion ends pole-free with zeros of total index 4 - 4g, valid and converged; GTP on the same
// configurations stays valid (how often it ends with poles is the benchmark's business).
#include "support.h"

#include "hqd/generate.h"

#include <iostream>

using namespace hqd;

namespace {

struct Case {
  const char* name;  // shared mesh file, or "procedural-gN"
  int configurations;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name << " x" << c.configurations; }

// Tolerance of these runs: the relative step below which the diffusion stops (diffusion.h).
constexpr double kTol = 1e-5;

std::optional<LoadedMesh> load_case(const std::string& name) {
  if (name.rfind("procedural-g", 0) == 0) {
    const int g = std::stoi(name.substr(12));
    return test::load_tri_mesh(generate_surface({g, 10}));
  }
  const auto path = test::shared_mesh(name);
  if (!path) return std::nullopt;
  return load_mesh(*path);
}

}  // namespace

class Configurations : public ::testing::TestWithParam<Case> {};

TEST_P(Configurations, ThreeStepIsPoleFreeAndGtpStaysValid) {
  const auto loaded = load_case(GetParam().name);
  if (!loaded) GTEST_SKIP() << GetParam().name << " not present (../shared/meshes)";
  const auto& mesh = loaded->mesh;
  const int g = loaded->report.genus;
  const auto configs = test::loop_configurations(mesh, build_connectivity(mesh), g, GetParam().configurations, 2024);
  ASSERT_EQ(static_cast<int>(configs.size()), GetParam().configurations);
  for (const auto& loops : configs) {
    FoliateOptions o;
    o.diffusion.tolerance = kTol;
    const auto r = foliate(mesh, loaded->report, loops, o);
    // Pole-free on the triangulation the diffusion ran on and carried back onto the input.
    const Classification& k = r.intrinsic ? r.working_singularities : r.singularities;
    int zero_index = 0;
    for (const auto& z : k.zeros) zero_index += z.index;
    EXPECT_TRUE(k.poles.empty()) << k.poles.size() << " poles, " << loops.size() << " loops";
    EXPECT_EQ(k.invalid_faces, 0);
    EXPECT_TRUE(r.singularities.poles.empty()) << "carried back: " << r.singularities.poles.size();
    EXPECT_EQ(zero_index, 4 - 4 * g);
    EXPECT_EQ(r.singularities.index_sum, 4 - 4 * g);
    EXPECT_EQ(r.singularities.invalid_faces, 0);
    EXPECT_TRUE(r.diffusion.converged) << "max step " << r.diffusion.max_gradient;
    // Class test (ALGORITHM.md Sec. 3): with one loop, crossing it once still costs its weight.
    // (With several loops the edge-path minimum is only an upper bound of the transverse
    // measure on the harmonic foliation: docs/algorithm-notes.md Sec. 4.)
    if (loops.size() == 1)
      EXPECT_NEAR(odd_path_measure(r.conn, r.diffusion.values, r.loops[0].rungs), loops[0].weight, 1e-6 * loops[0].weight)
          << GetParam().name;

    o.diffusion.method = DiffusionMethod::Gtp;
    const auto b = foliate(mesh, loaded->report, loops, o);
    EXPECT_EQ(b.singularities.invalid_faces, 0);
    EXPECT_EQ(b.singularities.index_sum, 4 - 4 * g);
    std::cout << "  " << GetParam().name << " " << loops.size() << " loops: three-step " << r.singularities.zeros.size()
              << " zeros, E " << r.diffusion.energy << ", " << r.seconds_total << " s; gtp " << b.singularities.poles.size()
              << " poles, E " << b.diffusion.energy << ", " << b.seconds_total << " s\n";
  }
}

INSTANTIATE_TEST_SUITE_P(Genus2To4, Configurations,
                         ::testing::Values(Case{"eight_5k.off", 3}, Case{"genus3_7k.off", 3}, Case{"3holes_4k.off", 3},
                                           Case{"fertility_4k.off", 3}, Case{"deckel_5k.off", 3},
                                           Case{"procedural-g2", 3}, Case{"procedural-g3", 3}, Case{"procedural-g4", 3}),
                         [](const auto& info) {
                           std::string n = info.param.name;
                           for (auto& ch : n)
                             if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });
