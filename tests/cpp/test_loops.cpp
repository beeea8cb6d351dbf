// Loop validation (each failure names its loop) and the initial closed foliation.
#include "support.h"

#include "hqd/errors.h"
#include "hqd/generate.h"
#include "hqd/pole_repair.h"

using namespace hqd;

namespace {

using test::error_of;

struct Torus {
  int nu = 16, nv = 8;
  TriMesh mesh = make_torus(16, 8);
  Connectivity c = build_connectivity(mesh);
};

}  // namespace

TEST(Loops, MeridianGivesClosedInitialFoliation) {
  Torus t;
  const auto init = initial_foliation(t.c, 1, {test::torus_meridian(t.nu, t.nv, 3, 2.5)});
  ASSERT_EQ(init.loops.size(), 1u);
  const double tau = 1e-10 * 2.5;
  int strip = 0;
  for (int f = 0; f < t.c.n_faces; ++f) {
    std::vector<double> v;
    for (int e : t.c.face_edges[f]) v.push_back(init.values[e]);
    std::sort(v.begin(), v.end());
    const bool zero = v[2] == 0.0;
    const bool www0 = v[0] == 0.0 && v[1] == 2.5 && v[2] == 2.5;
    EXPECT_TRUE(zero || www0) << "face " << f;
    strip += www0;
    EXPECT_TRUE(face_valid(t.c, init.values, f, tau));
  }
  EXPECT_EQ(strip, static_cast<int>(init.loops[0].strip_faces.size()));
  EXPECT_EQ(strip, 2 * t.nv);  // one ring of the grid
  const auto cls = classify(t.c, init.values, tau);
  EXPECT_EQ(cls.index_sum, 0);
  for (int v = 0; v < t.c.n_vertices; ++v) EXPECT_GT(vertex_index(t.c, init.values, v, tau), 0) << "vertex " << v;
  // Class test on F(0): crossing the loop once costs exactly its weight.
  EXPECT_DOUBLE_EQ(odd_path_measure(t.c, init.values, init.loops[0].rungs), 2.5);
}

TEST(Loops, EachMalformedLoopIsNamed) {
  Torus t;
  auto L = test::torus_meridian(t.nu, t.nv, 0);
  EXPECT_NE(error_of([&] { validate_loops(t.c, 1, {}); }).find("no loops"), std::string::npos);
  EXPECT_NE(error_of([&] { validate_loops(t.c, 1, {L, test::torus_meridian(t.nu, t.nv, 8)}); }).find("exactly 1"),
            std::string::npos);
  auto bad_weight = L;
  bad_weight.weight = -1.0;
  EXPECT_EQ(error_of([&] { validate_loops(t.c, 1, {bad_weight}); }), "loop 0: weight must be positive (got -1)");
  bad_weight.weight = -1e-9;  // printed as a number, not "-0.000000"
  EXPECT_EQ(error_of([&] { validate_loops(t.c, 1, {bad_weight}); }), "loop 0: weight must be positive (got -1e-09)");
  auto gap = L;
  gap.vertices.erase(gap.vertices.begin() + 2);
  EXPECT_NE(error_of([&] { validate_loops(t.c, 1, {gap}); }).find("not joined by a mesh edge"), std::string::npos);
  auto twice = L;
  twice.vertices.push_back(L.vertices[1]);
  EXPECT_NE(error_of([&] { validate_loops(t.c, 1, {twice}); }).find("not simple"), std::string::npos);
  auto range = L;
  range.vertices[0] = 100000;
  EXPECT_NE(error_of([&] { validate_loops(t.c, 1, {range}); }).find("out of range"), std::string::npos);
  Loop short_loop{{0, 1}, 1.0};
  EXPECT_NE(error_of([&] { validate_loops(t.c, 1, {short_loop}); }).find("at least 3"), std::string::npos);
  // The link of a vertex bounds a disk.
  Loop link;
  const int v = 5 * t.nv + 3;
  for (int k = t.c.star_begin[v]; k < t.c.star_begin[v + 1]; ++k) link.vertices.push_back(t.c.star_nbr[k]);
  EXPECT_NE(error_of([&] { validate_loops(t.c, 1, {link}); }).find("contractible"), std::string::npos);
}

