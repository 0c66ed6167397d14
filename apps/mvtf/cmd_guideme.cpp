// `mvtf guideme DATA --axis z --index 80 --boundary T1c --anchors "x,y x,y ..." --out f.nrrd`:
// GuideME (§5) from a few clicks on one slice to the extracted 3D feature, with a JSON
// report of the tuned TF, R at every iteration and the timing of each stage; optionally the
// spatial fine tuning of §5.4 (--keep-lasso / --remove-lasso on the 3D view), so a script
// runs the whole workflow of Figure 5.1.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

#include "cli.hpp"
#include "guideme_args.hpp"
#include "load.hpp"
#include "mvtf/guideme/prompts.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/render/camera.hpp"

namespace mvtf::cli {

namespace {
// --parent FILE or FILE:IDS (ids or names, as --label takes them; split at the last ':' when
// what precedes it is a file).
std::shared_ptr<const Volume<std::uint8_t>> read_parent(const std::string& spec, const Grid& grid) {
  std::string file = spec, ids;
  if (const auto colon = spec.rfind(':'); colon != std::string::npos && std::filesystem::exists(spec.substr(0, colon)))
    file = spec.substr(0, colon), ids = spec.substr(colon + 1);
  const LabelVolume labels = load_labels(file);
  const auto& dims = labels.voxels().grid().dims;
  const auto text = [](const Index3& d) {
    return std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
  };
  if (dims != grid.dims)
    throw ArgumentError("the parent " + file + " is " + text(dims) + ", the dataset " + text(grid.dims), {},
                        "--parent");
  return guideme::parent_from_labels(labels.voxels(), ids.empty() ? std::vector<Label>{} : parse_label_ids(ids, labels, "--parent"),
                                     "--parent");
}

void add_guideme(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "guideme", "Extract a 3D feature from anchor clicks on one slice (live-wire lasso + automated TF tuning, §5)");
  struct Args {
    std::string data, axis = "z", anchors, out, report, png, name = "feature", prompts, parent;
    std::optional<std::string> keep_lasso, remove_lasso;
    LassoView view;
    std::int64_t index = 0;
    std::vector<std::string> boundary, attributes;
    GuideMeOptions options;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("DATA", a->data, "dataset (manifest or volume file)")->required();
  sub->add_option("--axis", a->axis, "slice axis: x, y, z (or inline, crossline, time)")->capture_default_str();
  auto* index = sub->add_option("--index", a->index, "slice index along the axis");
  sub->add_option("--boundary", a->boundary,
                  "attribute(s) whose edges guide the lasso, comma-separated (or the prompts file's \"boundary\")")
      ->delimiter(',');
  auto* anchors = sub->add_option("--anchors", a->anchors,
                                  "anchor clicks on the slice, in order: \"x,y x,y x,y ...\" (>= 3): one include lasso");
  auto* prompts = sub->add_option(
      "--prompts", a->prompts,
      "a JSON file of prompts instead of --axis/--index/--anchors: {\"boundary\": [...], \"prompts\": [{\"kind\": "
      "\"include\"|\"exclude\", \"shape\": \"lasso\"|\"stroke\", \"axis\", \"index\", \"points\": [[x, y], ...], "
      "\"radius\"}, ...]}; the first an include lasso (docs/guideme.md)");
  anchors->excludes(prompts);
  index->excludes(prompts);
  sub->add_option("--attributes", a->attributes, "attributes of the binary TF, comma-separated (default: all)")
      ->delimiter(',');
  sub->add_option("--parent", a->parent,
                  "a label map the feature lies inside, FILE or FILE:ID,ID (a core inside its tumour, e.g. an earlier "
                  "--out; default ids: every nonzero voxel)");
  a->options.add_boundary(sub);
  a->options.add_tuning(sub);
  sub->add_option("--keep-lasso", a->keep_lasso,
                  "then keep only the feature's voxels whose projection falls inside this screen lasso on the 3D view "
                  "\"sx,sy sx,sy ...\" (§5.4)");
  sub->add_option("--remove-lasso", a->remove_lasso,
                  "then remove the feature's voxels whose projection falls inside this screen lasso (after --keep-lasso)");
  a->view.add(sub);
  sub->add_option("--out", a->out, "output label volume (.nrrd, .nii, .nii.gz, .mha, .vti): 1 on the feature")->required();
  sub->add_option("--report", a->report, "write the JSON report here");
  sub->add_option("--png", a->png,
                  "also draw the lasso's slice: the first boundary attribute, the feature's cross-section (cyan, before "
                  "the screen lassos), the lasso (yellow) and the anchors (red)");
  sub->add_option("--name", a->name, "label name of the feature in the output")->capture_default_str();
  sub->add_flag("--quiet", a->quiet, "no progress output");
  sub->callback([a, index, anchors] {
    a->options.finish();
    const Dataset d = io::open_dataset(a->data);
    guideme::GuideMeInput in;
    std::vector<guideme::Prompt> prompts;
    if (!a->prompts.empty()) {
      prompts = read_prompts(a->prompts, d.attributes.grid(), a->boundary);
      in.axis = prompts[0].axis;
      in.index = prompts[0].index;
      in.anchors = prompts[0].points;
    } else {
      if (!*index || !*anchors) throw ArgumentError("give --index and --anchors, or --prompts", {}, "--anchors");
      in.axis = parse_axis(a->axis);
      in.index = a->index;
      in.anchors = parse_anchors(a->anchors);
    }
    if (a->boundary.empty()) throw ArgumentError("no boundary attribute: give --boundary", {}, "--boundary");
    in.boundary = a->boundary;
    in.attributes = a->attributes;
    if (!a->parent.empty()) a->options.params.parent = read_parent(a->parent, d.attributes.grid());
    // Screen lassos are checked before the pipeline runs.
    std::vector<std::pair<guideme::RefineMode, std::vector<imgproc::Point2>>> lassos;
    for (const auto& [text, mode] : {std::pair{a->keep_lasso, guideme::RefineMode::keep},
                                     std::pair{a->remove_lasso, guideme::RefineMode::remove}}) {
      if (!text) continue;
      std::vector<imgproc::Point2> poly;
      for (const auto& p : parse_anchors(*text)) poly.push_back({double(p.x), double(p.y)});
      if (poly.size() < 3)
        throw ArgumentError("a screen lasso needs at least 3 points, got " + std::to_string(poly.size()), {},
                            mode == guideme::RefineMode::keep ? "--keep-lasso" : "--remove-lasso");
      lassos.emplace_back(mode, std::move(poly));
    }
    const auto camera = a->view.projection(d.attributes.grid());
    std::optional<guideme::PromptSession> session;
    std::optional<guideme::GuideMeResult> single;
    nlohmann::json prompt_log = nlohmann::json::array();
    if (prompts.empty()) {
      single = guideme::run_guideme(d.attributes, in, a->options.params, progress_bar(a->quiet));
    } else {
      session.emplace(d.attributes, in.boundary, in.attributes, prompts[0], a->options.params, progress_bar(a->quiet));
      prompt_log.push_back(prompt_json(prompts[0], session->result(), session->last_update_ms()));
      for (std::size_t i = 1; i < prompts.size(); ++i) {
        session->add(prompts[i]);
        prompt_log.push_back(prompt_json(prompts[i], session->result(), session->last_update_ms()));
      }
    }
    const guideme::GuideMeResult& r = session ? session->result() : *single;
    LabelVolume labels = feature_labels(r.feature, a->name);
    nlohmann::json report = guideme_report(in, r, a->options.params);
    if (session) {
      report["prompts"] = prompt_log;
      double total = 0;
      for (const auto& p : prompt_log) total += p["ms"].get<double>();
      report["timing_ms"]["first"] = report["timing_ms"]["total"];
      report["timing_ms"]["total"] = total;
      for (std::size_t i = 1; i < prompt_log.size(); ++i)
        std::printf("prompt %zu (%s %s on %s = %lld): %lld voxels, %.1f ms\n", i,
                    prompt_log[i]["kind"].get<std::string>().c_str(), prompt_log[i]["shape"].get<std::string>().c_str(),
                    prompt_log[i]["axis"].get<std::string>().c_str(), static_cast<long long>(prompt_log[i]["index"]),
                    static_cast<long long>(prompt_log[i]["voxels"]), prompt_log[i]["ms"].get<double>());
    }
    report["dataset"] = a->data;
    std::printf("feature: %lld voxels (component %d of %d), %d tuning iterations, R %.4f -> %.4f\n",
                static_cast<long long>(r.extraction.voxels), r.extraction.component, r.extraction.component_count,
                r.tuning.iterations(), r.tuning.initial.R, r.tuning.final.R);
    std::printf("timing: confidence %.1f ms, live-wire %.1f ms, tuning %.1f ms, classify %.1f ms, components %.1f ms, "
                "total %.1f ms\n",
                r.times.confidence, r.times.livewire, r.times.tuning, r.times.classify, r.times.components,
                r.times.total);
    print_warnings(r.warnings);
    if (!lassos.empty()) {
      std::int64_t kept = r.extraction.voxels;  // label 1 is the feature, nothing else
      for (const auto& [mode, poly] : lassos) {
        const std::int64_t removed = guideme::refine_with_screen_lasso(labels, 1, camera, poly, mode);
        const char* name = mode == guideme::RefineMode::keep ? "keep" : "remove";
        report["refine"].push_back({{"mode", name}, {"removed", removed}});
        std::printf("%s lasso: %lld voxels removed\n", name, static_cast<long long>(removed));
        kept -= removed;
      }
      report["refined_voxels"] = kept;
      std::printf("refined feature: %lld voxels\n", static_cast<long long>(kept));
    }
    io::write_labels(a->out, labels);
    if (!a->png.empty())
      io::write_png(a->png, lasso_picture(d.attributes[in.boundary[0]], in.axis, in.index,
                                          extract_slice<std::uint8_t>(r.feature.view(), in.axis, in.index),
                                          {{0, 220, 255}}, r.lasso_path, in.anchors));
    if (!a->report.empty()) {
      std::ofstream f(a->report);
      f << report.dump(2) << "\n";
      if (!f) throw IoError("cannot write the report", a->report);
    }
    std::printf("wrote %s\n", a->out.c_str());
  });
}

const bool registered = register_command(60, add_guideme);
}  // namespace

}  // namespace mvtf::cli
