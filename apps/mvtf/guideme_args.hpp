// Options and report pieces shared by the GuideME subcommands (guideme, confidence,
// livewire, eval-guideme), and the 3D view options that refine and render share with them.
// Header-only: the subcommands are the only translation units.
#pragma once

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "mvtf/core/error.hpp"
#include "mvtf/core/json_limit.hpp"
#include "mvtf/core/labels.hpp"
#include "mvtf/core/quantize.hpp"
#include "mvtf/guideme/evaluate.hpp"
#include "mvtf/guideme/guideme.hpp"
#include "mvtf/guideme/prompts.hpp"
#include "mvtf/imgproc/polygon.hpp"
#include "mvtf/io/image.hpp"
#include "mvtf/render/camera.hpp"
#include "mvtf/render/colormap.hpp"

namespace mvtf::cli {

// "a,b" (or "axb" with sep 'x') as two numbers; ArgumentError naming `option` otherwise.
inline std::array<double, 2> parse_pair(const std::string& s, const std::string& option, char sep = ',') {
  std::stringstream in(s);
  double x = 0, y = 0;
  char c = 0;
  if (!(in >> x >> c >> y) || c != sep || !in.eof())
    throw ArgumentError("expected two numbers separated by '" + std::string(1, sep) + "', got '" + s + "'", {}, option);
  return {x, y};
}

// --viewport "WIDTHxHEIGHT" of the 3D view the GuideME screen lassos are drawn on.
inline std::array<int, 2> parse_viewport(const std::string& s) {
  const auto size = parse_pair(s, "--viewport", 'x');
  guideme::check_viewport(size[0], size[1], "--viewport");
  return {static_cast<int>(size[0]), static_cast<int>(size[1])};
}

// --up: the world axis that points up the screen ("x" .. "-z").
inline Eigen::Vector3d parse_up(const std::string& s) {
  const bool neg = !s.empty() && s[0] == '-';
  const std::string a = neg ? s.substr(1) : s;
  Eigen::Vector3d v;
  if (a == "x")
    v = Eigen::Vector3d::UnitX();
  else if (a == "y")
    v = Eigen::Vector3d::UnitY();
  else if (a == "z")
    v = Eigen::Vector3d::UnitZ();
  else
    throw ArgumentError("expected x, y, z, -x, -y or -z, got '" + s + "'", {}, "--up");
  return neg ? -v : v;
}

// The 3D view a screen lasso or click was made on, framed and laid out as `mvtf render`
// frames and lays out its image from the same options, so a polygon drawn on a rendered
// PNG selects what that PNG shows.
struct LassoView {
  double azimuth = 30, elevation = 20, zoom = 1, exaggerate = 1;
  bool ortho = false;
  std::string viewport = "512x512", up = "z", geometry = "physical";

  void add(CLI::App* sub) {
    sub->add_option("--azimuth", azimuth, "3D view: camera azimuth (degrees), framing the volume")->capture_default_str();
    sub->add_option("--elevation", elevation, "3D view: camera elevation (degrees)")->capture_default_str();
    sub->add_option("--zoom", zoom, "3D view: zoom factor (as mvtf render --zoom)")->capture_default_str();
    sub->add_option("--viewport", viewport, "3D view: WIDTHxHEIGHT (as mvtf render --size)")->capture_default_str();
    sub->add_flag("--ortho", ortho, "3D view: orthographic projection (as mvtf render --ortho)");
    sub->add_option("--up", up, "3D view: world up axis (as mvtf render --up; seismic time: -z)")->capture_default_str();
    sub->add_option("--geometry", geometry, "3D view: physical or index (as mvtf render --geometry)")
        ->capture_default_str();
    sub->add_option("--exaggerate-z", exaggerate, "3D view: stretch z (as mvtf render --exaggerate-z)")
        ->capture_default_str();
  }
  // The grid as the view lays it out (render::display_grid).
  Grid display(const Grid& grid) const {
    return render::display_grid(grid, render::geometry_from_string(geometry), exaggerate);
  }
  render::Camera camera(const Grid& grid) const {
    render::Camera cam = render::Camera::framing(
        display(grid), azimuth, elevation, ortho ? render::ProjectionKind::orthographic : render::ProjectionKind::perspective);
    cam.up = parse_up(up);
    if (zoom != 1) cam.zoom(zoom);
    return cam;
  }
  // What the screen lasso takes: the data's own world points onto this view's screen.
  guideme::ScreenProjection projection(const Grid& grid) const {
    const auto size = parse_viewport(viewport);
    return camera(grid).screen_projection(size[0], size[1], render::world_to_display(grid, display(grid)));
  }
};

// "x,y x,y ..." (spaces or semicolons between points).
inline std::vector<imgproc::Pixel> parse_anchors(const std::string& text) {
  std::string s = text;
  std::replace(s.begin(), s.end(), ';', ' ');
  std::stringstream in(s);
  std::vector<imgproc::Pixel> out;
  std::string point;
  while (in >> point) {
    const auto comma = point.find(',');
    try {
      if (comma == std::string::npos) throw std::invalid_argument(point);
      std::size_t used_x = 0, used_y = 0;
      const int x = std::stoi(point.substr(0, comma), &used_x);
      const int y = std::stoi(point.substr(comma + 1), &used_y);
      if (used_x != comma || used_y != point.size() - comma - 1) throw std::invalid_argument(point);
      out.push_back({x, y});
    } catch (const std::exception&) {
      throw ArgumentError("'" + point + "' is not an anchor x,y", {}, "--anchors");
    }
  }
  return out;
}

// The parameters of every stage: the boundary and the reference's tuning default to the
// reference's values (§5.2, §5.3); the method defaults to the evidence tuning with leak
// control (guideme.hpp), --reference runs the dissertation's.
struct GuideMeOptions {
  guideme::GuideMeParams params;
  int connectivity = 26;
  bool literal_f0 = false;