TEST(Loops, ReversedLoopUsesTheMirrorStrip) {
  Torus t;
  auto L = test::torus_meridian(t.nu, t.nv, 4);
  auto R = L;
  std::reverse(R.vertices.begin(), R.vertices.end());
  const auto a = initial_foliation(t.c, 1, {L}), b = initial_foliation(t.c, 1, {R});
  std::vector<int> fa = a.loops[0].strip_faces, fb = b.loops[0].strip_faces;
  std::sort(fa.begin(), fa.end());
  std::sort(fb.begin(), fb.end());
  std::vector<int> common;
  std::set_intersection(fa.begin(), fa.end(), fb.begin(), fb.end(), std::back_inserter(common));
  EXPECT_TRUE(common.empty());  // the two sides of the loop
  EXPECT_EQ(fa.size(), fb.size());
}

TEST(Loops, GenusTwoSetsCrossingHomotopicAndTooMany) {
  const auto mesh = generate_surface({2, 12});
  const auto c = build_connectivity(mesh);
  const auto cand = candidate_loops(mesh, c);
  ASSERT_GE(cand.size(), 8u);
  // Every candidate is admissible on its own.
  for (const auto& v : cand) EXPECT_EQ(error_of([&] { validate_loops(c, 2, {{v, 1.0}}); }), "");
  int homotopic = 0, crossing = 0, admissible_pairs = 0;
  for (size_t i = 0; i < cand.size(); ++i)
    for (size_t j = i + 1; j < cand.size(); ++j) {
      const std::string e = error_of([&] { validate_loops(c, 2, {{cand[i], 1.0}, {cand[j], 1.0}}); });
      homotopic += e.find("homotopic") != std::string::npos;
      crossing += e.find("not disjoint") != std::string::npos;
      admissible_pairs += e.empty();
    }
  EXPECT_GT(homotopic, 0);  // the shortest loops around one handle, from different roots
  EXPECT_GT(crossing, 0);   // all loops from one root meet there
  EXPECT_GT(admissible_pairs, 0);
  std::vector<Loop> four;
  for (int i = 0; i < 4; ++i) four.push_back({cand[i], 1.0});
  EXPECT_NE(error_of([&] { validate_loops(c, 2, four); }).find("too many loops"), std::string::npos);
  // Weights more than a factor 1/kMinLoopWeightRatio apart: the lighter loop is named.
  for (size_t i = 0; i < cand.size(); ++i)
    for (size_t j = i + 1; j < cand.size(); ++j) {
      if (!error_of([&] { validate_loops(c, 2, {{cand[i], 1.0}, {cand[j], 1.0}}); }).empty()) continue;
      EXPECT_EQ(error_of([&] { validate_loops(c, 2, {{cand[i], 3.0}, {cand[j], 3.1e-6}}); }), "");
      EXPECT_EQ(error_of([&] { validate_loops(c, 2, {{cand[i], 3.0}, {cand[j], 2.9e-6}}); }),
                "loop 1: weight 2.9e-06 is below 1e-06 of the largest weight (3); keep the weights within a factor of 1000000");
      return;
    }
  FAIL() << "no admissible pair";
}

TEST(Loops, LoopsFileParsing) {
  const auto loops = parse_loops_json(R"({"loops": [{"vertices": [1, 2, 3], "weight": 2.0}, {"vertices": [4, 5, 6]}]})");
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_EQ(loops[0].weight, 2.0);
  EXPECT_EQ(loops[1].weight, 1.0);
  EXPECT_THROW(parse_loops_json("{\"loops\": [1, 2"), InvalidInput);
  EXPECT_THROW(parse_loops_json("{\"curves\": []}"), InvalidInput);
  EXPECT_THROW(parse_loops_json(R"({"loops": [{"vertices": [1, -2, 3]}]})"), InvalidInput);
  EXPECT_THROW(parse_loops_json(R"({"loops": [{"vertices": [1, 2, 3], "weight": "a"}]})"), InvalidInput);
}

