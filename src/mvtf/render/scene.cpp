// Default context TFs: piecewise-linear 1D TFs of the TF model (tf1d.hpp), coloured by
// the project's colour maps (colormap.hpp) so context renders match the slice views.
#include "mvtf/render/scene.hpp"

#include "mvtf/core/error.hpp"
#include "mvtf/render/colormap.hpp"

namespace mvtf::render {

namespace {
Color color_of(const Colormap& m, float t) {
  const Rgb c = m.at(t);
  return {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f};
}
}  // namespace

TransferFunction context_tf(const std::string& attribute, Range range, float opacity) {
  if (!(range.max > range.min)) range.max = range.min + 1;
  if (!(opacity >= 0 && opacity <= 1)) throw ArgumentError("context opacity must be in [0, 1]", {}, "opacity");
  OneDimensionalTF k;
  k.group = {1, attribute, Color{}};
  k.tf.attribute = {attribute, range};
  // Signed data is roughly symmetric about 0; a mostly positive range with a tail below 0
  // (noise, CT air at -1000 HU against bone at +3000) is not.
  if (range.min < 0 && range.max > 0 && -range.min >= 0.5f * range.max && range.max >= 0.5f * -range.min) {
    const Colormap m = Colormap::named("seismic");
    k.tf.points = {
        {range.min, color_of(m, 0), opacity}, {0, color_of(m, 0.5f), 0}, {range.max, color_of(m, 1), opacity}};
  } else {
    const Colormap m = Colormap::named("gray");
    const float knee = range.min + 0.15f * range.width();
    k.tf.points = {{knee, color_of(m, 0.15f), 0}, {range.max, color_of(m, 1), opacity}};
  }
  TransferFunction tf;
  tf.name = "context " + attribute;
  tf.kind = k;
  return tf;
}

}  // namespace mvtf::render
