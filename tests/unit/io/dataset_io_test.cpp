#include "mvtf/io/dataset_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "io_test_util.hpp"
#include "mvtf/io/nrrd.hpp"
#include "mvtf/io/read_guard.hpp"

namespace mvtf::io {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;
using testing::write_text;
using json = nlohmann::json;

const std::string kF3 = std::string(MVTF_SHARED_DIR) + "/data/f3.sgy";

Grid small_grid() {
  Grid g;
  g.dims = {4, 3, 2};
  g.spacing = {0.5, 0.75, 2};
  g.origin = {10, -5, 1};
  return g;
}

Volume<float> ramp(const Grid& g, float scale) {
  Volume<float> v(g);
  for (std::int64_t i = 0; i < v.size(); ++i) v[i] = scale * static_cast<float>(i) - 3.0f;
  return v;
}

Dataset sample_dataset() {
  Dataset d;
  d.name = "sample";
  d.description = "two ramps and a label";
  d.attributes.add("density", ramp(small_grid(), 1.0f));
  d.attributes.add("T2 weighted", ramp(small_grid(), -0.5f));  // a name that is not a file name
  d.attributes.set_context("T2 weighted");
  LabelVolume labels(small_grid());
  for (std::int64_t i = 0; i < labels.voxels().size(); ++i) labels.voxels()[i] = static_cast<Label>(i % 3);
  labels.set_info({1, "core", {255, 0, 0}});
  labels.set_info({2, "edema", {0, 200, 50}});
  d.labels = std::move(labels);
  return d;
}

// Writes NAME.nrrd in dir with the given components of `g`.
std::string write_volume(const TempDir& dir, const std::string& name, const Grid& g, int components) {
  std::vector<Volume<float>> parts;
  for (int c = 0; c < components; ++c) parts.push_back(ramp(g, static_cast<float>(c + 1)));
  std::vector<const Volume<float>*> ptrs;
  for (const auto& p : parts) ptrs.push_back(&p);
  const std::string path = dir.file(name + ".nrrd");
  write_nrrd(path, components == 1 ? to_any(parts[0]) : interleave(ptrs));
  return path;
}

template <class E, class Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("WRONG EXCEPTION TYPE: ") + e.what();
  }
  return "NO EXCEPTION";
}

TEST(DatasetIo, SaveThenOpen_SameAttributesContextLabelsAndDescription) {
  const TempDir dir;
  const Dataset in = sample_dataset();
  save_dataset(in, dir.file("out"));
  const json manifest = json::parse(testing::read_bytes(dir.file("out/manifest.json")));
  EXPECT_EQ(manifest["mvtf_dataset"], 1);
  EXPECT_EQ(manifest["attributes"][1]["file"], "T2_weighted.nrrd");
  EXPECT_EQ(manifest["context"], "T2 weighted");
  EXPECT_EQ(manifest["labels"]["names"]["2"]["name"], "edema");

  const Dataset out = open_dataset(dir.file("out"));
  EXPECT_EQ(out.name, "sample");
  EXPECT_EQ(out.description, "two ramps and a label");
  EXPECT_EQ(out.attributes.names(), (std::vector<std::string>{"density", "T2 weighted"}));
  EXPECT_EQ(out.attributes.context_index(), 1u);
  EXPECT_TRUE(out.attributes.grid().same_as(small_grid()));
  for (std::size_t a = 0; a < 2; ++a) {
    EXPECT_EQ(out.attributes.at(a).volume->values(), in.attributes.at(a).volume->values());
    EXPECT_EQ(out.attributes.at(a).range.min, in.attributes.at(a).range.min);
    EXPECT_EQ(out.attributes.at(a).range.max, in.attributes.at(a).range.max);
  }
  ASSERT_TRUE(out.labels.has_value());
  EXPECT_EQ(out.labels->voxels().values(), in.labels->voxels().values());
  ASSERT_NE(out.labels->info(2), nullptr);
  EXPECT_EQ(out.labels->info(2)->name, "edema");
  EXPECT_EQ(out.labels->info(2)->color, (std::array<std::uint8_t, 3>{0, 200, 50}));
  // Opening the manifest file itself gives the same dataset.
  EXPECT_EQ(open_dataset(dir.file("out/manifest.json")).attributes.names(), out.attributes.names());
  // No display hint, no "display" key; one, and it comes back.
  EXPECT_FALSE(manifest.contains("display"));
  EXPECT_EQ(out.display, DisplayHint{});
  Dataset survey = sample_dataset();
  survey.display = {true, true};
  save_dataset(survey, dir.file("survey"));
  EXPECT_EQ(json::parse(testing::read_bytes(dir.file("survey/manifest.json")))["display"],
            json({{"geometry", "index"}, {"z_down", true}}));
  EXPECT_EQ(open_dataset(dir.file("survey")).display, (DisplayHint{true, true}));
}

