// Connected-component labelling by runs and union–find (the run-based two-pass scheme of
// He, Chao & Suzuki, "A run-based two-scan labeling algorithm", IEEE TIP 2008, extended
// to 3D). GuideME extracts its 3D feature as one component of the classified volume
// (§5.3.2; the reference used the CONNEXE library).
//
// Pass 1 splits every row (fixed y, z) into runs of foreground voxels; smooth data has few
// runs per row, so everything after this pass costs per run, not per voxel. A run is
// joined to the runs it touches in the already scanned rows next to it:
//
//   plane z-1:  row y-1  row y  row y+1      plane z:  row y-1  [row y]
//   6-conn:        -       o       -                      o
//   18-conn:       o       o±      o                      o±
//   26-conn:       o±      o±      o±                     o±
//
// (o: same x only; o±: x-1, x, x+1.) Runs [b0,b1) and [a0,a1) touch when
// a0 < b1 + ext and b0 < a1 + ext, ext = 1 for o±, else 0. The union always makes the lower
// run index the root, so each component's root is its first run in memory order, and
// labelling roots in run order numbers the components by their first voxel. Volumes of
// more than 2^20 voxels are cut into slabs of whole planes, one per thread, each labelled
// on its own; the planes where slabs meet are joined afterwards, on one thread.
#include "mvtf/imgproc/connected_components.hpp"

#include <algorithm>
#include <bit>
#include <limits>
#include <string>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "mvtf/core/error.hpp"

namespace mvtf::imgproc {

Connectivity parse_connectivity(int value) {
  switch (value) {
    case 4: return Connectivity::c4;
    case 8: return Connectivity::c8;
    case 6: return Connectivity::c6;
    case 18: return Connectivity::c18;
    case 26: return Connectivity::c26;
    default: break;
  }
  throw ArgumentError("connectivity " + std::to_string(value) + " is not 4, 8 (images) or 6, 18, 26 (volumes)",
                      {}, "connectivity");
}

namespace {

struct NeighbourRow {
  int dy, dz, ext;
};

// Previously scanned rows adjacent to row (y, z), and whether the x-diagonal counts.
struct RowSet {
  NeighbourRow rows[4];
  int n;
};

RowSet neighbour_rows(Connectivity c) {
  switch (c) {
    case Connectivity::c4:
    case Connectivity::c6: return {{{-1, 0, 0}, {0, -1, 0}, {}, {}}, 2};
    case Connectivity::c18: return {{{-1, 0, 1}, {0, -1, 1}, {-1, -1, 0}, {1, -1, 0}}, 4};
    case Connectivity::c8:
    case Connectivity::c26: return {{{-1, 0, 1}, {-1, -1, 1}, {0, -1, 1}, {1, -1, 1}}, 4};
  }
  return {{}, 0};
}

inline std::int32_t find_root(std::vector<std::int32_t>& parent, std::int32_t i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    auto& p = parent[static_cast<std::size_t>(i)];
    p = parent[static_cast<std::size_t>(p)];  // path halving
    i = p;
  }
  return i;
}

// Bit k: p[k] != 0, for k < count <= 64 (the bits above are 0).
inline std::uint64_t nonzero_bits(const std::uint8_t* p, std::int64_t count) {
  std::uint64_t bits = 0;
#if defined(__SSE2__)
  if (count == 64) {
    const __m128i zero = _mm_setzero_si128();
    for (int q = 0; q < 4; ++q) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * q));
      const auto zeros = static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, zero)));
      bits |= static_cast<std::uint64_t>(~zeros & 0xFFFFu) << (16 * q);
    }
    return bits;
  }
#endif
  for (std::int64_t k = 0; k < count; ++k) bits |= static_cast<std::uint64_t>(p[k] != 0) << k;
  return bits;
}

