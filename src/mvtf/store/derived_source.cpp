// Derived attributes with halos for the streaming/MPI store build: the box is widened by
// the stencil radius (one voxel for central differences), the in-core kernel
// (attributes/gradient.hpp) runs on the widened box with the level-0 spacing, and the
// interior is cropped. At a face of the volume the widened box stops at the face, so the
// kernel's own one-sided border rule applies there exactly as in core.
#include <algorithm>
#include <cstring>

#include "mvtf/attributes/gradient.hpp"
#include "mvtf/core/error.hpp"
#include "mvtf/store/source.hpp"

namespace mvtf::store {

namespace {

class DerivedSource final : public VolumeSource {
 public:
  DerivedSource(std::shared_ptr<const VolumeSource> base, std::vector<Derivation> d)
      : base_(std::move(base)), derived_(std::move(d)), names_(base_->names()) {
    for (const auto& e : derived_) {
      if (e.kind != "gradient_magnitude")
        throw ArgumentError("unknown derivation '" + e.kind + "' (gradient_magnitude)", {}, "derive");
      if (e.from >= base_->names().size()) throw ArgumentError("no source attribute for " + e.name, {}, "derive");
      if (std::find(names_.begin(), names_.end(), e.name) != names_.end())
        throw ArgumentError("attribute '" + e.name + "' exists", {}, "derive");
      names_.push_back(e.name);
    }
  }
  const Grid& grid() const override { return base_->grid(); }
  const std::vector<std::string>& names() const override { return names_; }
  std::string fingerprint() const override {
    std::string f = base_->fingerprint();
    for (const auto& e : derived_) f += "; " + e.name + "=" + e.kind + "(" + std::to_string(e.from) + ")";
    return f;
  }
  void read_box(std::size_t a, const Index3& lo, const Index3& hi, float* out) const override {
    const std::size_t nb = base_->names().size();
    if (a < nb) return base_->read_box(a, lo, hi, out);
    const Derivation& d = derived_.at(a - nb);
    const Index3& dims = grid().dims;
    Index3 wlo, whi;
    for (int k = 0; k < 3; ++k) {
      wlo[k] = std::max<std::int64_t>(0, lo[k] - 1);
      whi[k] = std::min(dims[k], hi[k] + 1);
    }
    Grid g = grid();
    g.dims = {whi[0] - wlo[0], whi[1] - wlo[1], whi[2] - wlo[2]};
    Volume<float> in(g), grad(g);
    base_->read_box(d.from, wlo, whi, in.data());
    attributes::gradient_magnitude(in.view(), grad.view());
    const std::int64_t nx = hi[0] - lo[0], ny = hi[1] - lo[1];
    for (std::int64_t z = lo[2]; z < hi[2]; ++z)
      for (std::int64_t y = lo[1]; y < hi[1]; ++y)
        std::memcpy(out + (y - lo[1]) * nx + (z - lo[2]) * nx * ny, &grad(lo[0] - wlo[0], y - wlo[1], z - wlo[2]),
                    static_cast<std::size_t>(nx) * sizeof(float));
  }

 private:
  std::shared_ptr<const VolumeSource> base_;
  std::vector<Derivation> derived_;
  std::vector<std::string> names_;
};

}  // namespace

std::unique_ptr<VolumeSource> derived_source(std::shared_ptr<const VolumeSource> base, std::vector<Derivation> d) {
  return std::make_unique<DerivedSource>(std::move(base), std::move(d));
}

Derivation parse_derivation(const std::string& text, const VolumeSource& base) {
  Derivation d;
  std::string attr = text;
  if (const auto eq = text.find('='); eq != std::string::npos) {
    d.name = text.substr(0, eq);
    attr = text.substr(eq + 1);
  }
  const auto& names = base.names();
  const auto it = std::find(names.begin(), names.end(), attr);
  if (it == names.end()) throw ArgumentError("no attribute '" + attr + "' to derive from", {}, "--derive");
  d.from = static_cast<std::size_t>(it - names.begin());
  if (d.name.empty()) d.name = attr + "_gradient";
  return d;
}

}  // namespace mvtf::store
