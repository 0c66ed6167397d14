// A bricked multiresolution store (§6.1.1): one Zarr v2 hierarchy per dataset.
//
//   S.zarr/.zgroup  .zattrs           {"mvtf_store": {...}}  attributes, ranges, grid, levels
//   S.zarr/<attr>/.zgroup  .zattrs     OME-Zarr 0.4 "multiscales" for that attribute
//   S.zarr/<attr>/<L>/.zarray  cz.cy.cx   level L of the ×2 pyramid, float32, chunked
//   S.zarr/gmm/.zarray  0.0.0           per-brick GMMs (§6.2.1), when fitted
//   S.zarr/block_ranges/.zarray  0.0.0  finite min/max of each attribute per level-0 block of
//                                       range_block³ voxels (8³, the ray caster's macro cells,
//                                       when 8 divides the chunk; else one block per brick),
//                                       over the block and a one-voxel rim (what a macro
//                                       cell's trilinear samples read)
//
// Levels: level 0 is the source; level L+1 has dims ceil(d_L / 2), and its voxel i is the
// mean of the level-L voxels {2i, 2i+1} × ... along each axis that exist (so an odd edge
// averages the 1 or 2 or 4 voxels left, never a padded value). Means are accumulated in
// double and rounded once to float. A level-L voxel centre sits at the centre of its 2^L
// block: the OME "translation" is (2^L - 1)/2 level-0 voxels.
//
// Bricks are the chunks: chunk (bx, by, bz) of level L covers voxels [b*chunk, (b+1)*chunk).
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mvtf/core/dataset.hpp"
#include "mvtf/core/multivolume.hpp"
#include "mvtf/store/zarr.hpp"

namespace mvtf::store {

// Dims of level `level`: ceil(dims / 2^level) per axis.
Index3 level_dims(const Index3& dims0, int level);
// Levels until every axis fits one chunk (at least 1).
int default_level_count(const Index3& dims0, const Index3& chunk);
// The defined downsampling (see above) of `in` (dims `in_dims`, x fastest) into `out`
// (dims ceil(in_dims/2)).
void downsample_mean(const float* in, const Index3& in_dims, float* out);

// One Gaussian of a brick's adjacent-pair GMM, in the pair's value units.
struct BrickGaussian {
  float weight = 0;
  float mean[2] = {0, 0};
  float sxx = 0, sxy = 0, syy = 0;
};

struct StoreInfo {
  Grid grid;  // level 0
  std::vector<std::string> attributes;
  std::vector<std::string> paths;  // folder of each attribute's group
  std::vector<Range> ranges;       // finite min/max over level 0
  Index3 chunk{64, 64, 64};
  Codec codec;
  int levels = 1;
  std::string source;  // the input's fingerprint
  bool complete = false;
  Index3 range_block{64, 64, 64};  // edge of the blocks the value-range table covers
  int gmm_components = 0;  // 0: no GMMs stored
  int gmm_bins = 0;        // joint-histogram bins the GMMs were fitted to

  Index3 dims(int level) const { return level_dims(grid.dims, level); }
  Index3 bricks(int level) const;
  std::int64_t brick_voxels() const { return chunk[0] * chunk[1] * chunk[2]; }
  std::int64_t brick_count(int level) const;
  Index3 range_blocks() const;  // blocks of the range table per axis
  std::int64_t range_block_count() const;