// Runs of rows [r0, r1) appended to `out`; row_begin[r] gets the offset within `out`. The
// row is read 64 voxels at a time as a bit mask; each run start or end is a change
// between neighbouring bits, so the work per block is one step per run boundary, not a
// branch per voxel.
void extract_runs(const std::uint8_t* data, std::int64_t nx, std::int64_t r0, std::int64_t r1,
                  std::vector<ComponentRuns::Run>& out, std::int64_t* row_begin) {
  out.clear();
  for (std::int64_t r = r0; r < r1; ++r) {
    row_begin[r] = static_cast<std::int64_t>(out.size());
    const std::uint8_t* p = data + r * nx;
    std::uint64_t inside = 0;  // 1 while a run is open
    std::int64_t start = 0;
    for (std::int64_t base = 0; base < nx; base += 64) {
      const std::int64_t count = std::min<std::int64_t>(64, nx - base);
      const std::uint64_t fg = nonzero_bits(p + base, count);
      // Bits above `count` are 0, so a run open at the row's end changes at bit `count`.
      std::uint64_t change = fg ^ ((fg << 1) | inside);
      while (change) {
        const std::int64_t x = base + std::countr_zero(change);
        change &= change - 1;
        if (!inside) {
          start = x;
          inside = 1;
        } else {
          out.push_back({static_cast<std::int32_t>(start), static_cast<std::int32_t>(x)});
          inside = 0;
        }
      }
    }
    if (inside) out.push_back({static_cast<std::int32_t>(start), static_cast<std::int32_t>(nx)});
  }
}

// Joins the runs of row (y, z) to those of its already scanned neighbour rows; with
// `cross_only`, only to rows of plane z - 1 (the seam between two slabs), else only to
// rows of planes >= z_min. Each run a is visited once with one cursor per neighbour row;
// a is still its own root when its visit starts, so its root is tracked, not searched.
void join_row(const std::vector<ComponentRuns::Run>& runs, const std::vector<std::int64_t>& row_begin,
              std::vector<std::int32_t>& parent, const RowSet& nb, std::int64_t ny, std::int64_t y, std::int64_t z,
              std::int64_t z_min, bool cross_only) {
  const std::int64_t r = y + ny * z;
  const std::int64_t c0 = row_begin[static_cast<std::size_t>(r)], c1 = row_begin[static_cast<std::size_t>(r + 1)];
  if (c0 == c1) return;
  std::int64_t cursor[4], stop[4];
  std::int32_t ext[4];
  int rows = 0;
  for (int k = 0; k < nb.n; ++k) {
    const std::int64_t yy = y + nb.rows[k].dy, zz = z + nb.rows[k].dz;
    if (yy < 0 || yy >= ny || zz < z_min || (cross_only && zz == z)) continue;
    const std::int64_t rn = yy + ny * zz;
    cursor[rows] = row_begin[static_cast<std::size_t>(rn)];
    stop[rows] = row_begin[static_cast<std::size_t>(rn + 1)];
    ext[rows] = nb.rows[k].ext;
    if (cursor[rows] < stop[rows]) ++rows;
  }
  if (rows == 0) return;
  const ComponentRuns::Run* run = runs.data();
  std::int32_t* par = parent.data();
  for (std::int64_t i = c0; i < c1; ++i) {
    const ComponentRuns::Run a = run[i];
    // In a seam pass a may already belong to a set of its own slab.
    std::int32_t root = cross_only ? find_root(parent, static_cast<std::int32_t>(i)) : static_cast<std::int32_t>(i);
    for (int k = 0; k < rows; ++k) {
      std::int64_t j = cursor[k];
      const std::int64_t j1 = stop[k];
      const std::int32_t e = ext[k];
      while (j < j1 && run[j].end + e <= a.begin) ++j;  // ends before a can touch it
      cursor[k] = j;
      for (; j < j1 && run[j].begin < a.end + e; ++j) {
        const std::int32_t rb = find_root(parent, static_cast<std::int32_t>(j));
        if (rb == root) continue;
        if (rb < root) {
          par[root] = rb;
          root = rb;
        } else {
          par[rb] = root;
        }
      }
    }
  }
}

}  // namespace

