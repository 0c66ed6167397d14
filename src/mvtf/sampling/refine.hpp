// Feature refinement in the spatial domain (§4.4): the voxels a TF classified are refined
// into named feature groups by
//
//   * seeded 3D region growing restricted to the TF-classified voxels (§4.4.1), seeds given
//     as voxels, as a stroke on a slice (the panel-view brush, §4.4.3), or as screen points
//     of the 3D view (render::pick: the first voxel along the ray whose opacity exceeds a
//     threshold);
//   * the 3D lasso (§4.4.2): the classified voxels inside the back-projection of a screen
//     polygon (render::back_project);
//
// each applied to a group in mode new / add / remove and followed by a morphological
// closing by one voxel (dilate by the 3 × 3 × 3 cube, then erode) that fills small holes
// and bridges tiny gaps. Groups have names, colours and visibility, and export as a label
// volume with its label table (io::write_labels: 3D Slicer / ITK-SNAP).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "mvtf/core/labels.hpp"
#include "mvtf/core/slice.hpp"
#include "mvtf/imgproc/connected_components.hpp"
#include "mvtf/imgproc/polygon.hpp"
#include "mvtf/sampling/selection.hpp"
#include "mvtf/tf/tf_basics.hpp"

namespace mvtf {

namespace render {
class Renderer;
class Camera;
}  // namespace render

// 1 where the classification's label is in `groups` (empty: any non-zero label).
Volume<std::uint8_t> classified_mask(const LabelVolume& classification, const std::vector<Label>& groups = {});

// The connected components (imgproc::ComponentRuns) of `allowed` that contain a seed.
// Seeds on voxels that are not allowed select nothing; a seed off the grid throws
// ArgumentError.
Volume<std::uint8_t> grow_region(VolumeView<const std::uint8_t> allowed, const std::vector<Index3>& seeds,
                                 imgproc::Connectivity connectivity = imgproc::Connectivity::c26);

// Morphological closing of a 0/1 mask by the 3 × 3 × 3 cube, in place: dilation (outside
// the grid counts as empty), then erosion (outside counts as full, so closing only adds
// voxels, also at the border).
void close_one_voxel(Volume<std::uint8_t>& mask);

// §4.4.3: the voxels under a brush stroke on slice `index` along `axis` (pixels within
// `radius` of the stroke), as seeds.
std::vector<Index3> slice_brush_seeds(const Grid& grid, Axis axis, std::int64_t index,
                                      const std::vector<imgproc::Pixel>& stroke, int radius);

// §4.4.1: for each screen point, the first voxel along its ray whose classified opacity in
// `scene` exceeds `opacity_threshold` (render::pick, beyond `clip` when the frame has one);
// points whose ray finds none give no seed.
std::vector<Index3> screen_seeds(const render::Renderer& scene, const render::Camera& camera, int width, int height,
                                 const std::vector<imgproc::Point2>& points, float opacity_threshold,
                                 const std::optional<std::array<double, 4>>& clip = std::nullopt);

// §4.4.2: the voxels of `allowed` inside the back-projection of the closed screen polygon.
Volume<std::uint8_t> screen_lasso_region(VolumeView<const std::uint8_t> allowed,
                                         const std::vector<imgproc::Point2>& polygon, const render::Camera& camera,
                                         int width, int height);

struct FeatureGroup {
  Label id = 1;
  std::string name;
  Color color;
  bool visible = true;
};

// The refined features of one dataset: a label volume and its groups. A voxel belongs to
// at most one group; refining one group never takes voxels from another (remove them
// from that group first).
class Refinement {
 public:
  explicit Refinement(const Grid& grid);
  // Continues from a label volume (e.g. a saved refinement): a group per entry of its
  // label table and per id present in its voxels (ids without an entry get "group <id>"
  // and the default colour).
  explicit Refinement(LabelVolume labels);

  const Grid& grid() const { return labels_.grid(); }
  const Volume<Label>& voxels() const { return labels_.voxels(); }
  const std::vector<FeatureGroup>& groups() const { return groups_; }
  const FeatureGroup* group(Label id) const;

  // A new group with the lowest unused id (default_label_color unless a colour is given).
  Label add_group(const std::string& name, std::optional<Color> color = {});
  // Adds or replaces a group's name, colour and visibility (its voxels stay).
  void set_group(const FeatureGroup& group);
  void set_visible(Label id, bool visible);
  void set_color(Label id, Color color);
  // Deletes the group and clears its voxels.
  void remove_group(Label id);

  // Applies `region` (grid-shaped, non-zero = in) to group `id`:
  //   new:    the group becomes the region (minus voxels of other groups)
  //   add:    the region's unlabelled voxels join the group
  //   remove: the region's voxels of the group become unlabelled
  // then, for new and add when `closing` is set, the group is closed by one voxel (the
  // voxels the closing adds join it where unlabelled). Returns the group's voxel count.
  // ArgumentError for an unknown group or a region of another size.
  std::int64_t apply(Label id, VolumeView<const std::uint8_t> region, SelectionMode mode, bool closing = true);
  std::int64_t voxel_count(Label id) const;

  // The label volume to export (io::write_labels): the visible groups (or all), named and
  // coloured in its label table.
  LabelVolume export_labels(bool visible_only = true) const;

 private:
  FeatureGroup& group_ref(Label id);
  LabelVolume labels_;
  std::vector<FeatureGroup> groups_;
};

}  // namespace mvtf
