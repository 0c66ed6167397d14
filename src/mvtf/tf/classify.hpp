// Classification: any TF over a whole MultiVolume -> a label volume (the TF group of every
// voxel, named and coloured after the TF's groups) and, optionally, an RGBA volume of
// the TF's colours and opacities. Multi-threaded with oneTBB, progress per slab.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "mvtf/core/progress.hpp"
#include "mvtf/tf/compiled_tf.hpp"

namespace mvtf {

struct ClassifyOptions {
  bool rgba = false;  // also produce the RGBA volume
  Progress progress;
};

struct Classification {
  LabelVolume labels;
  std::optional<Volume<Rgba8>> rgba;
};

// Into buffers the caller owns (same grid as mv; rgba may be an empty view: not wanted).
void classify(const CompiledTF& tf, const MultiVolume& mv, VolumeView<Label> labels, VolumeView<Rgba8> rgba = {},
              const Progress& progress = {});

// The bins of attributes under the quantizations (range, bin count) TFs read, kept between
// classifications of the same volumes: an interactive editor classifies the same voxels
// with a new TF per drag step, and quantizing every value again (a division and a 4-byte
// read per value) was most of each step. One byte per voxel for up to 256 bins, two
// otherwise; an entry whose attribute volume was freed is rebuilt, and beyond `max_entries`
// the least recently used entry goes — its bins stay alive while a Bins still holds them
// (one classification can read more attributes than the cache keeps). Not thread-safe: one
// user at a time.
class BinCache {
 public:
  explicit BinCache(std::size_t max_entries = 16) : max_entries_(max_entries) {}
  // The bins of `volume` under (range, bins), quantized now if absent (bin_of's bins).
  // Exactly one of the two pointers is set: u8 for bins <= 256, else u16; `keep` holds
  // their storage, so they stay valid when the entry is evicted.
  struct Bins {
    std::shared_ptr<const void> keep;
    const std::uint8_t* u8 = nullptr;
    const std::uint16_t* u16 = nullptr;
  };
  Bins bins(const std::shared_ptr<Volume<float>>& volume, Range range, int bins);
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    std::weak_ptr<Volume<float>> volume;
    const float* data = nullptr;
    Range range;
    int bins = 0;
    std::shared_ptr<const std::vector<std::uint8_t>> u8;
    std::shared_ptr<const std::vector<std::uint16_t>> u16;
    std::uint64_t used = 0;
  };
  std::size_t max_entries_;
  std::uint64_t clock_ = 0;
  std::vector<Entry> entries_;
};

// classify() with the inputs' bins from `cache` (labels only, the studio's TF features):
// the same labels as classify(tf, mv, labels).
void classify(const CompiledTF& tf, const MultiVolume& mv, VolumeView<Label> labels, BinCache& cache,
              const Progress& progress = {});

Classification classify(const TransferFunction& tf, const MultiVolume& mv, const ClassifyOptions& options = {});

// The RGBA volume as 4 interleaved uint8 components (what NRRD and NIfTI writers take).
AnyVolume rgba_volume_to_any(const Volume<Rgba8>& rgba);

}  // namespace mvtf