TEST(Loops, StripFallsBackToTheOtherSide) {
  // A meridian with a detour (0,1) -> (1,2) -> (0,2): the chord (0,1)-(0,2) closes a triangle
  // on one side, whose strip would be (w, 0, 0); the other side is a simple strip.
  Torus t;
  auto id = [&](int i, int j) { return i * t.nv + j; };
  Loop L{{id(0, 0), id(0, 1), id(1, 2), id(0, 2)}, 1.0};
  for (int j = 3; j < t.nv; ++j) L.vertices.push_back(id(0, j));
  auto R = L;
  std::reverse(R.vertices.begin(), R.vertices.end());
  const auto a = initial_foliation(t.c, 1, {L}), b = initial_foliation(t.c, 1, {R});
  EXPECT_NE(a.loops[0].side, b.loops[0].side);  // one of them had to fall back
  auto fa = a.loops[0].strip_faces, fb = b.loops[0].strip_faces;
  std::sort(fa.begin(), fa.end());
  std::sort(fb.begin(), fb.end());
  EXPECT_EQ(fa, fb);  // both use the one simple side
  EXPECT_EQ(classify(t.c, a.values, 1e-12).invalid_faces, 0);
}

// Disjoint loops whose strips share triangles (no side of the second loop keeps clear of the
// first's strip): F(0) is the sum of the two strips' values, every face still closed, each loop's
// class-test measure its own weight, and the diffusion from it pole-free with zeros of index
// 4 - 4g and no measure below its weight.  With overlapping_strips off (the automatic searches'
// setting) such a pair is refused: that is how test::overlapping_strip_pair finds it.
TEST(Loops, StripsThatShareTrianglesAddUp) {
  const int g = 2;
  const TriMesh mesh = generate_surface({g, 10});
  const Connectivity c = build_connectivity(mesh);
  const std::vector<Loop> loops = test::overlapping_strip_pair(mesh, c, g);
  ASSERT_FALSE(loops.empty()) << "no candidate pair needs overlapping strips: the test needs a new case";

  const InitialFoliation init = initial_foliation(c, g, loops);
  ASSERT_EQ(init.loops.size(), 2u);
  std::vector<int> strips(c.n_faces, 0);
  for (const auto& P : init.loops)
    for (int f : P.strip_faces) ++strips[f];
  EXPECT_GT(std::count(strips.begin(), strips.end(), 2), 0);
  std::vector<double> sum(c.n_edges, 0.0);
  for (const auto& P : init.loops)
    for (int e : P.rungs) sum[e] += P.weight;
  EXPECT_EQ(init.values, sum);
  for (int f = 0; f < c.n_faces; ++f) {
    double x[3];
    for (int k = 0; k < 3; ++k) x[k] = init.values[c.face_edges[f][k]];
    std::sort(x, x + 3);
    EXPECT_NEAR(x[2], x[0] + x[1], 1e-12) << "face " << f << " is not closed";
  }
  for (const auto& P : init.loops) EXPECT_NEAR(odd_path_measure(c, init.values, P.rungs), P.weight, 1e-12);
  // F(0) alone cannot tell the two loops' rungs apart: the class test needs them given.
  EXPECT_EQ(class_floors(c, init.values, 1e-12).odd_edges.size(), 1u);

  const LoadedMesh m = test::load_tri_mesh(mesh);
  FoliateOptions fo;
  fo.diffusion.tolerance = 1e-7;
  const auto r = foliate(m.mesh, m.report, loops, fo);
  EXPECT_TRUE(r.diffusion.converged);
  EXPECT_TRUE(r.singularities.poles.empty()) << r.singularities.poles.size() << " poles";
  int zero_index = 0;
  for (const auto& z : r.singularities.zeros) zero_index += z.index;
  EXPECT_EQ(zero_index, 4 - 4 * g);
  // Each measure may rise above its weight (an edge path cannot follow the curve that realizes
  // it) but not fall below it.
  for (const auto& P : r.loops)
    EXPECT_GE(odd_path_measure(r.conn, r.diffusion.values, P.rungs), P.weight * (1 - 1e-7)) << "the class changed";
}