TEST(DatasetIo, ManifestWithComponentsAndLabelNames_PicksComponentsAndOverridesNames) {
  const TempDir dir;
  write_volume(dir, "multi", small_grid(), 3);
  LabelVolume labels(small_grid());
  labels.voxels()[5] = 7;
  write_labels(dir.file("truth.nrrd"), labels);
  write_text(dir.file("m.json"), R"({"mvtf_dataset": 1, "name": "multi",
    "attributes": [{"name": "third", "file": "multi.nrrd", "component": 2},
                   {"name": "first", "file": "multi.nrrd", "component": 0}],
    "context": "first",
    "labels": {"file": "truth.nrrd", "names": {"7": {"name": "tumor", "color": [1, 2, 3]}}}})");
  const Dataset d = open_dataset(dir.file("m.json"));
  EXPECT_EQ(d.attributes.names(), (std::vector<std::string>{"third", "first"}));
  EXPECT_EQ(d.attributes.context_index(), 1u);
  EXPECT_EQ((*d.attributes["third"].volume)[5], 3.0f * 5 - 3.0f);
  EXPECT_EQ((*d.attributes["first"].volume)[5], 1.0f * 5 - 3.0f);
  ASSERT_TRUE(d.labels);
  EXPECT_EQ(d.labels->voxels()[5], 7);
  ASSERT_NE(d.labels->info(7), nullptr);
  EXPECT_EQ(d.labels->info(7)->name, "tumor");
  EXPECT_EQ(d.labels->info(7)->color, (std::array<std::uint8_t, 3>{1, 2, 3}));
}

// A SEG-Y trace holds amplitudes: the attribute is named so, not after the file.
TEST(DatasetIo, SegyManifest_FileOnlyAttributeIsAmplitude) {
  const TempDir dir;
  write_text(dir.file("manifest.json"), R"({"mvtf_dataset": 1, "attributes": [{"file": ")" + kF3 + R"("}]})");
  const Dataset d = open_dataset(dir.path().string());
  EXPECT_EQ(d.attributes.names(), (std::vector<std::string>{"amplitude"}));
  EXPECT_EQ(open_dataset(kF3).attributes.names(), (std::vector<std::string>{"amplitude"}));  // the file alone
  EXPECT_EQ(d.attributes.grid().dims, (Index3{23, 18, 75}));
  EXPECT_EQ(d.attributes.at(0).range.min, -10239.0f);
  EXPECT_EQ(d.attributes.at(0).range.max, 10827.0f);
  EXPECT_THAT(d.description, HasSubstr("x = inlines 111..133, y = crosslines 875..892, z = time 4 ms + 4 ms steps"));
  // Metres across, milliseconds down: seen in samples, time down, numbered as the survey is
  // (inlines 111.., crosslines 875.., 4 ms + 4 ms steps), unless the manifest says.
  const std::array<AxisLabel, 3> f3_axes{AxisLabel{"inline", 111, 1, ""}, AxisLabel{"crossline", 875, 1, ""},
                                         AxisLabel{"time", 4, 4, "ms"}};
  EXPECT_EQ(d.display, (DisplayHint{true, true, f3_axes}));
  EXPECT_EQ(open_dataset(kF3).display, (DisplayHint{true, true, f3_axes}));
  write_text(dir.file("manifest.json"), R"({"mvtf_dataset": 1, "attributes": [{"file": ")" + kF3 +
                                            R"("}], "display": {"geometry": "physical"}})");
  EXPECT_EQ(open_dataset(dir.path().string()).display, (DisplayHint{false, true, f3_axes}));
}

