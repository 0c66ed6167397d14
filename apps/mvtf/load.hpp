// Shared by the subcommands: what a path on the command line can mean.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mvtf/core/dataset.hpp"

namespace mvtf::cli {

// A label volume from a label file (.nrrd, .nii, .nii.gz) or from a dataset's labels.
LabelVolume load_labels(const std::string& path);

// The attributes of `d` as one volume: just `attribute` if given, else every attribute as
// one component (what a multi-component NRRD or a 4D NIfTI holds).
AnyVolume attributes_as_volume(const Dataset& d, const std::optional<std::string>& attribute);

// Ids from "7", "8,9" or label names of `table` ("edema", "enhancing tumour,necrotic core");
// ArgumentError naming `option` when a part is neither.
std::vector<Label> parse_label_ids(const std::string& text, const LabelVolume& table,
                                   const std::string& option = "--label");

// The numbers of a comma list ("1,0.5,0"), each item a number and nothing else;
// ArgumentError naming `option` and saying "expected <expected>" otherwise.
std::vector<double> parse_numbers(const std::string& text, const std::string& option, const std::string& expected);

// "64" -> 64³, "160,216,176" -> as given: a grid size or a chunk shape, positive integers;
// ArgumentError naming `option` otherwise.
Index3 parse_extent(const std::string& text, const std::string& option);

// Bytes from "512M", "4G", "1.5GiB", "65536"; ArgumentError naming `option` otherwise.
std::uint64_t parse_bytes(const std::string& text, const std::string& option);

bool ends_with(const std::string& s, const std::string& suffix);

}  // namespace mvtf::cli
