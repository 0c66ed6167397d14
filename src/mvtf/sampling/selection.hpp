// Sample selection on an axis-aligned slice (§4.3.1): a polygon lasso, and the magic wand
// — a seeded diffusion (eq. 4.3, after Perona & Malik's anisotropic diffusion) whose
// conductivity falls where the chosen attribute's gradient is high, so seeds brushed on a
// feature spread over it and stop at its boundary. Selections combine in the three modes
// every tool of §4.3.1 and §4.4 offers: new, add, remove.
//
// Slice images follow core/slice.hpp (pixel (x, y) = column x, row y of the slice).
#pragma once

#include <string_view>
#include <vector>

#include "mvtf/core/multivolume.hpp"
#include "mvtf/core/slice.hpp"
#include "mvtf/imgproc/polygon.hpp"

namespace mvtf {

// new: the result replaces the selection; add: union; remove: the result is taken away.
enum class SelectionMode { replace, add, remove };
// "new" (or "replace"), "add", "remove"; ArgumentError otherwise.
SelectionMode parse_selection_mode(std::string_view name);
std::string_view selection_mode_name(SelectionMode m);

// target = region (new), target ∪ region (add), target \ region (remove); non-zero is
// selected, the result is 0/1. ArgumentError when the sizes differ (an empty target
// under new or add takes the region's size).
void combine_selection(Image<std::uint8_t>& target, const Image<std::uint8_t>& region, SelectionMode mode);

// The pixels of a width × height slice inside the closed polygon (pixel coordinates,
// nonzero winding, imgproc::fill_polygon), plus the pixels its outline passes through.
// ArgumentError for fewer than three vertices.
Image<std::uint8_t> lasso_selection(const std::vector<imgproc::Point2>& polygon, int width, int height);

struct MagicWandParams {
  // g(s) = v exp(-s² / K²) (eq. 4.3), s the attribute's difference to a neighbour over
  // the distance, after mapping the attribute's value range to [0, 255] — the scale on
  // which the reference's K = 30 is stated (§5.2.1 uses the same conductivity).
  double K = 30;
  double v = 1;           // the regular term of g, 1 in the reference
  int iterations = 100;   // T
  int brush_radius = 2;   // seeds: every pixel within this distance of a stroke point
  // The selection is where the diffused seed density exceeds this. Seeds are sources that
  // stay at 1, so the density lies in [0, 1] and falls off with distance from the stroke
  // and across edges.
  double threshold = 0.1;
};

// The diffused seed density S(T) (eq. 4.3, 8 neighbours, h = 1/(n+1) = 1/9, explicit
// steps; no flux across the slice border) of `stroke` (pixel coordinates) on `image`,
// whose values are scaled by 255 / value_range.width() before the gradient is taken.
// ArgumentError for an empty stroke, a stroke entirely off the slice, K <= 0, v <= 0,
// iterations < 0 or brush_radius < 0.
Image<float> magic_wand_density(const Image<float>& image, Range value_range,
                                const std::vector<imgproc::Pixel>& stroke, const MagicWandParams& params = {});
// 1 where magic_wand_density exceeds params.threshold.
Image<std::uint8_t> magic_wand(const Image<float>& image, Range value_range, const std::vector<imgproc::Pixel>& stroke,
                               const MagicWandParams& params = {});

// The brush of a stroke (imgproc/polygon.hpp).
using imgproc::brush_selection;

}  // namespace mvtf