  void add_boundary(CLI::App* sub) {
    auto& b = params.boundary;
    sub->add_option("--K", b.diffusion.K, "diffusion conduction constant on the 8-bit scale (§5.2.1)")
        ->capture_default_str();
    sub->add_option("--diffusion-iterations", b.diffusion.iterations, "Perona–Malik iterations")
        ->capture_default_str();
    sub->add_option("--t-gm", b.canny.T_gm, "fraction of pixels below the upper Canny threshold (T_gm)")
        ->capture_default_str();
    sub->add_option("--k-l", b.canny.k_l, "lower / upper Canny threshold (k_l)")->capture_default_str();
  }
  void add_tuning(CLI::App* sub) {
    auto& t = params.tuning;
    sub->add_flag("--reference", params.reference,
                  "run the dissertation's tuning (Alg. 5.1/5.2) and extraction (§5.3.2) exactly, instead of the default "
                  "evidence tuning with leak control and hole filling (docs/guideme.md compares them)");
    sub->add_option("--w-r", t.response.w_r, "weight of the correlation term in R (eq. 5.4)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    sub->add_option("--n-min", t.response.N_min_fraction, "N_min as a fraction of the lasso's pixels")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    sub->add_option("--bins", t.bins, "bins per attribute of the binary TF")->check(CLI::Range(1, 65536))
        ->capture_default_str();
    sub->add_flag("--literal-f0", literal_f0, "f0 = only the bins the lasso's values fall in (no gap filling)");
    sub->add_flag("--full-scan", t.full_scan,
                  "beyond the reference: scan each direction of the bin dropping to its best point (Alg. 5.2 as "
                  "§5.3.1's prose reads) instead of stopping at the first drop that does not raise R");
    sub->add_option("--tuning-depth", t.depth,
                    "beyond the reference: judge each TF by its 3D component on this many slices either side of "
                    "the lasso's (0: the lasso's slice alone, §5.3.1)")
        ->check(CLI::Range(0, 4096))
        ->capture_default_str();
    sub->add_option("--connectivity", connectivity, "3D component connectivity: 6, 18 or 26")
        ->capture_default_str();
  }
  // Applies what only the parsed values decide.
  void finish() {
    params.connectivity = imgproc::parse_connectivity(connectivity);
    params.tuning.f0_fill_gaps = !literal_f0;
    if (!params.reference && (params.tuning.full_scan || params.tuning.depth > 0))
      throw ArgumentError("--full-scan and --tuning-depth change the reference's Alg. 5.2: add --reference", {},
                          params.tuning.full_scan ? "--full-scan" : "--tuning-depth");
  }
};

// Selected runs of a mask as [first, last] pairs.
inline nlohmann::json bin_runs(const BinMask& m) {
  nlohmann::json runs = nlohmann::json::array();
  for (int b = 0; b < m.bin_count(); ++b) {
    if (!m.bins[static_cast<std::size_t>(b)]) continue;
    int e = b;
    while (e + 1 < m.bin_count() && m.bins[static_cast<std::size_t>(e + 1)]) ++e;
    runs.push_back({b, e});
    b = e;
  }
  return runs;
}

inline nlohmann::json response_json(const guideme::Response& r) {
  return {{"R", r.R}, {"r", r.r}, {"s", r.s}, {"N_c", r.N_c}, {"N_min", r.N_min}, {"feasible", r.feasible()}};
}

// The report of one run: tuned bins per attribute, R at every iteration, the iteration
// count and the timing of each stage.
inline nlohmann::json guideme_report(const guideme::GuideMeInput& in, const guideme::GuideMeResult& r,
                                     const guideme::GuideMeParams& p) {
  nlohmann::json j;
  j["axis"] = std::string(axis_name(in.axis));
  j["index"] = in.index;
  for (const auto& a : in.anchors) j["anchors"].push_back({a.x, a.y});
  j["boundary"] = in.boundary;
  j["method"] = p.reference ? "reference" : "evidence";
  j["parameters"] = {{"K", p.boundary.diffusion.K},
                     {"diffusion_iterations", p.boundary.diffusion.iterations},
                     {"T_gm", p.boundary.canny.T_gm},
                     {"k_l", p.boundary.canny.k_l},
                     {"w_r", p.tuning.response.w_r},
                     {"N_min_fraction", p.tuning.response.N_min_fraction},
                     {"bins", p.tuning.bins},
                     {"f0_fill_gaps", p.tuning.f0_fill_gaps},
                     {"full_scan", p.tuning.full_scan},
                     {"tuning_depth", p.tuning.depth},
                     {"connectivity", static_cast<int>(p.connectivity)}};
  if (!p.reference) {
    j["parameters"]["evidence"] = {{"rim", p.evidence.rim},
                                   {"band_ratio", p.evidence.band_ratio},
                                   {"min_gain", p.evidence.min_gain},
                                   {"far_ratio", r.evidence.far_ratio},
                                   {"rounds", p.evidence.rounds}};
    j["parameters"]["extraction"] = {{"opening", p.extraction.opening},
                                     {"min_cut", p.extraction.min_cut},
                                     {"max_slice_loss", p.extraction.max_slice_loss},
                                     {"fill_holes", p.extraction.fill_holes},
                                     {"min_fill_gain", p.extraction.min_fill_gain}};
  }
  std::int64_t area = 0;
  for (auto v : r.lasso.pixels) area += v;
  j["lasso"] = {{"path_pixels", r.lasso_path.size()}, {"area", area}, {"from_anchors", r.lasso_from_anchors}};
  nlohmann::json attrs = nlohmann::json::array();
  for (std::size_t i = 0; i < r.tuning.tf.masks.size(); ++i) {
    const auto& m = r.tuning.tf.masks[i];
    attrs.push_back({{"name", m.attribute},
                     {"range", {m.range.min, m.range.max}},
                     {"bins", m.bin_count()},
                     {"f0", bin_runs(r.tuning.f0.masks[i])},
                     {"tuned", bin_runs(m)},
                     {"selected", m.selected_count()}});
  }
  j["tf"] = attrs;
  j["order"] = r.tuning.order;
  j["iterations"] = r.tuning.iterations();
  nlohmann::json steps = nlohmann::json::array();
  for (std::size_t i = 0; i < r.tuning.steps.size(); ++i) {
    const auto& s = r.tuning.steps[i];
    nlohmann::json e = response_json(s.response);
    e["iteration"] = i + 1;
    e["phase"] = s.phase;
    e["attribute"] = s.attribute;
    if (s.phase == "drop") {
      e["end"] = s.end;
      e["bin"] = s.bin;
      e["accepted"] = s.accepted;
    } else if (s.phase == "interval") {
      e["bins"] = {s.lo, s.hi};
      e["D"] = s.score;
      e["accepted"] = s.accepted;
    }
    steps.push_back(e);
  }
  j["R"] = steps;
  j["R_initial"] = response_json(r.tuning.initial);
  j["R_final"] = response_json(r.tuning.final);
  j["feature"] = {{"voxels", r.extraction.voxels},
                  {"component", r.extraction.component},
                  {"components", r.extraction.component_count},
                  {"lasso_votes", r.extraction.lasso_votes},
                  {"classified_voxels", r.extraction.classified_voxels},
                  {"cut_voxels", r.extraction.cut_voxels},
                  {"filled_voxels", r.extraction.filled_voxels},
                  {"slice_voxels", r.extraction.slice_voxels},
                  {"slice_dice", r.extraction.slice_dice},
                  {"share", static_cast<double>(r.extraction.voxels) / static_cast<double>(r.feature.size())}};
  if (p.parent) j["feature"]["parent_voxels"] = r.extraction.parent_voxels;
  j["warnings"] = r.warnings;
  j["retuned"] = r.retuned;
  j["timing_ms"] = {{"confidence", r.times.confidence}, {"livewire", r.times.livewire},
                    {"lasso", r.times.lasso},           {"tuning", r.times.tuning},
                    {"classify", r.times.classify},     {"components", r.times.components},
                    {"total", r.times.total}};
  return j;
}

// `mvtf guideme --prompts P.json`: {"boundary": [...], "prompts": [{"kind", "shape", "axis",
// "index", "points": [[x, y], ...], "radius"}, ...]}, each prompt checked (guideme::check_prompt);
// `boundary` (from --boundary) is filled from the file when empty. One ArgumentError naming
// the field at fault (prompts[i].points, ...) otherwise.
inline std::vector<guideme::Prompt> read_prompts(const std::string& path, const Grid& grid,
                                                 std::vector<std::string>& boundary) {
  std::ifstream f(path);
  if (!f) throw IoError("cannot open the prompts file", path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f, json_depth_limit(path, "prompts"));
  } catch (const nlohmann::json::exception& e) {
    throw ArgumentError(std::string("the prompts file is not JSON: ") + e.what(), path, "prompts");
  }
  if (!j.is_object() || !j.contains("prompts") || !j["prompts"].is_array() || j["prompts"].empty())
    throw ArgumentError("expected {\"prompts\": [...]} with at least one prompt", path, "prompts");
  if (boundary.empty() && j.contains("boundary")) {
    if (!j["boundary"].is_array()) throw ArgumentError("\"boundary\" must be a list of attribute names", path, "boundary");
    for (const auto& b : j["boundary"]) {
      if (!b.is_string()) throw ArgumentError("\"boundary\" must be a list of attribute names", path, "boundary");
      boundary.push_back(b.get<std::string>());
    }
  }
  std::vector<guideme::Prompt> out;
  for (std::size_t i = 0; i < j["prompts"].size(); ++i) {
    try {
      out.push_back(guideme::prompt_from_json(j["prompts"][i], grid, i == 0, "prompts[" + std::to_string(i) + "]"));
    } catch (const ArgumentError& e) {
      throw ArgumentError(e.message(), path, e.field());
    }
  }
  return out;
}

// One prompt's line of the report: what it was and the feature after it.
inline nlohmann::json prompt_json(const guideme::Prompt& p, const guideme::GuideMeResult& r, double ms) {
  return {{"kind", p.kind == guideme::PromptKind::include ? "include" : "exclude"},
          {"shape", p.shape == guideme::PromptShape::lasso ? "lasso" : "stroke"},
          {"axis", std::string(axis_name(p.axis))},
          {"index", p.index},
          {"points", p.points.size()},
          {"voxels", r.extraction.voxels},
          {"warnings", r.warnings},
          {"ms", ms}};
}

// Each warning on stderr, where a script's log and a person both see it.
inline void print_warnings(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
}

// The extracted feature as label 1.
inline LabelVolume feature_labels(const Volume<std::uint8_t>& feature, const std::string& name) {
  LabelVolume l(feature.grid());
  auto& v = l.voxels();
  for (std::int64_t i = 0; i < v.size(); ++i) v[i] = feature[i] ? 1 : 0;
  l.set_info({1, name, default_label_color(1)});
  return l;
}

// The slice of `attribute` in gray (1st–99th percentile window), for overlays.
inline io::Raster gray_slice(const Attribute& attribute, Axis axis, std::int64_t index) {
  const auto img = extract_slice<float>(attribute.volume->view(), axis, index);
  return colorize(img, Colormap::named("gray"), robust_range(attribute.volume->view(), 1, 99));
}

inline void paint(io::Raster& r, int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= r.width || y >= r.height) return;
  std::uint8_t* p = &r.pixels[(static_cast<std::size_t>(y) * r.width + x) * 3];
  p[0] = c[0];
  p[1] = c[1];
  p[2] = c[2];
}