// The axes' numbering travels in the manifest and comes back; a bad one is refused by name.
TEST(DatasetIo, DisplayAxes_RoundTripAndBadOnesRefused) {
  const TempDir dir;
  Dataset survey = sample_dataset();
  survey.display = {true, true, {AxisLabel{"inline", 100, 2, ""}, AxisLabel{"crossline", 300, 1, ""}, AxisLabel{"depth", 0, 12.5, "m"}}};
  save_dataset(survey, dir.file("survey"));
  EXPECT_EQ(open_dataset(dir.file("survey")).display, survey.display);
  const std::string m = dir.file("survey/manifest.json");
  json j = json::parse(testing::read_bytes(m));
  j["display"]["axes"] = json::array({1, 2});
  write_text(m, j.dump());
  EXPECT_THAT([&] { open_dataset(m); }, ThrowsMessage<FormatError>(HasSubstr("display.axes")));
  j["display"]["axes"] = json::array({json::object(), json::object(), {{"name", "time"}, {"step", "4"}}});
  write_text(m, j.dump());
  EXPECT_THAT([&] { open_dataset(m); }, ThrowsMessage<FormatError>(HasSubstr("display.axes[2].step")));
  j["display"]["axes"] = json::array({json::object(), json::object(), {{"nam", "time"}}});
  write_text(m, j.dump());
  EXPECT_THAT([&] { open_dataset(m); }, ThrowsMessage<FormatError>(HasSubstr("nam")));
}

// With `geographic`, the CF coordinates of an ocean grid: lon 10, 12, ..., lat -1, 0, 1 in
// degrees, depth in m.
void write_small_netcdf(const std::string& path, bool geographic = false) {
  int nc, dz, dy, dx, vz, vt, vs, vlat = 0, vlon = 0;
  ASSERT_EQ(nc_create(path.c_str(), NC_CLOBBER, &nc), NC_NOERR);
  nc_def_dim(nc, "depth", 2, &dz);
  nc_def_dim(nc, "lat", 3, &dy);
  nc_def_dim(nc, "lon", 4, &dx);
  nc_def_var(nc, "depth", NC_DOUBLE, 1, &dz, &vz);
  if (geographic) {
    nc_def_var(nc, "lat", NC_DOUBLE, 1, &dy, &vlat);
    nc_def_var(nc, "lon", NC_DOUBLE, 1, &dx, &vlon);
    nc_put_att_text(nc, vlat, "units", 13, "degrees_north");
    nc_put_att_text(nc, vlon, "units", 12, "degrees_east");
    nc_put_att_text(nc, vz, "units", 1, "m");
  }
  const int dims[] = {dz, dy, dx};
  nc_def_var(nc, "TEMP", NC_FLOAT, 3, dims, &vt);
  nc_def_var(nc, "SALT", NC_FLOAT, 3, dims, &vs);
  const float fill = -1e10f;
  nc_put_att_float(nc, vt, "_FillValue", NC_FLOAT, 1, &fill);
  nc_enddef(nc);
  const double depth[] = {0, 30};
  nc_put_var_double(nc, vz, depth);
  if (geographic) {
    const double lat[] = {-1, 0, 1}, lon[] = {10, 12, 14, 16};
    nc_put_var_double(nc, vlat, lat);
    nc_put_var_double(nc, vlon, lon);
  }
  std::vector<float> t(24), s(24);
  for (int i = 0; i < 24; ++i) {
    t[static_cast<std::size_t>(i)] = static_cast<float>(i);
    s[static_cast<std::size_t>(i)] = 30.0f + static_cast<float>(i) / 8;
  }
  t[0] = fill;
  nc_put_var_float(nc, vt, t.data());
  nc_put_var_float(nc, vs, s.data());
  ASSERT_EQ(nc_close(nc), NC_NOERR);
}

