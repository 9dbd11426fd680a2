#include "mesh/self_intersections.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/solids.h"

namespace rolypoly::mesh {
namespace {

// Random small triangles in a cube, some sharing corners with the previous one.
TriangleMesh random_soup(std::size_t count, double size, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> where(0.0, 10.0), offset(-size, size);
  TriangleMesh m;
  for (std::size_t t = 0; t < count; ++t) {
    const auto base = static_cast<std::uint32_t>(m.vertices.size());
    const Vec3 c(where(rng), where(rng), where(rng));
    for (int k = 0; k < 3; ++k)
      m.vertices.push_back(c + Vec3(offset(rng), offset(rng), offset(rng)));
    if (t > 0 && t % 3 == 0)
      m.triangles.push_back({base - 1, base + 1, base + 2});  // shares a vertex
    else
      m.triangles.push_back({base, base + 1, base + 2});
  }
  return m;
}

void expect_same(const SelfIntersections& a, const SelfIntersections& b) {
  EXPECT_EQ(a.pairs, b.pairs);
  EXPECT_EQ(a.first_pairs, b.first_pairs);
}

TEST(SelfIntersections, GridAndSweepFindTheSamePairsInARandomSoup) {
  for (const std::uint32_t seed : {1u, 2u, 3u}) {
    const TriangleMesh m = random_soup(1500, 0.4, seed);
    const SelfIntersections grid = find_self_intersections(m.vertices, m.triangles);
    const SelfIntersections sweep =
        find_self_intersections(m.vertices, m.triangles, CandidateSearch::kSweep);
    EXPECT_GT(sweep.pairs, 100u);
    expect_same(grid, sweep);
  }
}

TEST(SelfIntersections, GridOnSeveralThreadsFindsTheSweepsPairsAndParts) {
  // Large enough for the grid's pair tests to run on every core.
  TriangleMesh m = random_soup(60000, 0.05, 4);
  std::vector<std::uint32_t> part_of(m.triangles.size());
  for (std::size_t t = 0; t < part_of.size(); ++t) part_of[t] = static_cast<std::uint32_t>(t % 5);
  const SelfIntersections grid =
      find_self_intersections(m.vertices, m.triangles, CandidateSearch::kAuto, &part_of);
  const SelfIntersections sweep =
      find_self_intersections(m.vertices, m.triangles, CandidateSearch::kSweep, &part_of);
  EXPECT_GT(sweep.pairs, 100u);
  expect_same(grid, sweep);
  ASSERT_EQ(grid.part_pairs.size(), sweep.part_pairs.size());
  for (std::size_t i = 0; i < grid.part_pairs.size(); ++i) {
    EXPECT_EQ(grid.part_pairs[i].a, sweep.part_pairs[i].a);
    EXPECT_EQ(grid.part_pairs[i].b, sweep.part_pairs[i].b);
    EXPECT_EQ(grid.part_pairs[i].pairs, sweep.part_pairs[i].pairs);
  }
}

TEST(SelfIntersections, UnevenTrianglesGiveTheSameAnswerAsTheSweep) {
  // One triangle across the whole soup: too uneven for a grid, so the search falls back.
  TriangleMesh m = random_soup(2000, 0.2, 7);
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.push_back(Vec3(-1, -1, 5));
  m.vertices.push_back(Vec3(11, -1, 5));
  m.vertices.push_back(Vec3(5, 11, 5.01));
  m.triangles.push_back({base, base + 1, base + 2});
  const SelfIntersections grid = find_self_intersections(m.vertices, m.triangles);
  const SelfIntersections sweep =
      find_self_intersections(m.vertices, m.triangles, CandidateSearch::kSweep);
  expect_same(grid, sweep);
}

TEST(SelfIntersections, ClosedSphereHasNone) {
  const TriangleMesh sphere = test::uv_sphere(5.0, 64, 32);
  EXPECT_EQ(find_self_intersections(sphere.vertices, sphere.triangles).pairs, 0u);
}

TEST(SelfIntersections, VertexPushedThroughTheOppositeSideIsFound) {
  TriangleMesh sphere = test::uv_sphere(5.0, 16, 8);
  sphere.vertices.back() = Vec3(0.3, 0.2, -7.0);  // the north pole, out through the south
  const SelfIntersections grid = find_self_intersections(sphere.vertices, sphere.triangles);
  EXPECT_GT(grid.pairs, 0u);
  expect_same(grid,
              find_self_intersections(sphere.vertices, sphere.triangles, CandidateSearch::kSweep));
}

TEST(SelfIntersections, FanThatWindsTwiceAroundItsVertexIntersects) {
  // A closed fan over a pentagram: every triangle is counter-clockwise from above, but
  // together they turn twice around the apex, so non-consecutive ones cross.
  TriangleMesh fan;
  fan.vertices.push_back(Vec3(0, 0, 1));
  for (int i = 0; i < 5; ++i) {
    const double a = 2 * M_PI * 2 * i / 5;
    fan.vertices.push_back(Vec3(std::cos(a), std::sin(a), 0));
  }
  for (std::uint32_t i = 0; i < 5; ++i) fan.triangles.push_back({0, 1 + i, 1 + (i + 1) % 5});
  EXPECT_GT(find_self_intersections(fan.vertices, fan.triangles).pairs, 0u);
}

TEST(SelfIntersections, KeepsTheSmallestPairsInOrder) {
  const TriangleMesh m = random_soup(3000, 0.4, 11);
  const SelfIntersections s = find_self_intersections(m.vertices, m.triangles);
  ASSERT_EQ(s.first_pairs.size(), SelfIntersections::kKeptPairs);
  EXPECT_TRUE(std::is_sorted(s.first_pairs.begin(), s.first_pairs.end()));
  for (const auto& [a, b] : s.first_pairs) EXPECT_LT(a, b);
}

TEST(SelfIntersections, CollinearityIsExact) {
  EXPECT_TRUE(are_collinear(Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(3, 3, 3)));
  EXPECT_TRUE(are_collinear(Vec3(0.1, 0.2, 0.3), Vec3(0.1, 0.2, 0.3), Vec3(5, 6, 7)));
  EXPECT_FALSE(are_collinear(Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(3, 3, std::nextafter(3.0, 4.0))));
}

}  // namespace
}  // namespace rolypoly::mesh
