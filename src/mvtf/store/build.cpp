// Streaming store build (see build.hpp): level 0 from the source in boxes of whole chunks,
// coarser levels by the defined 2x2x2 mean (store.hpp) from the level below, read back
// from the store. Chunk files are written through temp + rename (zarr.hpp), which is what
// makes a killed build resumable.
#include "mvtf/store/build.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>

#include "mvtf/core/error.hpp"
#include "mvtf/core/parallel.hpp"

namespace mvtf::store {

namespace fs = std::filesystem;

std::uint64_t current_rss_bytes() {
  std::ifstream f("/proc/self/statm");
  std::uint64_t size = 0, resident = 0;
  f >> size >> resident;
  return resident * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
}

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

std::vector<Range> empty_ranges(std::size_t n) { return std::vector<Range>(n, Range{kInf, -kInf}); }

void extend(Range& r, const float* v, std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i)
    if (std::isfinite(v[i])) {
      r.min = std::min(r.min, v[i]);
      r.max = std::max(r.max, v[i]);
    }
}

// Boxes of one level: rows of `run` chunks along x, one chunk in y and z.
struct BoxGrid {
  Index3 bricks;
  std::int64_t run = 1;
  std::int64_t runs_x() const { return (bricks[0] + run - 1) / run; }
  std::int64_t count() const { return runs_x() * bricks[1] * bricks[2]; }
  // First brick and brick count of box i.
  std::pair<Index3, std::int64_t> box(std::int64_t i) const {
    const std::int64_t rx = i % runs_x(), rest = i / runs_x();
    const Index3 b = {rx * run, rest % bricks[1], rest / bricks[1]};
    return {b, std::min(run, bricks[0] - b[0])};
  }
};

int thread_count(const BuildOptions& o) {
  return o.threads > 0 ? o.threads : std::max(1, tbb::this_task_arena::max_concurrency());
}

// Chunks per box such that `threads` workers, each holding `per_chunk_bytes` per chunk of
// the box plus `fixed_bytes`, fit in the budget left over the process's current size.
std::int64_t chunks_per_box(const BuildOptions& o, std::uint64_t rss, std::uint64_t per_chunk_bytes,
                            std::uint64_t fixed_bytes, std::int64_t max_run) {
  // Headroom for allocator slack, thread stacks and the page cache's bookkeeping.
  const std::uint64_t reserve = std::uint64_t{8} << 20;
  if (o.memory_budget <= rss + reserve)
    throw ArgumentError("memory budget " + std::to_string(o.memory_budget >> 20) + " MiB is below what the process " +
                            "already uses (" + std::to_string(rss >> 20) + " MiB)",
                        {}, "memory_budget");
  const std::uint64_t per_thread = (o.memory_budget - rss - reserve) / static_cast<std::uint64_t>(thread_count(o));
  if (per_thread < per_chunk_bytes + fixed_bytes)
    throw ArgumentError("memory budget " + std::to_string(o.memory_budget >> 20) + " MiB is too small for one " +
                            std::to_string(per_chunk_bytes >> 20) + " MiB chunk per thread",
                        {}, "memory_budget");
  return std::clamp<std::int64_t>(static_cast<std::int64_t>((per_thread - fixed_bytes) / per_chunk_bytes), 1, max_run);
}

template <class Fn>
void run_parallel(const BuildOptions& o, std::int64_t count, const std::string& stage, Fn&& fn) {
  std::unique_ptr<tbb::global_control> limit;
  if (o.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<std::size_t>(o.threads));
  parallel_for_slices(count, o.progress, stage, fn);
}

}  // namespace

StoreBuilder::StoreBuilder(const VolumeSource& source, std::string out, BuildOptions options)
    : source_(source), out_(std::move(out)), options_(std::move(options)), baseline_rss_(current_rss_bytes()) {
  info_.grid = source_.grid();
  info_.attributes = source_.names();
  info_.paths = attribute_paths(info_.attributes);
  info_.ranges = empty_ranges(info_.attributes.size());
  info_.chunk = options_.chunk;
  info_.range_block = range_block_for(info_.chunk);
  for (int d = 0; d < 3; ++d)
    if (info_.chunk[d] < 1 || info_.chunk[d] > 1024)
      throw ArgumentError("chunk sizes must be in [1, 1024]", out_, "chunk");
  info_.codec = options_.codec;
  info_.levels = options_.levels > 0 ? options_.levels : default_level_count(info_.grid.dims, info_.chunk);
  info_.source = source_.fingerprint();
  info_.gmm_components = info_.attributes.size() >= 2 ? options_.gmm_components : 0;
  info_.gmm_bins = info_.gmm_components ? options_.gmm_bins : 0;
  report_.source_bytes = static_cast<std::uint64_t>(info_.grid.voxel_count()) * info_.attributes.size() * 4;
}