TEST(DatasetIo, NetcdfManifestWithVariables_TwoAttributesNaNForFill) {
  const TempDir dir;
  write_small_netcdf(dir.file("ocean.cdf"));
  write_text(dir.file("manifest.json"), R"({"mvtf_dataset": 1, "name": "ocean",
    "attributes": [{"name": "TEMP", "file": "ocean.cdf", "variable": "TEMP"},
                   {"name": "salinity", "file": "ocean.cdf", "variable": "SALT"}]})");
  const Dataset d = open_dataset(dir.file("manifest.json"));
  EXPECT_EQ(d.attributes.names(), (std::vector<std::string>{"TEMP", "salinity"}));
  EXPECT_EQ(d.attributes.grid().dims, (Index3{4, 3, 2}));
  EXPECT_TRUE(std::isnan((*d.attributes["TEMP"].volume)[0]));
  EXPECT_EQ(d.attributes["TEMP"].range.min, 1.0f);
  EXPECT_EQ(d.attributes["TEMP"].range.max, 23.0f);
  EXPECT_EQ((*d.attributes["salinity"].volume)[12], 31.5f);
  EXPECT_EQ(d.attributes.grid().spacing[2], 30.0);
}

// Degrees over metres: seen in voxels with depth down, numbered in degrees; a grid without
// such units gets no hint.
TEST(DatasetIo, NetcdfOceanGrid_DisplayHintFromItsUnits) {
  const TempDir dir;
  write_small_netcdf(dir.file("plain.nc"));
  EXPECT_EQ(open_dataset(dir.file("plain.nc")).display, DisplayHint{});
  write_small_netcdf(dir.file("ocean.nc"), true);
  const DisplayHint ocean{true, true, {AxisLabel{"longitude", 10, 2, "°E"}, AxisLabel{"latitude", -1, 1, "°N"},
                                      AxisLabel{"depth", 0, 30, "m"}}};
  EXPECT_EQ(open_dataset(dir.file("ocean.nc")).display, ocean);
  write_text(dir.file("manifest.json"), R"({"mvtf_dataset": 1, "attributes": [{"file": "ocean.nc", "variable": "SALT"}]})");
  EXPECT_EQ(open_dataset(dir.file("manifest.json")).display, ocean);
}

TEST(DatasetIo, SingleNetcdfFile_OneAttributePerVariable) {
  const TempDir dir;
  write_small_netcdf(dir.file("ocean.nc"));
  const Dataset d = open_dataset(dir.file("ocean.nc"));
  EXPECT_EQ(d.name, "ocean");
  EXPECT_EQ(d.attributes.names(), (std::vector<std::string>{"TEMP", "SALT"}));
}

TEST(DatasetIo, SingleMultiComponentNrrd_AttributesNamedAfterFile) {
  const TempDir dir;
  write_volume(dir, "vec", small_grid(), 2);
  const Dataset d = open_dataset(dir.file("vec.nrrd"));
  EXPECT_EQ(d.name, "vec");
  EXPECT_EQ(d.attributes.size(), 2u);
  EXPECT_EQ((*d.attributes.at(1).volume)[3], 2.0f * 3 - 3.0f);
}

TEST(DatasetIo, ReadVolume_DispatchesByExtension) {
  const TempDir dir;
  write_volume(dir, "a", small_grid(), 1);
  EXPECT_EQ(read_volume(dir.file("a.nrrd")).grid.dims, (Index3{4, 3, 2}));
  EXPECT_EQ(read_volume(kF3).grid.dims, (Index3{23, 18, 75}));
}

