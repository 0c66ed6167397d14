// Where `store build` reads from: a volume source hands out boxes of one attribute as
// float32 without loading the whole file, so a store can be built from a survey larger
// than memory. Sources:
//
//   raw + JSON sidecar, NRRD with raw encoding   pread of the box's rows (any dtype, any
//                                                 endianness, interleaved components)
//   NRRD with gzip encoding                       inflated once, in a stream, into a raw
//                                                 scratch file, then as above
//   SEG-Y (post-stack, one inline x crossline grid) segyio reads of each trace's sample range
//   manifest                                      one of the above per attribute
//   a MultiVolume in memory                       (tests, and files of other formats that fit)
//
// Boxes are [lo, hi) in voxels, x fastest in `out`.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "mvtf/core/multivolume.hpp"

namespace mvtf::store {

class VolumeSource {
 public:
  virtual ~VolumeSource() = default;
  virtual const Grid& grid() const = 0;
  virtual const std::vector<std::string>& names() const = 0;
  // Writes (hi-lo) voxels of attribute `attribute` into out, x fastest. Thread-safe.
  virtual void read_box(std::size_t attribute, const Index3& lo, const Index3& hi, float* out) const = 0;
  // A short description of the input, recorded in the store so a resumed build can check
  // it continues the same input (path, size, modification time).
  virtual std::string fingerprint() const = 0;
};

// Opens `path` by extension (.nrrd .nhdr, .raw/.json sidecar, .sgy .segy, a manifest .json
// with "mvtf_dataset"); other formats are read whole through io::open_dataset.
// `scratch_dir` receives the inflated copy of a gzip NRRD.
std::unique_ptr<VolumeSource> open_source(const std::string& path, const std::string& scratch_dir);

// A source over attributes already in memory (not copied: `mv` must outlive it).
std::unique_ptr<VolumeSource> memory_source(const MultiVolume& mv, std::string fingerprint = "memory");

}  // namespace mvtf::store

namespace mvtf::store {

// Attributes derived box by box with a halo, so a store build (serial or split across
// MPI ranks) derives them without holding a volume: each box is read with one voxel
// more on every side (clamped to the grid) and cropped after the stencil, which makes
// every voxel equal to the in-core attribute whatever the box partition.
struct Derivation {
  std::string name;    // of the new attribute
  std::size_t from = 0;  // source attribute
  // "gradient_magnitude": attributes::gradient_magnitude (central differences, one-sided
  // at the volume's faces), in value units per world unit.
  std::string kind = "gradient_magnitude";
};

// `base`'s attributes followed by the derived ones. ArgumentError for an unknown kind or
// attribute.
std::unique_ptr<VolumeSource> derived_source(std::shared_ptr<const VolumeSource> base, std::vector<Derivation> d);
// "ATTR" or "NAME=ATTR" (gradient magnitude of ATTR, named NAME or ATTR_gradient).
Derivation parse_derivation(const std::string& text, const VolumeSource& base);

}  // namespace mvtf::store