void ComponentRuns::build(VolumeView<const std::uint8_t> mask, Connectivity connectivity) {
  dims_ = mask.dims();
  const std::int64_t nx = dims_[0], ny = dims_[1], nz = dims_[2];
  if ((connectivity == Connectivity::c4 || connectivity == Connectivity::c8) && nz > 1)
    throw ArgumentError("connectivity " + std::to_string(static_cast<int>(connectivity)) +
                            " is for images; use 6, 18 or 26 on a volume",
                        {}, "connectivity");
  const std::int64_t rows = ny * nz;
  row_begin_.assign(static_cast<std::size_t>(rows + 1), 0);
  // Slabs of whole planes, labelled in parallel; their seams are joined afterwards. Small
  // masks (the slices of TF tuning) stay in one slab.
  const std::int64_t slabs =
      mask.size() < (std::int64_t{1} << 20)
          ? 1
          : std::min<std::int64_t>(nz, std::max(1, tbb::this_task_arena::max_concurrency()));
  std::vector<std::int64_t> z_begin(static_cast<std::size_t>(slabs + 1));
  for (std::int64_t s = 0; s <= slabs; ++s) z_begin[static_cast<std::size_t>(s)] = nz * s / slabs;
  slab_runs_.resize(static_cast<std::size_t>(slabs));
  const std::uint8_t* data = mask.data();
  tbb::parallel_for(std::int64_t{0}, slabs, [&](std::int64_t s) {
    extract_runs(data, nx, ny * z_begin[static_cast<std::size_t>(s)], ny * z_begin[static_cast<std::size_t>(s + 1)],
                 slab_runs_[static_cast<std::size_t>(s)], row_begin_.data());
  });
  std::vector<std::int64_t> base(static_cast<std::size_t>(slabs + 1), 0);
  for (std::int64_t s = 0; s < slabs; ++s)
    base[static_cast<std::size_t>(s + 1)] =
        base[static_cast<std::size_t>(s)] + static_cast<std::int64_t>(slab_runs_[static_cast<std::size_t>(s)].size());
  const std::int64_t total = base[static_cast<std::size_t>(slabs)];
  if (total > std::numeric_limits<std::int32_t>::max()) throw ArgumentError("mask has too many runs to label", {}, "mask");
  runs_.resize(static_cast<std::size_t>(total));
  parent_.resize(static_cast<std::size_t>(total));
  row_begin_[static_cast<std::size_t>(rows)] = total;

  const RowSet nb = neighbour_rows(connectivity);
  tbb::parallel_for(std::int64_t{0}, slabs, [&](std::int64_t s) {
    const auto& local = slab_runs_[static_cast<std::size_t>(s)];
    const std::int64_t off = base[static_cast<std::size_t>(s)];
    std::copy(local.begin(), local.end(), runs_.begin() + off);
    for (std::int64_t i = 0; i < static_cast<std::int64_t>(local.size()); ++i)
      parent_[static_cast<std::size_t>(off + i)] = static_cast<std::int32_t>(off + i);
    const std::int64_t z0 = z_begin[static_cast<std::size_t>(s)], z1 = z_begin[static_cast<std::size_t>(s + 1)];
    for (std::int64_t r = ny * z0; r < ny * z1; ++r) row_begin_[static_cast<std::size_t>(r)] += off;
  });
  tbb::parallel_for(std::int64_t{0}, slabs, [&](std::int64_t s) {
    const std::int64_t z0 = z_begin[static_cast<std::size_t>(s)], z1 = z_begin[static_cast<std::size_t>(s + 1)];
    // Unions inside a slab touch only its own runs, so slabs do not race.
    for (std::int64_t z = z0; z < z1; ++z)
      for (std::int64_t y = 0; y < ny; ++y) join_row(runs_, row_begin_, parent_, nb, ny, y, z, z0, false);
  });
  for (std::int64_t s = 1; s < slabs; ++s) {
    const std::int64_t z = z_begin[static_cast<std::size_t>(s)];
    for (std::int64_t y = 0; y < ny; ++y) join_row(runs_, row_begin_, parent_, nb, ny, y, z, z - 1, true);
  }
  const auto n_runs = static_cast<std::int32_t>(total);

  // Parents always point to lower runs, so one pass in run order resolves every run: a
  // root gets the next label (stored negated, to tell it from a run index), any other run
  // copies the already resolved entry of its parent.
  count_ = 0;
  sizes_.assign(1, 0);
  for (std::int32_t i = 0; i < n_runs; ++i) {
    auto& p = parent_[static_cast<std::size_t>(i)];
    const Run& run = runs_[static_cast<std::size_t>(i)];
    if (p == i) {
      p = -(++count_);
      sizes_.push_back(0);
    } else {
      p = parent_[static_cast<std::size_t>(p)];
    }
    sizes_[static_cast<std::size_t>(-p)] += run.end - run.begin;
  }
  for (auto& p : parent_) p = -p;
}