TEST(DatasetIo, ReadVolume_ExtensionContradictsContent_FormatError) {
  const TempDir dir;
  write_small_netcdf(dir.file("liar.nrrd"));
  EXPECT_EQ(error_of<FormatError>([&] { read_volume(dir.file("liar.nrrd")); }),
            dir.file("liar.nrrd") + ": magic: file name says NRRD but the content does not start like one (it looks like netCDF)");
}

TEST(DatasetIo, ReadVolume_UnknownFormatOrManifest_ArgumentError) {
  const TempDir dir;
  write_text(dir.file("x.dat"), "plain bytes");
  EXPECT_THAT(error_of<ArgumentError>([&] { read_volume(dir.file("x.dat")); }), HasSubstr("unknown volume format"));
  write_text(dir.file("m.json"), R"({"mvtf_dataset": 1, "attributes": []})");
  EXPECT_THAT(error_of<ArgumentError>([&] { read_volume(dir.file("m.json")); }), HasSubstr("dataset manifest"));
}

TEST(DatasetIo, FolderWithoutManifest_FormatError) {
  const TempDir dir;
  EXPECT_EQ(error_of<FormatError>([&] { open_dataset(dir.path().string()); }),
            dir.path().string() + ": folder has neither a manifest.json nor DICOM images");
}

// Every validation error, with the exact text a user sees.
class BadManifest : public ::testing::Test {
 protected:
  void SetUp() override {
    write_volume(dir_, "a", small_grid(), 1);
    write_volume(dir_, "multi", small_grid(), 2);
    Grid other = small_grid();
    other.dims = {4, 3, 3};
    write_volume(dir_, "other", other, 1);
    write_labels(dir_.file("other_labels.nrrd"), LabelVolume(other));
  }
  // The error text of opening a manifest with this body, with the manifest path removed.
  template <class E = FormatError>
  std::string open(const std::string& body) {
    const std::string path = dir_.file("manifest.json");
    write_text(path, body);
    std::string msg = error_of<E>([&] { open_dataset(path); });
    if (msg.rfind(path + ": ", 0) == 0) msg = msg.substr(path.size() + 2);
    return msg;
  }
  TempDir dir_;
};

TEST_F(BadManifest, InvalidJson) {
  EXPECT_THAT(open(R"({"mvtf_dataset": 1,)"), HasSubstr("json: invalid JSON: [json.exception.parse_error.101]"));
  EXPECT_THAT(open(R"({"mvtf_dataset": 1e999})"), HasSubstr("json: invalid JSON: [json.exception.out_of_range.406]"));
}

TEST_F(BadManifest, NotAnObjectOrNoVersion) {
  EXPECT_EQ(open(R"({"attributes": []})"),
            "mvtf_dataset: neither a dataset manifest (no \"mvtf_dataset\" key) nor a raw-volume sidecar (no \"dims\")");
}

TEST_F(BadManifest, WrongVersion) {
  EXPECT_EQ(open(R"({"mvtf_dataset": 2, "attributes": [{"file": "a.nrrd"}]})"),
            "mvtf_dataset: unsupported manifest version 2 (this build reads version 1)");
  EXPECT_EQ(open(R"({"mvtf_dataset": "1", "attributes": [{"file": "a.nrrd"}]})"),
            "mvtf_dataset: must be the integer format version, not a string");
}

TEST_F(BadManifest, Display_OneErrorEach) {
  const std::string head = R"({"mvtf_dataset": 1, "attributes": [{"file": "a.nrrd"}], "display": )";
  EXPECT_EQ(open(head + R"("index"})"), "display: must be an object, not a string");
  EXPECT_EQ(open(head + R"({"geometry": "voxels"}})"), "display.geometry: must be \"physical\" or \"index\", not 'voxels'");
  EXPECT_EQ(open(head + R"({"z_down": 1}})"), "display.z_down: must be true or false, not an integer");
  EXPECT_EQ(open(head + R"({"up": "-z"}})"), "display.up: unknown key (allowed: geometry, z_down, axes)");
}