// The lasso's slice for a person to look at (--png of livewire, guideme and eval-guideme):
// `attribute` in gray; where `classes` (the slice's size, or empty) is k > 0, colours[k - 1]
// blended at half opacity, so the gray structure stays visible under it; then the lasso
// path (yellow) and the anchors (red) on top.
inline io::Raster lasso_picture(const Attribute& attribute, Axis axis, std::int64_t index,
                                const Image<std::uint8_t>& classes, const std::vector<Rgb>& colours,
                                const std::vector<imgproc::Pixel>& path, const std::vector<imgproc::Pixel>& anchors) {
  io::Raster r = gray_slice(attribute, axis, index);
  for (int y = 0; y < classes.height; ++y)
    for (int x = 0; x < classes.width; ++x) {
      const int k = classes(x, y);
      if (k == 0) continue;
      std::uint8_t* p = &r.pixels[(static_cast<std::size_t>(y) * r.width + x) * 3];
      const Rgb& c = colours.at(static_cast<std::size_t>(k - 1));
      for (int i = 0; i < 3; ++i) p[i] = static_cast<std::uint8_t>((p[i] + c[static_cast<std::size_t>(i)] + 1) / 2);
    }
  for (const auto& p : path) paint(r, p.x, p.y, {255, 220, 0});
  for (const auto& p : anchors) paint(r, p.x, p.y, {255, 40, 40});
  return r;
}

}  // namespace mvtf::cli
