#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "mvtf/core/error.hpp"
#include "mvtf/imgproc/connected_components.hpp"

using namespace mvtf;
using namespace mvtf::imgproc;

namespace {

Volume<std::uint8_t> random_mask(Index3 dims, double density, std::uint64_t seed) {
  Grid g;
  g.dims = dims;
  Volume<std::uint8_t> v(g);
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution on(density);
  for (auto& x : v.values()) x = on(rng) ? 1 : 0;
  return v;
}

// Smooth blobs: a box-filtered random field, thresholded (few, large components).
Volume<std::uint8_t> smooth_mask(Index3 dims, std::uint64_t seed) {
  Grid g;
  g.dims = dims;
  Volume<float> noise(g);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  for (auto& x : noise.values()) x = u(rng);
  Volume<std::uint8_t> out(g);
  const int r = 2;
  for (std::int64_t z = 0; z < dims[2]; ++z)
    for (std::int64_t y = 0; y < dims[1]; ++y)
      for (std::int64_t x = 0; x < dims[0]; ++x) {
        double s = 0;
        int n = 0;
        for (int dz = -r; dz <= r; ++dz)
          for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx)
              if (g.contains(x + dx, y + dy, z + dz)) {
                s += noise(x + dx, y + dy, z + dz);
                ++n;
              }
        out(x, y, z) = s / n > 0.52 ? 1 : 0;
      }
  return out;
}

// Obviously-correct reference: breadth-first flood fill from each unlabelled foreground
// voxel in memory order, over the neighbour offsets the connectivity allows.
Volume<std::int32_t> flood_fill_labels(const Volume<std::uint8_t>& m, int connectivity) {
  const Grid& g = m.grid();
  Volume<std::int32_t> lab(g, 0);
  std::vector<Index3> offsets;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nonzero = (dx != 0) + (dy != 0) + (dz != 0);
        if (nonzero == 0) continue;
        if ((connectivity == 6 || connectivity == 4) && nonzero > 1) continue;
        if (connectivity == 18 && nonzero > 2) continue;
        offsets.push_back({dx, dy, dz});
      }
  std::int32_t next = 0;
  for (std::int64_t z = 0; z < g.dims[2]; ++z)
    for (std::int64_t y = 0; y < g.dims[1]; ++y)
      for (std::int64_t x = 0; x < g.dims[0]; ++x) {
        if (!m(x, y, z) || lab(x, y, z)) continue;
        ++next;
        std::deque<Index3> q{{x, y, z}};
        lab(x, y, z) = next;
        while (!q.empty()) {
          const Index3 p = q.front();
          q.pop_front();
          for (const auto& o : offsets) {
            const std::int64_t a = p[0] + o[0], b = p[1] + o[1], c = p[2] + o[2];
            if (!g.contains(a, b, c) || !m(a, b, c) || lab(a, b, c)) continue;
            lab(a, b, c) = next;
            q.push_back({a, b, c});
          }
        }
      }
  return lab;
}

bool have_scipy() { return std::system("/usr/bin/python3 -c 'import scipy.ndimage' 2>/dev/null") == 0; }

// Labels of `m` from scipy.ndimage.label, for connectivities 6, 18 and 26 (in that order).
std::vector<Volume<std::int32_t>> scipy_labels(const Volume<std::uint8_t>& m) {
  const auto dir = std::filesystem::temp_directory_path() / ("mvtf_cc_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string in = (dir / "mask.u8").string(), out = (dir / "labels").string();
  {
    std::ofstream f(in, std::ios::binary);
    f.write(reinterpret_cast<const char*>(m.data()), static_cast<std::streamsize>(m.size()));
  }
  const auto& d = m.dims();
  char cmd[1024];
  std::snprintf(cmd, sizeof cmd,
                "/usr/bin/python3 %s/tests/unit/imgproc/scipy_label.py %s %s %lld %lld %lld 6 18 26", MVTF_SOURCE_DIR,
                in.c_str(), out.c_str(), static_cast<long long>(d[0]), static_cast<long long>(d[1]),
                static_cast<long long>(d[2]));
  EXPECT_EQ(std::system(cmd), 0) << cmd;
  std::vector<Volume<std::int32_t>> result;
  for (int c : {6, 18, 26}) {
    Volume<std::int32_t> lab(m.grid(), 0);
    std::ifstream f(out + "." + std::to_string(c), std::ios::binary);
    f.read(reinterpret_cast<char*>(lab.data()), static_cast<std::streamsize>(lab.size() * 4));
    EXPECT_TRUE(f.good());
    result.push_back(std::move(lab));
  }
  std::filesystem::remove_all(dir);
  return result;
}

}  // namespace

