#include "load.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "mvtf/io/dataset_io.hpp"

namespace mvtf::cli {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

LabelVolume load_labels(const std::string& path) {
  if (ends_with(path, ".json") || std::filesystem::is_directory(path)) {
    Dataset d = io::open_dataset(path);
    if (!d.labels) throw ArgumentError("dataset has no label volume", path, "labels");
    return std::move(*d.labels);
  }
  return io::read_labels(path);
}

AnyVolume attributes_as_volume(const Dataset& d, const std::optional<std::string>& attribute) {
  if (attribute) return to_any(*d.attributes[*attribute].volume);
  std::vector<const Volume<float>*> parts;
  for (const auto& a : d.attributes.attributes()) parts.push_back(a.volume.get());
  if (parts.size() == 1) return to_any(*parts[0]);
  AnyVolume v = interleave(parts);
  v.component_names = d.attributes.names();
  return v;
}

std::vector<Label> parse_label_ids(const std::string& text, const LabelVolume& table, const std::string& option) {
  std::vector<Label> ids;
  std::stringstream in(text);
  std::string part;
  auto lower = [](std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
  };
  while (std::getline(in, part, ',')) {
    const auto b = part.find_first_not_of(' '), e = part.find_last_not_of(' ');
    if (b == std::string::npos) continue;
    part = part.substr(b, e - b + 1);
    bool found = false;
    for (const auto& info : table.infos())
      if (lower(info.name) == lower(part)) {
        ids.push_back(info.id);
        found = true;
      }
    if (found) continue;
    try {
      std::size_t used = 0;
      const int id = std::stoi(part, &used);
      if (used != part.size() || id < 1 || id > 65535) throw std::invalid_argument(part);
      ids.push_back(static_cast<Label>(id));
    } catch (const std::exception&) {
      std::string names;
      for (const auto& info : table.infos()) names += (names.empty() ? "" : ", ") + info.name;
      throw ArgumentError("'" + part + "' is neither a label id nor a label name (" + names + ")", {}, option);
    }
  }
  if (ids.empty()) throw ArgumentError("no label given", {}, option);
  return ids;
}

std::vector<double> parse_numbers(const std::string& text, const std::string& option, const std::string& expected) {
  const auto bad = [&] { return ArgumentError("expected " + expected + ", got '" + text + "'", {}, option); };
  std::vector<double> v;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(part, &used);
    } catch (const std::exception&) {
      throw bad();
    }
    if (used != part.size()) throw bad();
    v.push_back(x);
  }
  if (v.empty() || text.back() == ',') throw bad();
  return v;
}

Index3 parse_extent(const std::string& text, const std::string& option) {
  const std::string expected = "N or X,Y,Z (positive integers)";
  const std::vector<double> v = parse_numbers(text, option, expected);
  for (double x : v)
    if (!(x >= 1 && x == std::floor(x) && x < 1e15))
      throw ArgumentError("expected " + expected + ", got '" + text + "'", {}, option);
  const auto i = [&](std::size_t k) { return static_cast<std::int64_t>(v[k]); };
  if (v.size() == 1) return {i(0), i(0), i(0)};
  if (v.size() == 3) return {i(0), i(1), i(2)};
  throw ArgumentError("expected " + expected + ", got '" + text + "'", {}, option);
}

std::uint64_t parse_bytes(const std::string& s, const std::string& option) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    throw ArgumentError("not a size: '" + s + "' (e.g. 512M, 4G)", {}, option);
  }
  const std::string unit = s.substr(used);
  double f = 1;
  if (unit == "K" || unit == "KiB" || unit == "k") f = 1024.0;
  else if (unit == "M" || unit == "MiB") f = 1024.0 * 1024;
  else if (unit == "G" || unit == "GiB") f = 1024.0 * 1024 * 1024;
  else if (!unit.empty()) throw ArgumentError("unknown unit '" + unit + "' (K, M, G)", {}, option);
  if (!(v > 0)) throw ArgumentError("must be positive", {}, option);
  return static_cast<std::uint64_t>(v * f);
}

}  // namespace mvtf::cli
