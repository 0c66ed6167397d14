// Streaming construction of a store (§6.1.1: "we store our multiresolution blocks in a
// block file for each attribute"): level 0 from a VolumeSource in boxes of whole chunk
// rows, each coarser level from the level below it in the store, so at most a few boxes
// are in memory at any time, whatever the survey's size.
//
// Memory: `memory_budget` bounds the process's resident set. The builder measures what the
// process holds when it is constructed, and sizes its boxes (a run of chunks along x, one chunk thick in
// y and z) so that every worker thread's buffers fit in what is left. A budget too small
// for one chunk per thread is an ArgumentError.
//
// Resuming: chunks are written to a temporary name and renamed, so a chunk file that
// exists is complete; temporaries left by a killed build are deleted. A build into a
// store that exists continues it when the store was started from the same input (its
// fingerprint) with the same chunks, codec and levels, and refuses otherwise.
//
// The work is split into parts (box index modulo `parts`) so that MPI ranks can each
// build their share of a level; build_store runs every phase in one process.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mvtf/core/progress.hpp"
#include "mvtf/store/source.hpp"
#include "mvtf/store/store.hpp"

namespace mvtf::store {

struct BuildOptions {
  Index3 chunk{64, 64, 64};
  Codec codec;
  int levels = 0;  // 0: until the coarsest level fits in one chunk
  std::uint64_t memory_budget = std::uint64_t{2} << 30;
  int threads = 0;  // 0: oneTBB's default
  // Per-brick GMMs at level 0 (§6.2.1): components per adjacent attribute pair (0: none),
  // fitted to the brick's joint histogram of gmm_bins² bins over the attributes' ranges.
  int gmm_components = 3;
  int gmm_bins = 32;
  Progress progress;
};

struct BuildReport {
  std::uint64_t chunks_written = 0;  // over all attributes and levels
  std::uint64_t chunks_kept = 0;     // already complete in a resumed store
  std::uint64_t source_bytes = 0;    // level-0 float32 bytes of all attributes
  std::int64_t box_chunks = 0;       // chunks per box at level 0 (what the budget allowed)
  double seconds = 0;
};

class StoreBuilder {
 public:
  StoreBuilder(const VolumeSource& source, std::string out, BuildOptions options);

  // Checks an existing store (resume) or writes the metadata of a new one (complete:
  // false); with write = false (MPI ranks other than 0), only checks/derives the layout.
  void prepare(bool write = true);
  const StoreInfo& info() const { return info_; }

  // Level-0 chunks of the boxes this part owns; returns the finite min/max of each
  // attribute over each range block (StoreInfo::range_block), index attribute * blocks +
  // block (blocks this part does not own, and blocks without finite values, hold
  // {+inf, -inf}, so the parts' tables merge by min/max).
  std::vector<Range> build_level0(int part = 0, int parts = 1);
  // Level `level` (>= 1) from level - 1, for the boxes this part owns.
  void build_level(int level, int part = 0, int parts = 1);
  // GMMs of the level-0 bricks this part owns (brick index modulo parts); the other
  // bricks' entries are zero, so the parts' tables add up to the whole one.
  std::vector<BrickGaussian> fit_gmms(const std::vector<Range>& attribute_ranges, int part = 0, int parts = 1);
  // Records the block ranges (and GMMs) and marks the store complete.
  void finish(const std::vector<Range>& block_ranges, const std::vector<BrickGaussian>& gmms);
  // Per-attribute ranges from a block-range table.
  std::vector<Range> attribute_ranges(const std::vector<Range>& block_ranges) const;

  const BuildReport& report() const { return report_; }

 private:
  const VolumeSource& source_;
  std::string out_;
  BuildOptions options_;
  // What the process held before the build: the budget's share that is not the builder's.
  // Measured once, because freed buffers stay resident in the allocator and are reused.
  std::uint64_t baseline_rss_ = 0;
  StoreInfo info_;
  BuildReport report_;
};

// Every phase in this process. Returns what was done.
BuildReport build_store(const VolumeSource& source, const std::string& out, const BuildOptions& options = {});

// Resident set size of this process now, in bytes (/proc/self/statm).
std::uint64_t current_rss_bytes();

}  // namespace mvtf::store