void StoreBuilder::prepare(bool write) {
  const fs::path root = out_;
  if (fs::exists(root / ".zattrs")) {
    const StoreInfo old = StoreInfo::from_json(read_json_file(root / ".zattrs"), (root / ".zattrs").string());
    auto same = [&] {
      return old.source == info_.source && old.grid.dims == info_.grid.dims && old.chunk == info_.chunk &&
             old.codec == info_.codec && old.levels == info_.levels && old.attributes == info_.attributes &&
             old.gmm_components == info_.gmm_components && old.gmm_bins == info_.gmm_bins;
    };
    if (!same())
      throw ArgumentError("a store exists there, built from another input or with other options (" + old.source +
                              "); remove it or choose another output",
                          out_, "out");
    if (write) {
      for (std::size_t a = 0; a < info_.attributes.size(); ++a)
        for (int l = 0; l < info_.levels; ++l) remove_stale_temporaries(root / info_.paths[a] / std::to_string(l));
      remove_stale_temporaries(root);
    }
    return;
  }
  if (fs::exists(root) && !fs::is_empty(root))
    throw ArgumentError("exists and is not an mvtf store; remove it or choose another output", out_, "out");
  if (write) write_store_metadata(root, info_);
}

std::vector<Range> StoreBuilder::build_level0(int part, int parts) {
  const auto t0 = std::chrono::steady_clock::now();
  const Index3 c = info_.chunk;
  const std::int64_t cv = info_.brick_voxels();
  const std::uint64_t chunk_bytes = static_cast<std::uint64_t>(cv) * sizeof(float);
  BoxGrid grid{info_.bricks(0)};
  // Per chunk of a box: the source box with its halo (< 1.1 chunk_bytes for 64³ chunks);
  // per thread: one padded chunk and its compressed copy, and the halo of the box's ends.
  const std::uint64_t halo = static_cast<std::uint64_t>((c[1] + 2) * (c[2] + 2)) * (c[0] + 2) * sizeof(float) - chunk_bytes;
  grid.run = chunks_per_box(options_, baseline_rss_, chunk_bytes + halo, 2 * chunk_bytes + 2 * halo + 4096,
                            grid.bricks[0]);
  report_.box_chunks = grid.run;
  const std::size_t na = info_.attributes.size();
  const Store store(out_, true);

  struct Scratch {
    std::vector<float> box, chunk;
    std::uint64_t written = 0, kept = 0;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  // Block c's range covers its footprint [c·rb - 1, (c+1)·rb] (clamped): the voxels the
  // ray caster's macro cell c reads, so bounds() of a macro cell is one table entry. The
  // box is read with a one-voxel halo; every block's core lies in one chunk, so each entry
  // is written by the one task that owns that chunk's box.
  const Index3 rb = info_.range_block, nrb = info_.range_blocks();
  const std::int64_t nblocks = info_.range_block_count();
  std::vector<Range> block_ranges = empty_ranges(na * static_cast<std::size_t>(nblocks));
  const Index3 dims = info_.grid.dims;
  run_parallel(options_, grid.count(), "store level 0", [&](std::int64_t i) {
    if (i % parts != part) return;
    auto [first, n] = grid.box(i);
    Scratch& s = scratch.local();
    s.chunk.resize(static_cast<std::size_t>(cv));
    const Index3 lo = {first[0] * c[0], first[1] * c[1], first[2] * c[2]};
    const Index3 hi = {std::min(dims[0], (first[0] + n) * c[0]), std::min(dims[1], lo[1] + c[1]),
                       std::min(dims[2], lo[2] + c[2])};
    Index3 hlo, hhi, hn;
    for (int d = 0; d < 3; ++d) {
      hlo[d] = std::max<std::int64_t>(0, lo[d] - 1);
      hhi[d] = std::min(dims[d], hi[d] + 1);
      hn[d] = hhi[d] - hlo[d];
    }
    auto at = [&](std::int64_t x, std::int64_t y, std::int64_t z) {  // global voxel in the halo box
      return &s.box[static_cast<std::size_t>((x - hlo[0]) + hn[0] * ((y - hlo[1]) + hn[1] * (z - hlo[2])))];
    };
    for (std::size_t a = 0; a < na; ++a) {
      // Kept chunks (a resumed build) are not rewritten, but their blocks' footprints
      // need the source too, so the box is always read.
      s.box.resize(static_cast<std::size_t>(hn[0] * hn[1] * hn[2]));
      source_.read_box(a, hlo, hhi, s.box.data());
      Range* ranges = &block_ranges[a * static_cast<std::size_t>(nblocks)];
      for (std::int64_t bz = lo[2] / rb[2]; bz * rb[2] < hi[2]; ++bz)
        for (std::int64_t by = lo[1] / rb[1]; by * rb[1] < hi[1]; ++by)
          for (std::int64_t bx = lo[0] / rb[0]; bx * rb[0] < hi[0]; ++bx) {
            Range& r = ranges[brick_index(nrb, {bx, by, bz})];
            const std::int64_t x0 = std::max<std::int64_t>(0, bx * rb[0] - 1), x1 = std::min(dims[0], (bx + 1) * rb[0] + 1);
            for (std::int64_t z = std::max<std::int64_t>(0, bz * rb[2] - 1); z < std::min(dims[2], (bz + 1) * rb[2] + 1); ++z)
              for (std::int64_t y = std::max<std::int64_t>(0, by * rb[1] - 1); y < std::min(dims[1], (by + 1) * rb[1] + 1); ++y)
                extend(r, at(x0, y, z), x1 - x0);
          }
      for (std::int64_t k = 0; k < n; ++k) {
        const Index3 b = {first[0] + k, first[1], first[2]};
        if (store.has_brick(0, a, b)) {
          ++s.kept;
          continue;
        }
        const std::int64_t x0 = b[0] * c[0];
        const Index3 e = {std::min(c[0], dims[0] - x0), hi[1] - lo[1], hi[2] - lo[2]};
        std::fill(s.chunk.begin(), s.chunk.end(), 0.f);
        for (std::int64_t z = 0; z < e[2]; ++z)
          for (std::int64_t y = 0; y < e[1]; ++y) {
            const float* src = at(x0, lo[1] + y, lo[2] + z);
            std::copy(src, src + e[0], &s.chunk[static_cast<std::size_t>(c[0] * (y + c[1] * z))]);
          }
        const auto bytes = encode_floats(info_.codec, s.chunk.data(), s.chunk.size());
        write_file_atomic(store.chunk_file(0, a, b), bytes.data(), bytes.size());
        ++s.written;
      }
    }
  });
  for (const auto& s : scratch) {
    report_.chunks_written += s.written;
    report_.chunks_kept += s.kept;
  }
  report_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return block_ranges;
}

void StoreBuilder::build_level(int level, int part, int parts) {
  if (level < 1 || level >= info_.levels) throw ArgumentError("no level " + std::to_string(level), out_, "level");
  const auto t0 = std::chrono::steady_clock::now();
  const Index3 c = info_.chunk;
  const std::int64_t cv = info_.brick_voxels();
  const std::uint64_t chunk_bytes = static_cast<std::uint64_t>(cv) * sizeof(float);
  BoxGrid grid{info_.bricks(level)};
  // Per output chunk: 8 input chunks' worth of the finer box; per thread: the finer
  // level's brick buffer of read_box, an output chunk and its compressed copy.
  grid.run = chunks_per_box(options_, baseline_rss_, 9 * chunk_bytes, 3 * chunk_bytes + 4096, grid.bricks[0]);
  const Index3 fine = info_.dims(level - 1), dims = info_.dims(level);
  const std::size_t na = info_.attributes.size();
  const Store store(out_, true);
  struct Scratch {
    std::vector<float> in, out, chunk;
    std::uint64_t written = 0, kept = 0;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  run_parallel(options_, grid.count(), "store level " + std::to_string(level), [&](std::int64_t i) {
    if (i % parts != part) return;
    auto [first, n] = grid.box(i);
    Scratch& s = scratch.local();
    const Index3 lo = {first[0] * c[0], first[1] * c[1], first[2] * c[2]};
    const Index3 hi = {std::min(dims[0], (first[0] + n) * c[0]), std::min(dims[1], lo[1] + c[1]),
                       std::min(dims[2], lo[2] + c[2])};
    const Index3 flo = {2 * lo[0], 2 * lo[1], 2 * lo[2]};
    const Index3 fhi = {std::min(fine[0], 2 * hi[0]), std::min(fine[1], 2 * hi[1]), std::min(fine[2], 2 * hi[2])};
    const Index3 fn = {fhi[0] - flo[0], fhi[1] - flo[1], fhi[2] - flo[2]};
    const Index3 bn = {(fn[0] + 1) / 2, (fn[1] + 1) / 2, (fn[2] + 1) / 2};
    s.chunk.resize(static_cast<std::size_t>(cv));
    for (std::size_t a = 0; a < na; ++a) {
      bool all_there = true;
      for (std::int64_t k = 0; k < n && all_there; ++k)
        all_there = store.has_brick(level, a, {first[0] + k, first[1], first[2]});
      if (all_there) {
        s.kept += static_cast<std::uint64_t>(n);
        continue;
      }
      s.in.resize(static_cast<std::size_t>(fn[0] * fn[1] * fn[2]));
      s.out.resize(static_cast<std::size_t>(bn[0] * bn[1] * bn[2]));
      store.read_box(level - 1, a, flo, fhi, s.in.data());
      // The box starts on an even fine index, so its local 2x2x2 blocks are the global ones.
      downsample_mean(s.in.data(), fn, s.out.data());
      for (std::int64_t k = 0; k < n; ++k) {
        const Index3 b = {first[0] + k, first[1], first[2]};
        if (store.has_brick(level, a, b)) {
          ++s.kept;
          continue;
        }
        const std::int64_t x0 = b[0] * c[0] - lo[0];
        const std::int64_t ex = std::min(c[0], bn[0] - x0);
        std::fill(s.chunk.begin(), s.chunk.end(), 0.f);
        for (std::int64_t z = 0; z < bn[2]; ++z)
          for (std::int64_t y = 0; y < bn[1]; ++y) {
            const float* src = &s.out[x0 + bn[0] * (y + bn[1] * z)];
            std::copy(src, src + ex, &s.chunk[c[0] * (y + c[1] * z)]);
          }
        const auto bytes = encode_floats(info_.codec, s.chunk.data(), s.chunk.size());
        write_file_atomic(store.chunk_file(level, a, b), bytes.data(), bytes.size());
        ++s.written;
      }
    }
  });
  for (const auto& s : scratch) {
    report_.chunks_written += s.written;
    report_.chunks_kept += s.kept;
  }
  report_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<Range> StoreBuilder::attribute_ranges(const std::vector<Range>& block_ranges) const {
  const std::size_t na = info_.attributes.size(), nb = static_cast<std::size_t>(info_.range_block_count());
  if (block_ranges.size() != na * nb) throw ArgumentError("block range table of the wrong size", out_);
  std::vector<Range> out = empty_ranges(na);
  for (std::size_t a = 0; a < na; ++a)
    for (std::size_t b = 0; b < nb; ++b) {
      out[a].min = std::min(out[a].min, block_ranges[a * nb + b].min);
      out[a].max = std::max(out[a].max, block_ranges[a * nb + b].max);
    }
  return out;
}

void StoreBuilder::finish(const std::vector<Range>& block_ranges, const std::vector<BrickGaussian>& gmms) {
  info_.ranges = attribute_ranges(block_ranges);
  for (auto& r : info_.ranges)
    if (!(r.min <= r.max)) r = {0, 0};
  write_block_ranges(out_, info_, block_ranges);
  if (info_.gmm_components > 0) write_gmm_array(out_, info_, gmms);
  info_.complete = true;
  write_json_atomic(fs::path(out_) / ".zattrs", {{"mvtf_store", info_.to_json()}});
}

BuildReport build_store(const VolumeSource& source, const std::string& out, const BuildOptions& options) {
  StoreBuilder b(source, out, options);
  b.prepare();
  const std::vector<Range> bricks = b.build_level0();
  for (int l = 1; l < b.info().levels; ++l) b.build_level(l);
  std::vector<BrickGaussian> gmms;
  if (b.info().gmm_components > 0) gmms = b.fit_gmms(b.attribute_ranges(bricks));
  b.finish(bricks, gmms);
  return b.report();
}

}  // namespace mvtf::store
