// Dispatch over the synthetic datasets by name (the names the CLI and the server accept).
#include "mvtf/synth/synth.hpp"

#include "mvtf/core/error.hpp"

namespace mvtf::synth {

namespace {
struct Entry {
  const char* name;
  Index3 size;
  Dataset (*make)(const SynthOptions&);
};

// Default sizes: shells as in §3.3.1 (128^3); tumor a 1 mm head MRI field of view
// (BraTS-like 160x216x176), brats the challenges' grid (240x240x155, 1 mm); seismic a small survey cube; hurricane 128x128 columns of
// 48 levels, like a coarsened Isabel.
constexpr Entry kEntries[] = {
    {"shells", {128, 128, 128}, &make_shells},
    {"tumor", {160, 216, 176}, &make_tumor},
    {"brats", {240, 240, 155}, &make_brats},
    {"seismic", {128, 128, 128}, &make_seismic},
    {"hurricane", {128, 128, 48}, &make_hurricane},
};

const Entry& entry(const std::string& name) {
  for (const auto& e : kEntries)
    if (name == e.name) return e;
  std::string have;
  for (const auto& e : kEntries) have += (have.empty() ? "" : ", ") + std::string(e.name);
  throw ArgumentError("unknown synthetic dataset '" + name + "' (have: " + have + ")", {}, "name");
}
}  // namespace

std::vector<std::string> dataset_names() {
  std::vector<std::string> names;
  for (const auto& e : kEntries) names.emplace_back(e.name);
  return names;
}

Index3 default_size(const std::string& name) { return entry(name).size; }

Dataset make_dataset(const std::string& name, const SynthOptions& options) {
  return entry(name).make(options);
}

}  // namespace mvtf::synth