TEST_F(BadManifest, UnknownTopLevelKey) {
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attribute": []})"),
            "attribute: unknown key (allowed: mvtf_dataset, name, description, attributes, context, labels, display)");
}

TEST_F(BadManifest, MissingOrEmptyAttributes) {
  EXPECT_EQ(open(R"({"mvtf_dataset": 1})"), "attributes: missing required key");
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": {}})"), "attributes: must be an array, not an object");
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": []})"), "attributes: must list at least one attribute");
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": ["a.nrrd"]})"), "attributes[0]: must be an object, not a string");
}

TEST_F(BadManifest, WrongTypes) {
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "name": 3, "attributes": [{"file": "a.nrrd"}]})"),
            "name: must be a string, not an integer");
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"file": 5}]})"),
            "attributes[0].file: must be a string, not an integer");
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"file": "multi.nrrd", "component": "1"}]})"),
            "attributes[0].component: must be an integer, not a string");
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"file": "multi.nrrd", "component": 1.5}]})"),
            "attributes[0].component: must be an integer, not a number");
}

TEST_F(BadManifest, AttributeKeys) {
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"name": "A"}]})"), "attributes[0].file: missing required key");
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"file": "a.nrrd", "comp": 1}]})"),
            "attributes[0].comp: unknown key (allowed: name, file, component, variable, series)");
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"file": "a.nrrd", "series": "1.2.3"}]})"),
            "attributes[0].series: 'series' applies to DICOM folders and files only, and 'a.nrrd' is neither");
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"file": "a.nrrd", "name": ""}]})"),
            "attributes[0].name: must not be empty");
}

// "a.nrrd\u0000.txt" opened a.nrrd: the name was cut at the NUL.
TEST_F(BadManifest, NulInAName_RefusedNotCut) {
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"file": "a.nrrd\u0000.txt"}]})"),
            "attributes[0].file: must not hold a NUL character");
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"file": "a.nrrd"}], "labels": {"file": "x\u0000"}})"),
            "labels.file: must not hold a NUL character");
}

TEST_F(BadManifest, MissingFile) {
  EXPECT_EQ(open<IoError>(R"({"mvtf_dataset": 1, "attributes": [{"file": "a.nrrd"}, {"file": "nope.nrrd"}]})"),
            "attributes[1].file: file '" + dir_.file("nope.nrrd") + "' does not exist");
  EXPECT_EQ(open<IoError>(R"({"mvtf_dataset": 1, "attributes": [{"file": "a.nrrd"}], "labels": {"file": "gone.nrrd"}})"),
            "labels.file: file '" + dir_.file("gone.nrrd") + "' does not exist");
}

TEST_F(BadManifest, ComponentOutOfRange) {
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"file": "multi.nrrd", "component": 2}]})"),
            "attributes[0].component: component 2 is out of range: 'multi.nrrd' has 2 components");
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"file": "a.nrrd", "component": -1}]})"),
            "attributes[0].component: component -1 is out of range: 'a.nrrd' has 1 component");
}

TEST_F(BadManifest, DuplicateNames) {
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"name": "A", "file": "a.nrrd"},
                    {"name": "B", "file": "multi.nrrd"}, {"name": "A", "file": "multi.nrrd", "component": 1}]})"),
            "attributes[2].name: duplicate attribute name 'A' (also attributes[0])");
}

TEST_F(BadManifest, MismatchedGrids_MessageGivesBothGrids) {
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"name": "A", "file": "a.nrrd"}, {"file": "other.nrrd"}]})"),
            "attributes[1]: grid of 'other.nrrd' (4x3x3 spacing 0.5x0.75x2 origin 10,-5,1) differs from the grid of "
            "attribute 'A' (4x3x2 spacing 0.5x0.75x2 origin 10,-5,1)");
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"name": "A", "file": "a.nrrd"}],
                    "labels": {"file": "other_labels.nrrd"}})"),
            "labels.file: grid of 'other_labels.nrrd' (4x3x3 spacing 0.5x0.75x2 origin 10,-5,1) differs from the grid "
            "of attribute 'A' (4x3x2 spacing 0.5x0.75x2 origin 10,-5,1)");
}