TEST(ConnectedComponents, Image4Versus8_HandMadeLabels) {
  // 1 . . 1
  // . 1 . 1
  // . . . .
  // 1 1 . 1
  Image<std::uint8_t> m(4, 4, 0);
  for (auto [x, y] : std::vector<std::pair<int, int>>{{0, 0}, {3, 0}, {1, 1}, {3, 1}, {0, 3}, {1, 3}, {3, 3}})
    m(x, y) = 1;
  std::int32_t n4 = 0, n8 = 0;
  const auto l4 = label_components(m, Connectivity::c4, &n4);
  const auto l8 = label_components(m, Connectivity::c8, &n8);
  EXPECT_EQ(n4, 5);
  EXPECT_EQ(l4.pixels, (std::vector<std::int32_t>{1, 0, 0, 2, 0, 3, 0, 2, 0, 0, 0, 0, 4, 4, 0, 5}));
  EXPECT_EQ(n8, 4);
  EXPECT_EQ(l8.pixels, (std::vector<std::int32_t>{1, 0, 0, 2, 0, 1, 0, 2, 0, 0, 0, 0, 3, 3, 0, 4}));
}

TEST(ConnectedComponents, Volume6_18_26_DiagonalChains) {
  // Three voxels touching by a face, an edge and a corner respectively.
  Grid g;
  g.dims = {3, 3, 3};
  Volume<std::uint8_t> m(g, 0);
  m(0, 0, 0) = 1;
  m(1, 0, 0) = 1;  // face neighbour of (0,0,0)
  m(2, 1, 0) = 1;  // edge neighbour of (1,0,0)
  m(1, 2, 1) = 1;  // corner neighbour of (2,1,0)
  std::int32_t n6 = 0, n18 = 0, n26 = 0;
  label_components(m.view(), Connectivity::c6, &n6);
  label_components(m.view(), Connectivity::c18, &n18);
  const auto l26 = label_components(m.view(), Connectivity::c26, &n26);
  EXPECT_EQ(n6, 3);
  EXPECT_EQ(n18, 2);
  EXPECT_EQ(n26, 1);
  EXPECT_EQ(l26(1, 2, 1), 1);
}

TEST(ConnectedComponents, RandomVolumes_EqualFloodFillReference) {
  const std::vector<Index3> sizes{{17, 13, 11}, {9, 31, 7}, {33, 5, 9}, {1, 1, 40}, {40, 1, 1}};
  std::uint64_t seed = 7;
  for (const auto& dims : sizes)
    for (double density : {0.2, 0.5, 0.8})
      for (int c : {6, 18, 26}) {
        const auto m = random_mask(dims, density, ++seed);
        std::int32_t n = 0;
        const auto ours = label_components(m.view(), parse_connectivity(c), &n);
        const auto ref = flood_fill_labels(m, c);
        ASSERT_EQ(ours.values(), ref.values()) << dims[0] << "x" << dims[1] << "x" << dims[2] << " density "
                                               << density << " connectivity " << c;
        EXPECT_EQ(n, *std::max_element(ref.values().begin(), ref.values().end()));
      }
}

TEST(ConnectedComponents, LargeVolumesLabelledInSlabs_EqualFloodFillReference) {
  // Over 2^20 voxels the labelling runs in parallel slabs joined at their seams.
  for (int c : {6, 18, 26}) {
    const auto random = random_mask({128, 96, 100}, 0.45, 40 + static_cast<std::uint64_t>(c));
    EXPECT_EQ(label_components(random.view(), parse_connectivity(c)).values(), flood_fill_labels(random, c).values())
        << "random, connectivity " << c;
  }
  const auto smooth = smooth_mask({110, 100, 100}, 77);
  EXPECT_EQ(label_components(smooth.view(), Connectivity::c26).values(), flood_fill_labels(smooth, 26).values());
}

TEST(ConnectedComponents, Images_EqualFloodFillReference) {
  std::uint64_t seed = 100;
  for (double density : {0.3, 0.6})
    for (int c : {4, 8}) {
      const auto m = random_mask({45, 29, 1}, density, ++seed);
      Image<std::uint8_t> img(45, 29);
      img.pixels = m.values();
      const auto ours = label_components(img, parse_connectivity(c));
      const auto ref = flood_fill_labels(m, c == 4 ? 6 : 26);
      EXPECT_EQ(ours.pixels, ref.values()) << "connectivity " << c;
    }
}

