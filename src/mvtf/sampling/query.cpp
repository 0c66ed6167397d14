// Sample query of §4.2.1: reads the attribute values of the selected voxels directly
// (a slice region is at most a few hundred thousand voxels), and delegates the joint
// histograms of the region to analysis/histogram, which already counts slice regions.
#include "mvtf/sampling/query.hpp"

#include <algorithm>

#include "mvtf/core/error.hpp"
#include "mvtf/guideme/extract.hpp"

namespace mvtf {

std::vector<double> SampleSet::as_doubles() const { return {values.begin(), values.end()}; }

std::vector<double> SampleSet::bin_coordinates(std::size_t k, int bins) const {
  if (k >= dim()) throw ArgumentError("attribute index out of range", {}, "attribute");
  std::vector<double> c(count());
  const Range r = ranges[k];
  const double w = r.width();
  for (std::size_t i = 0; i < count(); ++i) {
    const double t = w > 0 ? (static_cast<double>(row(i)[k]) - r.min) / w * bins - 0.5 : 0.0;
    c[i] = std::clamp(t, -0.5, bins - 0.5);
  }
  return c;
}

void SampleSet::append(const SampleSet& other) {
  if (other.attributes != attributes) throw ArgumentError("sample sets read different attributes", {}, "attributes");
  values.insert(values.end(), other.values.begin(), other.values.end());
  voxels.insert(voxels.end(), other.voxels.begin(), other.voxels.end());
}

namespace {

SampleSet empty_set(const MultiVolume& mv, const std::vector<std::string>& attributes,
                    std::vector<const float*>& data) {
  SampleSet s;
  s.attributes = attributes.empty() ? mv.names() : attributes;
  if (s.attributes.empty()) throw ArgumentError("the dataset has no attributes", {}, "attributes");
  for (const auto& name : s.attributes) {
    const Attribute& a = mv[name];
    s.ranges.push_back(a.range);
    data.push_back(a.volume->data());
  }
  return s;
}

void add_voxel(SampleSet& s, const std::vector<const float*>& data, const Grid& g, const Index3& v) {
  const std::int64_t o = g.offset(v[0], v[1], v[2]);
  for (const float* d : data) s.values.push_back(d[o]);
  s.voxels.push_back(v);
}

}  // namespace

SampleSet query_samples(const MultiVolume& mv, Axis axis, std::int64_t index, const Image<std::uint8_t>& selection,
                        const std::vector<std::string>& attributes) {
  const Grid& g = mv.grid();
  if (index < 0 || index >= slice_count(g, axis))
    throw ArgumentError("slice " + std::to_string(index) + " is out of range", {}, "index");
  const auto shape = slice_shape(g, axis);
  if (selection.width != shape[0] || selection.height != shape[1])
    throw ArgumentError("selection is " + std::to_string(selection.width) + "x" + std::to_string(selection.height) +
                            ", the slice " + std::to_string(shape[0]) + "x" + std::to_string(shape[1]),
                        {}, "selection");
  std::vector<const float*> data;
  SampleSet s = empty_set(mv, attributes, data);
  for (int y = 0; y < selection.height; ++y)
    for (int x = 0; x < selection.width; ++x)
      if (selection(x, y)) add_voxel(s, data, g, guideme::slice_to_voxel(axis, index, x, y));
  if (s.count() == 0) throw ArgumentError("the selection is empty", {}, "selection");
  return s;
}

SampleSet query_samples(const MultiVolume& mv, VolumeView<const std::uint8_t> mask,
                        const std::vector<std::string>& attributes) {
  const Grid& g = mv.grid();
  if (mask.dims() != g.dims) throw ArgumentError("mask does not match the dataset's grid", {}, "mask");
  std::vector<const float*> data;
  SampleSet s = empty_set(mv, attributes, data);
  for (std::int64_t z = 0; z < g.dims[2]; ++z)
    for (std::int64_t y = 0; y < g.dims[1]; ++y)
      for (std::int64_t x = 0; x < g.dims[0]; ++x)
        if (mask(x, y, z)) add_voxel(s, data, g, {x, y, z});
  if (s.count() == 0) throw ArgumentError("the selection is empty", {}, "mask");
  return s;
}

std::vector<Histogram2D> sample_joint_histograms(const MultiVolume& mv, const std::vector<std::string>& order,
                                                 Axis axis, std::int64_t index, const Image<std::uint8_t>& selection,
                                                 int bins) {
  return adjacent_joint_histograms(mv, order, bins, VoxelSelection::slice_region(axis, index, selection));
}

}  // namespace mvtf