  nlohmann::json to_json() const;
  static StoreInfo from_json(const nlohmann::json& j, const std::string& file);
};

// Folder name for an attribute: its name with every character outside [A-Za-z0-9_.-]
// replaced by '_', made unique with a numeric suffix.
std::vector<std::string> attribute_paths(const std::vector<std::string>& names);

// Writes the root and attribute group metadata (.zgroup, .zattrs, every .zarray).
void write_store_metadata(const std::filesystem::path& root, const StoreInfo& info);

// Whether `path` is laid out as a store (a folder with the root group's .zattrs) rather
// than a dataset, so that front ends can open either from one argument.
bool is_store(const std::filesystem::path& path);

// "16 bytes", "640 KiB", "1.5 MiB", "4.0 GiB": the sizes budgets and messages speak of.
std::string human_bytes(std::uint64_t bytes);

// A store as an in-core dataset, for the tools that need every voxel at hand (the studio's
// slices, lassos, TF classification): the finest level whose attributes (float32) fit
// `memory_budget`, or `level` when given. Named after the store's folder; the description
// says which level of how many was read. ArgumentError when even the coarsest level does
// not fit, or `level` is out of range.
Dataset open_store_dataset(const std::string& path, std::uint64_t memory_budget, std::optional<int> level = {});

class Store {
 public:
  // Opens a store; FormatError when `path` is not one (or is incomplete and
  // `allow_incomplete` is false).
  explicit Store(const std::string& path, bool allow_incomplete = false);

  const StoreInfo& info() const { return info_; }
  const std::filesystem::path& root() const { return root_; }
  int levels() const { return info_.levels; }
  std::size_t attribute_count() const { return info_.attributes.size(); }
  std::filesystem::path array_dir(int level, std::size_t attribute) const;
  std::filesystem::path chunk_file(int level, std::size_t attribute, const Index3& brick) const;

  // brick_voxels floats of one brick; voxels past the array's edge hold the fill value 0.
  // FormatError when the chunk is missing or does not decode.
  void read_brick(int level, std::size_t attribute, const Index3& brick, float* out) const;
  bool has_brick(int level, std::size_t attribute, const Index3& brick) const;
  // Voxels [lo, hi) of one attribute at one level, x fastest.
  void read_box(int level, std::size_t attribute, const Index3& lo, const Index3& hi, float* out) const;
  Volume<float> read_volume(int level, std::size_t attribute) const;
  // Every attribute of one level as a MultiVolume (level-L spacing), for data that fits.
  MultiVolume read_level(int level) const;

  // Finite min/max of `attribute` over level-0 brick `brick_index` ({+inf, -inf}: none).
  Range brick_range(std::size_t attribute, std::int64_t brick_index) const {
    return brick_ranges_[attribute * static_cast<std::size_t>(info_.brick_count(0)) + static_cast<std::size_t>(brick_index)];
  }
  // A superset of the finite min/max of `attribute` over voxels lo .. hi (inclusive,
  // level 0): the union of the range blocks the box touches.
  Range range_over(std::size_t attribute, const Index3& lo, const Index3& hi) const;
  // The range table of `attribute`: range_block_count() entries (block x fastest), each
  // over its block and a one-voxel rim; empty for an unfinished store.
  std::span<const Range> block_ranges(std::size_t attribute) const;
  // Per-brick GMMs at level 0: gaussians(brick, pair) has gmm_components entries; empty
  // when the store has none.
  bool has_gmm() const { return !gmm_.empty(); }
  const BrickGaussian* gaussians(std::int64_t brick_index, std::size_t pair) const;

 private:
  std::filesystem::path root_;
  StoreInfo info_;
  std::vector<BrickGaussian> gmm_;
  std::vector<Range> block_ranges_, brick_ranges_;
};

// Linear index of a brick: bx + nbx * (by + nby * bz).
inline std::int64_t brick_index(const Index3& nb, const Index3& b) { return b[0] + nb[0] * (b[1] + nb[1] * b[2]); }

// The GMM array: dims {6, pairs*components, bricks} (x fastest), values
// weight, mean x, mean y, sxx, sxy, syy.
// FNV-1a (64 bit) over every file of the store in path order, each as its relative path
// then its bytes (temporaries excluded): equal checksums = byte-identical stores, which is
// how an MPI build is compared with a serial one.
std::uint64_t store_checksum(const std::string& path);

// The block range array: dims {2, blocks, attributes}, values min, max.
void write_block_ranges(const std::filesystem::path& root, const StoreInfo& info, const std::vector<Range>& r);
// 8 when it divides every chunk edge, else the chunk itself.
Index3 range_block_for(const Index3& chunk);

void write_gmm_array(const std::filesystem::path& root, const StoreInfo& info, const std::vector<BrickGaussian>& g);

}  // namespace mvtf::store