TEST(ConnectedComponents, RandomAndSmoothVolumes_EqualScipyNdimageLabel) {
  if (!have_scipy()) GTEST_SKIP() << "python3-scipy not installed (scripts/bootstrap)";
  std::vector<Volume<std::uint8_t>> masks;
  masks.push_back(random_mask({37, 23, 19}, 0.3, 1));
  masks.push_back(random_mask({64, 48, 40}, 0.5, 2));
  masks.push_back(random_mask({29, 41, 33}, 0.7, 3));
  masks.push_back(smooth_mask({50, 44, 36}, 4));
  for (std::size_t i = 0; i < masks.size(); ++i) {
    const auto ref = scipy_labels(masks[i]);
    for (std::size_t k = 0; k < 3; ++k) {
      const int c = k == 0 ? 6 : k == 1 ? 18 : 26;
      std::int32_t n = 0;
      const auto ours = label_components(masks[i].view(), parse_connectivity(c), &n);
      EXPECT_EQ(n, *std::max_element(ref[k].values().begin(), ref[k].values().end()));
      EXPECT_EQ(ours.values(), ref[k].values()) << "mask " << i << " connectivity " << c;
    }
  }
}

TEST(ComponentRuns, LabelAtSizesAndPaint_AgreeWithLabelVolume) {
  const auto m = smooth_mask({30, 26, 20}, 9);
  ComponentRuns runs;
  runs.build(m.view(), Connectivity::c26);
  const auto lab = label_components(m.view(), Connectivity::c26);
  std::vector<std::int64_t> sizes(static_cast<std::size_t>(runs.count()) + 1, 0);
  for (std::int64_t z = 0; z < 20; ++z)
    for (std::int64_t y = 0; y < 26; ++y)
      for (std::int64_t x = 0; x < 30; ++x) {
        ASSERT_EQ(runs.label_at(x, y, z), lab(x, y, z));
        ++sizes[static_cast<std::size_t>(lab(x, y, z))];
      }
  for (std::int32_t l = 1; l <= runs.count(); ++l) EXPECT_EQ(runs.size_of(l), sizes[static_cast<std::size_t>(l)]);
  EXPECT_EQ(runs.label_at(-1, 0, 0), 0);
  Volume<std::uint8_t> one(m.grid(), 7);
  runs.paint_component<std::uint8_t>(2, one.view(), 1);
  for (std::int64_t i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], lab[i] == 2 ? 1 : 0);
  for (std::int64_t z : {0, 7, 19}) {
    std::vector<std::int32_t> slice(30 * 26, -1);
    runs.paint_slice_labels(z, slice.data());
    for (std::int64_t y = 0; y < 26; ++y)
      for (std::int64_t x = 0; x < 30; ++x) ASSERT_EQ(slice[static_cast<std::size_t>(y * 30 + x)], lab(x, y, z));
  }
  std::vector<std::int32_t> slice(30 * 26);
  EXPECT_THROW(runs.paint_slice_labels(20, slice.data()), ArgumentError);
}

TEST(ConnectedComponents, EmptyAndFullVolumes) {
  Grid g;
  g.dims = {19, 3, 2};
  std::int32_t n = -1;
  const auto empty = label_components(Volume<std::uint8_t>(g, 0).view(), Connectivity::c26, &n);
  EXPECT_EQ(n, 0);
  for (auto v : empty.values()) EXPECT_EQ(v, 0);
  const auto full = label_components(Volume<std::uint8_t>(g, 255).view(), Connectivity::c6, &n);
  EXPECT_EQ(n, 1);
  for (auto v : full.values()) EXPECT_EQ(v, 1);
}

TEST(ConnectedComponents, BadConnectivity_Throws) {
  EXPECT_THROW(parse_connectivity(5), ArgumentError);
  Grid g;
  g.dims = {4, 4, 2};
  Volume<std::uint8_t> m(g, 1);
  EXPECT_THROW(label_components(m.view(), Connectivity::c8), ArgumentError);
  Image<std::uint8_t> img(3, 3, 1);
  EXPECT_THROW(label_components(img, Connectivity::c26), ArgumentError);
}
