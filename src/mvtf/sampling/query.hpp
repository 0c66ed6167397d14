// Sample query (§4.2.1): the multivariate values of the voxels a user selected — on one
// slice (lasso, magic wand) or anywhere (a voxel mask) — and their N-1 adjacent-pair joint
// histograms, the unconditional joint histograms over the selected region that the
// reference computes for the PCP of the samples.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mvtf/analysis/histogram.hpp"
#include "mvtf/core/multivolume.hpp"
#include "mvtf/core/slice.hpp"

namespace mvtf {

struct SampleSet {
  std::vector<std::string> attributes;  // the axis order
  std::vector<Range> ranges;            // each attribute's value range in the dataset
  std::vector<float> values;            // count() × attributes.size(), row-major
  std::vector<Index3> voxels;           // where sample i came from

  std::size_t count() const { return voxels.size(); }
  std::size_t dim() const { return attributes.size(); }
  const float* row(std::size_t i) const { return values.data() + i * attributes.size(); }
  // The values as doubles (count × dim, row-major), what learn/ takes.
  std::vector<double> as_doubles() const;
  // Column k in bin coordinates of a `bins` grid over ranges[k] (bin b's centre at b), the
  // coordinates of learn/kde.hpp; a constant attribute (width 0) maps to bin 0.
  std::vector<double> bin_coordinates(std::size_t k, int bins) const;
  // Appends another sample set over the same attributes; ArgumentError otherwise.
  void append(const SampleSet& other);
};

// The voxels of `selection` (slice-shaped, non-zero = selected) on slice `index` along
// `axis`, with the values of `attributes` (empty: all, in the dataset's order).
// ArgumentError for a wrong slice shape, an index out of range, an unknown attribute, or a
// selection with no pixel.
SampleSet query_samples(const MultiVolume& mv, Axis axis, std::int64_t index, const Image<std::uint8_t>& selection,
                        const std::vector<std::string>& attributes = {});
// The voxels of a mask on the dataset's grid.
SampleSet query_samples(const MultiVolume& mv, VolumeView<const std::uint8_t> mask,
                        const std::vector<std::string>& attributes = {});

// jch(a_1, a_2) ... jch(a_N-1, a_N) over the selected slice region, unconditional
// (§4.2.1), through analysis/histogram.
std::vector<Histogram2D> sample_joint_histograms(const MultiVolume& mv, const std::vector<std::string>& order,
                                                 Axis axis, std::int64_t index, const Image<std::uint8_t>& selection,
                                                 int bins = kDefaultBins);

}  // namespace mvtf