std::int32_t ComponentRuns::label_at(std::int64_t x, std::int64_t y, std::int64_t z) const {
  if (x < 0 || y < 0 || z < 0 || x >= dims_[0] || y >= dims_[1] || z >= dims_[2]) return 0;
  const std::int64_t r = y + dims_[1] * z;
  const auto first = runs_.begin() + row_begin_[static_cast<std::size_t>(r)];
  const auto last = runs_.begin() + row_begin_[static_cast<std::size_t>(r + 1)];
  // The first run ending after x is the only one that can hold it.
  const auto it = std::upper_bound(first, last, x, [](std::int64_t v, const Run& run) { return v < run.end; });
  if (it == last || it->begin > x) return 0;
  return parent_[static_cast<std::size_t>(it - runs_.begin())];
}

namespace {
// Rows [first, last) (row r = y + ny * z) into out, which starts at row `first`.
template <class T, class Value>
void paint_rows(const Index3& dims, const std::vector<std::int64_t>& row_begin,
                const std::vector<ComponentRuns::Run>& runs, T* out, Value&& value_of, std::int64_t first,
                std::int64_t last) {
  const std::int64_t nx = dims[0];
  for (std::int64_t r = first; r < last; ++r) {
    T* row = out + (r - first) * nx;
    std::int64_t x = 0;
    for (std::int64_t i = row_begin[static_cast<std::size_t>(r)]; i < row_begin[static_cast<std::size_t>(r + 1)];
         ++i) {
      const ComponentRuns::Run& run = runs[static_cast<std::size_t>(i)];
      std::fill(row + x, row + run.begin, T{0});
      std::fill(row + run.begin, row + run.end, value_of(i));
      x = run.end;
    }
    std::fill(row + x, row + nx, T{0});
  }
}
}  // namespace

void ComponentRuns::paint_labels(VolumeView<std::int32_t> out) const {
  if (out.dims() != dims_) throw ArgumentError("label output has different dimensions", {}, "out");
  paint_rows(dims_, row_begin_, runs_, out.data(), [&](std::int64_t i) { return parent_[static_cast<std::size_t>(i)]; },
             0, dims_[1] * dims_[2]);
}

void ComponentRuns::paint_slice_labels(std::int64_t z, std::int32_t* out) const {
  if (z < 0 || z >= dims_[2]) throw ArgumentError("slice " + std::to_string(z) + " is outside the labelled volume", {}, "z");
  paint_rows(dims_, row_begin_, runs_, out, [&](std::int64_t i) { return parent_[static_cast<std::size_t>(i)]; },
             dims_[1] * z, dims_[1] * (z + 1));
}

template <class T>
void ComponentRuns::paint_component(std::int32_t label, VolumeView<T> out, T value) const {
  if (out.dims() != dims_) throw ArgumentError("component output has different dimensions", {}, "out");
  paint_rows(
      dims_, row_begin_, runs_, out.data(),
      [&](std::int64_t i) { return parent_[static_cast<std::size_t>(i)] == label ? value : T{0}; }, 0,
      dims_[1] * dims_[2]);
}

template void ComponentRuns::paint_component(std::int32_t, VolumeView<std::uint8_t>, std::uint8_t) const;
template void ComponentRuns::paint_component(std::int32_t, VolumeView<std::uint16_t>, std::uint16_t) const;

std::int32_t label_components(VolumeView<const std::uint8_t> mask, Connectivity connectivity,
                              VolumeView<std::int32_t> out) {
  ComponentRuns runs;
  runs.build(mask, connectivity);
  runs.paint_labels(out);
  return runs.count();
}

Volume<std::int32_t> label_components(VolumeView<const std::uint8_t> mask, Connectivity connectivity,
                                      std::int32_t* count) {
  Volume<std::int32_t> out(mask.grid());
  const std::int32_t n = label_components(mask, connectivity, out.view());
  if (count) *count = n;
  return out;
}

Image<std::int32_t> label_components(const Image<std::uint8_t>& mask, Connectivity connectivity,
                                     std::int32_t* count) {
  if (connectivity != Connectivity::c4 && connectivity != Connectivity::c8)
    throw ArgumentError("images take connectivity 4 or 8", {}, "connectivity");
  Grid g;
  g.dims = {mask.width, mask.height, 1};
  Image<std::int32_t> out(mask.width, mask.height);
  out.spacing_x = mask.spacing_x;
  out.spacing_y = mask.spacing_y;
  const std::int32_t n = label_components(VolumeView<const std::uint8_t>(mask.pixels.data(), g), connectivity,
                                          VolumeView<std::int32_t>(out.pixels.data(), g));
  if (count) *count = n;
  return out;
}

}  // namespace mvtf::imgproc