TEST_F(BadManifest, UnknownContext) {
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"name": "A", "file": "a.nrrd"},
                    {"name": "B", "file": "multi.nrrd"}], "context": "T1"})"),
            "context: 'T1' is not an attribute of the dataset (have: A, B)");
}

TEST_F(BadManifest, BadLabelNames) {
  const std::string head = R"({"mvtf_dataset": 1, "attributes": [{"file": "a.nrrd"}], "labels": )";
  write_labels(dir_.file("l.nrrd"), LabelVolume(small_grid()));
  EXPECT_EQ(open(head + R"("l.nrrd"})"), "labels: must be an object, not a string");
  EXPECT_EQ(open(head + R"({"file": "l.nrrd", "colors": {}}})"), "labels.colors: unknown key (allowed: file, names)");
  EXPECT_EQ(open(head + R"({"file": "l.nrrd", "names": {"0": {"name": "bg"}}}})"),
            "labels.names.0: label id must be an integer 1..65535");
  EXPECT_EQ(open(head + R"({"file": "l.nrrd", "names": {"x1": {"name": "bg"}}}})"),
            "labels.names.x1: label id must be an integer 1..65535");
  EXPECT_EQ(open(head + R"({"file": "l.nrrd", "names": {"1": {"color": [1, 2, 3]}}}})"),
            "labels.names.1.name: missing required key");
  EXPECT_EQ(open(head + R"({"file": "l.nrrd", "names": {"1": {"name": "a", "color": [1, 2, 300]}}}})"),
            "labels.names.1.color: must be an array of three integers 0..255");
}

TEST_F(BadManifest, VariableOnNonNetcdf) {
  EXPECT_EQ(open(R"({"mvtf_dataset": 1, "attributes": [{"file": "a.nrrd", "variable": "T"}]})"),
            "attributes[0].variable: 'variable' applies to netCDF and VTK files only, and 'a.nrrd' is neither");
}

TEST(DatasetIo, SaveEmptyDataset_ArgumentError) {
  const TempDir dir;
  EXPECT_THROW(save_dataset(Dataset{}, dir.file("x")), ArgumentError);
}

}  // namespace
}  // namespace mvtf::io

namespace mvtf::io {
namespace {

TEST(ReadGuard, ChecksEveryFileTheReadersOpen_InnermostGuardOnThisThread) {
  TempDir dir;
  save_dataset(sample_dataset(), dir.file("d"));
  std::vector<std::string> seen;
  {
    ReadGuard guard([&](const std::string& p) { seen.push_back(std::filesystem::path(p).filename().string()); });
    open_dataset(dir.file("d"));
  }
  // The manifest, then each file it names (looked at for its magic, then read).
  EXPECT_THAT(seen, ::testing::Contains("manifest.json"));
  EXPECT_THAT(seen, ::testing::Contains("labels.nrrd"));
  EXPECT_GE(std::count(seen.begin(), seen.end(), "density.nrrd"), 1);

  const auto refuse = [](const std::string& name) {
    return [name](const std::string& p) {
      if (std::filesystem::path(p).filename() == name) throw IoError("refused", p);
    };
  };
  {
    ReadGuard outer(refuse("labels.nrrd"));
    EXPECT_THAT(error_of<IoError>([&] { open_dataset(dir.file("d")); }), HasSubstr("labels.nrrd: refused"));
    {
      ReadGuard inner(refuse("density.nrrd"));  // the innermost guard decides
      EXPECT_THAT(error_of<IoError>([&] { open_dataset(dir.file("d")); }), HasSubstr("density.nrrd: refused"));
    }
    EXPECT_THAT(error_of<IoError>([&] { open_dataset(dir.file("d")); }), HasSubstr("labels.nrrd: refused"));
  }
  EXPECT_EQ(open_dataset(dir.file("d")).attributes.size(), 2u);  // no guard: no check
}

}  // namespace
}  // namespace mvtf::io
