// `mvtf info FILE`: what a dataset or volume file holds.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "mvtf/io/dataset_io.hpp"

namespace mvtf::cli {

namespace {
const char* frame_name(WorldFrame f) {
  switch (f) {
    case WorldFrame::lps: return "LPS";
    case WorldFrame::ras: return "RAS";
    case WorldFrame::unknown: break;
  }
  return "";
}

nlohmann::json describe(const Dataset& d) {
  const Grid& g = d.attributes.grid();
  nlohmann::json j;
  j["name"] = d.name;
  j["dims"] = g.dims;
  j["spacing"] = g.spacing;
  j["origin"] = g.origin;
  j["direction"] = g.direction;  // rows; column c is index axis c's world direction
  if (g.frame != WorldFrame::unknown) j["frame"] = frame_name(g.frame);
  j["context"] = d.attributes.empty() ? "" : d.attributes.at(d.attributes.context_index()).name;
  for (const auto& a : d.attributes.attributes())
    j["attributes"].push_back({{"name", a.name}, {"min", a.range.min}, {"max", a.range.max}, {"nonfinite", a.nonfinite}});
  if (d.labels) {
    std::vector<std::int64_t> counts(65536, 0);
    for (Label l : d.labels->voxels().values()) ++counts[l];
    // The counts already say which ids occur: no second pass over the voxels.
    for (std::size_t i = 1; i < counts.size(); ++i) {
      if (counts[i] == 0) continue;
      const auto id = static_cast<Label>(i);
      const LabelInfo* info = d.labels->info(id);
      j["labels"].push_back({{"id", id}, {"name", info ? info->name : ""}, {"voxels", counts[id]}});
    }
  }
  if (!d.description.empty()) j["description"] = d.description;
  return j;
}

void add_info(CLI::App& app) {
  auto* sub = app.add_subcommand("info", "Print a dataset's grid, attributes and value ranges, and its labels");
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  sub->add_option("FILE", *path, "manifest (.json) or its folder, NRRD, NIfTI, MetaImage, DICOM file or folder, raw sidecar, SEG-Y or netCDF file")->required();
  sub->add_flag("--json", *json, "print JSON instead of a table");
  sub->callback([=] {
    const Dataset d = io::open_dataset(*path);
    const auto j = describe(d);
    if (*json) {
      std::cout << j.dump(2) << "\n";
      return;
    }
    const Grid& g = d.attributes.grid();
    std::printf("dataset     %s\n", d.name.c_str());
    std::printf("dims        %lld x %lld x %lld (%lld voxels)\n", static_cast<long long>(g.dims[0]),
                static_cast<long long>(g.dims[1]), static_cast<long long>(g.dims[2]),
                static_cast<long long>(g.voxel_count()));
    std::printf("spacing     %g %g %g\n", g.spacing[0], g.spacing[1], g.spacing[2]);
    std::printf("origin      %g %g %g\n", g.origin[0], g.origin[1], g.origin[2]);
    if (g.direction != kIdentity3) {
      std::printf("directions ");
      for (int c = 0; c < 3; ++c)
        std::printf(" (%g, %g, %g)", g.direction[0][c], g.direction[1][c], g.direction[2][c]);
      std::printf("\n");
    }
    if (g.frame == WorldFrame::lps) std::printf("frame       LPS (x to the left, y posterior, z superior)\n");
    if (g.frame == WorldFrame::ras) std::printf("frame       RAS (x to the right, y anterior, z superior)\n");
    std::printf("attributes  %zu\n", d.attributes.size());
    for (std::size_t i = 0; i < d.attributes.size(); ++i) {
      const auto& a = d.attributes.at(i);
      std::printf("  %-16s [%g, %g]%s", a.name.c_str(), a.range.min, a.range.max,
                  i == d.attributes.context_index() ? "  (context)" : "");
      if (a.nonfinite > 0)
        std::printf("  %lld NaN/Inf voxel%s, left out of the range", static_cast<long long>(a.nonfinite),
                    a.nonfinite == 1 ? "" : "s");
      std::printf("\n");
    }
    if (j.contains("labels")) {
      std::printf("labels      %zu\n", j["labels"].size());
      for (const auto& l : j["labels"])
        std::printf("  %5d %-16s %lld voxels\n", l["id"].get<int>(), l["name"].get<std::string>().c_str(),
                    l["voxels"].get<long long>());
    }
    if (!d.description.empty()) std::printf("about       %s\n", d.description.c_str());
  });
}

const bool registered = register_command(10, add_info);
}  // namespace

}  // namespace mvtf::cli
