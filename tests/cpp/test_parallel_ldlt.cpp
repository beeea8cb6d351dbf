// The threaded LDLT factorization (native/src/parallel_ldlt.h): on mesh Laplacians in nested-
// dissection (where METIS is there), minimum-degree and natural order, for 1 to 8 threads, L and
// D are Eigen's SimplicialLDLT's byte for byte, also when the same pattern is factorized again
// with other values; a zero pivot (at the first, a middle or the last vertex) gives Eigen's
// NumericalIssue, and the same pattern factorizes again after it.
#include "support.h"

#include "parallel_ldlt.h"

#include "hqd/generate.h"

#include <gtest/gtest.h>

#ifdef HQD_HAVE_METIS
#include <Eigen/MetisSupport>
#endif

#include <cstring>
#include <random>
#include <vector>

using namespace hqd;

namespace {

using SpMat = Eigen::SparseMatrix<double>;

// The cotan Laplacian of a generated surface, weights clamped positive, with a relative diagonal
// shift (as the diffusion's solves have), lower triangle.
SpMat laplacian(int genus, int resolution, double scale_seed = 0.0) {
  GenerateOptions g;
  g.genus = genus;
  g.resolution = resolution;
  const TriMesh mesh = generate_surface(g);
  const Connectivity c = build_connectivity(mesh);
  const std::vector<double> w = cotan_weights(mesh, c);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(0.5, 1.5);
  std::vector<Eigen::Triplet<double>> t;
  std::vector<double> diag(c.n_vertices, 0.0);
  for (int e = 0; e < c.n_edges; ++e) {
    const int i = c.edge_vertices[e][0], j = c.edge_vertices[e][1];
    const double a = std::max(w[e], 1e-3) * (scale_seed > 0.0 ? jitter(rng) : 1.0);
    t.emplace_back(std::max(i, j), std::min(i, j), -a);
    diag[i] += a, diag[j] += a;
  }
  for (int v = 0; v < c.n_vertices; ++v) t.emplace_back(v, v, diag[v] * (1.0 + 1e-9));
  SpMat A(c.n_vertices, c.n_vertices);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

template <class X, class Y>
::testing::AssertionResult same_factor(const X& ref, const Y& got) {
  if (ref.info() != Eigen::Success || got.info() != Eigen::Success)
    return ::testing::AssertionFailure() << "info " << ref.info() << " / " << got.info();
  const auto& L1 = ref.matrixL().nestedExpression();
  const auto& L2 = got.matrixL().nestedExpression();
  if (L1.nonZeros() != L2.nonZeros()) return ::testing::AssertionFailure() << "nonzeros differ";
  if (std::memcmp(L1.outerIndexPtr(), L2.outerIndexPtr(), sizeof(int) * (L1.cols() + 1)) != 0 ||
      std::memcmp(L1.innerIndexPtr(), L2.innerIndexPtr(), sizeof(int) * L1.nonZeros()) != 0)
    return ::testing::AssertionFailure() << "patterns differ";
  for (Eigen::Index p = 0; p < L1.nonZeros(); ++p)
    if (std::memcmp(L1.valuePtr() + p, L2.valuePtr() + p, sizeof(double)) != 0)
      return ::testing::AssertionFailure() << "L entry " << p << ": " << L1.valuePtr()[p] << " / " << L2.valuePtr()[p];
  const Eigen::VectorXd D1 = ref.vectorD(), D2 = got.vectorD();
  for (Eigen::Index k = 0; k < D1.size(); ++k)
    if (std::memcmp(D1.data() + k, D2.data() + k, sizeof(double)) != 0)
      return ::testing::AssertionFailure() << "D " << k << ": " << D1[k] << " / " << D2[k];
  return ::testing::AssertionSuccess();
}

template <class Ordering>
void check_ordering(const SpMat& A, const SpMat& B) {
  Eigen::SimplicialLDLT<SpMat, Eigen::Lower, Ordering> ref;
  ref.analyzePattern(A);
  ref.factorize(A);
  Eigen::SimplicialLDLT<SpMat, Eigen::Lower, Ordering> refB;
  refB.analyzePattern(B);
  refB.factorize(B);
  for (int threads : {1, 2, 3, 4, 8}) {
    detail::ParallelLdlt<Ordering> p;
    p.set_threads(threads);
    p.analyzePattern(A);
    p.factorize(A);
    EXPECT_EQ(p.threads_used(), threads);
    EXPECT_TRUE(same_factor(ref, p)) << threads << " threads";
    p.factorize(B);  // the same pattern, other values
    EXPECT_TRUE(same_factor(refB, p)) << threads << " threads, refactorized";
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(A.rows(), -1.0, 1.0);
    const Eigen::VectorXd x = p.solve(b), y = refB.solve(b);
    EXPECT_EQ(0, std::memcmp(x.data(), y.data(), sizeof(double) * x.size())) << threads << " threads";
  }
}

}  // namespace

#ifdef HQD_HAVE_METIS
using NestedDissection = Eigen::MetisOrdering<int>;
TEST(ParallelLdlt, TheSameFactorAsEigenInNestedDissectionOrder) {
  const SpMat A = laplacian(2, 40), B = laplacian(2, 40, 1.0);  // 10k vertices
  check_ordering<Eigen::MetisOrdering<int>>(A, B);
}
#else
using NestedDissection = Eigen::AMDOrdering<int>;  // the library's ordering without METIS
#endif

TEST(ParallelLdlt, TheSameFactorAsEigenInMinimumDegreeOrder) {
  const SpMat A = laplacian(3, 30), B = laplacian(3, 30, 1.0);
  check_ordering<Eigen::AMDOrdering<int>>(A, B);
}

TEST(ParallelLdlt, TheSameFactorAsEigenFromTheConstructor) {
  // Natural order on a matrix permuted beforehand (how the v solve and the patches use it).
  const SpMat A = laplacian(4, 25);
  Eigen::SimplicialLDLT<SpMat, Eigen::Lower, NestedDissection> nd(A);
  SpMat P;
  P = A.selfadjointView<Eigen::Lower>().twistedBy(nd.permutationP());
  const SpMat lower = P.triangularView<Eigen::Lower>();
  Eigen::SimplicialLDLT<SpMat, Eigen::Lower, Eigen::NaturalOrdering<int>> ref(lower);
  const detail::ParallelLdlt<Eigen::NaturalOrdering<int>> got(lower);  // default threads
  EXPECT_TRUE(same_factor(ref, got));
  detail::ParallelLdlt<Eigen::NaturalOrdering<int>> two;
  two.set_threads(2);
  two.compute(lower);
  EXPECT_EQ(two.threads_used(), 2);
  EXPECT_TRUE(same_factor(ref, two));
}

TEST(ParallelLdlt, AZeroPivotIsANumericalIssue) {
  SpMat A = laplacian(2, 40);
  // Vertex k loses its edges and its diagonal: D(k) = 0, wherever k falls in the order.
  for (int k : {0, static_cast<int>(A.rows()) / 3, static_cast<int>(A.rows()) - 1}) {
    SpMat Z = A;
    for (int j = 0; j < Z.outerSize(); ++j)
      for (SpMat::InnerIterator it(Z, j); it; ++it)
        if (it.row() == k || it.col() == k) it.valueRef() = 0.0;
    Eigen::SimplicialLDLT<SpMat, Eigen::Lower, NestedDissection> ref(Z);
    ASSERT_EQ(ref.info(), Eigen::NumericalIssue) << "vertex " << k;
    for (int threads : {2, 4}) {
      detail::ParallelLdlt<NestedDissection> p;
      p.set_threads(threads);
      p.compute(Z);
      EXPECT_EQ(p.threads_used(), threads);
      EXPECT_EQ(p.info(), Eigen::NumericalIssue) << "vertex " << k << ", " << threads << " threads";
      p.factorize(A);  // and the same pattern factorizes again
      EXPECT_EQ(p.info(), Eigen::Success) << "vertex " << k << ", " << threads << " threads";
    }
  }
}
