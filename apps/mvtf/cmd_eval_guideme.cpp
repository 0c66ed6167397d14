// `mvtf eval-guideme DATA --label edema --axis z --boundary FLAIR`: GuideME against ground
// truth. Anchors are placed on the truth's contour by the seeded procedure documented in
// src/mvtf/guideme/evaluate.hpp (a stand-in for the user's clicks); prints Dice, the
// timing of each stage and the number of clicks.
#include <cstdio>
#include <fstream>
#include <iostream>

#include "cli.hpp"
#include "guideme_args.hpp"
#include "load.hpp"
#include "mvtf/guideme/evaluate.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/render/camera.hpp"

namespace mvtf::cli {

namespace {
// A named view of the 3D view, or "AZIMUTH,ELEVATION" in degrees (render/camera.hpp's
// orbit, up = +z): top looks along the z axis (elevation 89.9, the camera's limit), front
// along +y, side along -x.
std::array<double, 2> parse_view(const std::string& s) {
  if (s == "top") return {0, 89.9};
  if (s == "front") return {0, 0};
  if (s == "side") return {90, 0};
  try {
    return parse_pair(s, "--refine");
  } catch (const ArgumentError&) {
    throw ArgumentError("expected top, front, side or AZIMUTH,ELEVATION, got '" + s + "'", {}, "--refine");
  }
}

void add_eval_guideme(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "eval-guideme", "Run GuideME with anchors placed on a ground-truth contour and report Dice, timings, clicks");
  struct Args {
    std::string data, axis = "z", label, out, report, png, viewport = "512x512", geometry = "physical";
    double exaggerate = 1;
    std::optional<int> refine_clicks;
    int corrections = 0;
    bool no_snap = false;
    std::optional<std::string> refine;
    std::optional<std::int64_t> index;
    std::vector<std::string> boundary, attributes;
    guideme::AnchorPlacement placement;
    GuideMeOptions options;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("DATA", a->data, "dataset with ground-truth labels (manifest)")->required();
  sub->add_option("--label", a->label, "truth label(s): ids or names, comma-separated (e.g. 8,9 or edema)")
      ->required();
  sub->add_option("--axis", a->axis, "slice axis: x, y, z (or inline, crossline, time)")->capture_default_str();
  sub->add_option("--index", a->index, "slice index (default: the slice with the most truth voxels)");
  sub->add_option("--boundary", a->boundary, "attribute(s) whose edges guide the lasso, comma-separated")
      ->required()
      ->delimiter(',');
  sub->add_option("--attributes", a->attributes, "attributes of the binary TF, comma-separated (default: all)")
      ->delimiter(',');
  sub->add_option("--clicks", a->placement.count, "number of anchors placed on the truth contour")
      ->check(CLI::Range(3, 10000))
      ->capture_default_str();
  sub->add_option("--seed", a->placement.seed, "seed of the anchor placement")->capture_default_str();
  sub->add_option("--snap", a->placement.snap_radius, "radius within which an anchor moves to the highest confidence")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  sub->add_flag("--no-snap", a->no_snap, "anchors on the truth's contour itself (--snap 0), as the judge's stand-in clicks");
  sub->add_option("--corrections", a->corrections,
                  "then this many corrective prompts, each around the largest error region (an exclude lasso around "
                  "the largest false positive on its largest slice, or an include lasso around the largest miss), "
                  "printing Dice after every prompt")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  sub->add_option("--refine", a->refine,
                  "then fine-tune in 3D (§5.4): a keep-mode screen lasso with --clicks clicks on the truth's outline "
                  "in this orthographic view: top (along z), front (along y), side (along x) or AZIMUTH,ELEVATION");
  sub->add_option("--viewport", a->viewport, "the 3D view of --refine: WIDTHxHEIGHT")->capture_default_str();
  sub->add_option("--refine-clicks", a->refine_clicks, "clicks of the --refine lasso (default: --clicks)")
      ->check(CLI::Range(3, 10000));
  sub->add_option("--geometry", a->geometry,
                  "the 3D view of --refine: physical or index (unit voxels, for mixed units such as metres x "
                  "milliseconds; as `mvtf render --geometry`)")
      ->capture_default_str();
  sub->add_option("--exaggerate-z", a->exaggerate, "the 3D view of --refine: stretch z by this factor")
      ->capture_default_str();
  a->options.add_boundary(sub);
  a->options.add_tuning(sub);
  sub->add_option("--out", a->out, "also write the extracted feature (label 1; refined with --refine)");
  sub->add_option("--report", a->report, "write the JSON report here");
  sub->add_option("--png", a->png,
                  "also draw the lasso's slice: the first boundary attribute, the feature against the truth (green "
                  "both, red feature only, blue truth only; before --refine), the lasso (yellow) and the anchors (red)");
  sub->add_flag("--json", a->json, "print the JSON report instead of a summary");
  sub->callback([a] {
    a->options.finish();
    if (a->no_snap) a->placement.snap_radius = 0;
    if (a->corrections > 0 && a->options.params.reference)
      throw ArgumentError("corrective prompts refine the default method; --reference has none", {}, "--corrections");
    if (a->corrections > 0 && a->refine)
      throw ArgumentError("--corrections and --refine are two ways to correct: give one", {}, "--corrections");
    const Dataset d = io::open_dataset(a->data);
    if (!d.labels) throw ArgumentError("dataset has no ground-truth labels", a->data, "labels");
    const Grid& grid = d.attributes.grid();
    const Grid display = render::display_grid(grid, render::geometry_from_string(a->geometry), a->exaggerate);
    // The refinement's view is checked before the run, not after it.
    const auto view = a->refine ? parse_view(*a->refine) : std::array<double, 2>{};
    const auto size = parse_viewport(a->viewport);
    const std::vector<Label> ids = parse_label_ids(a->label, *d.labels);
    guideme::GuideMeInput in;
    in.axis = parse_axis(a->axis);
    in.index = a->index ? *a->index : guideme::largest_label_slice(*d.labels, ids, in.axis);
    in.boundary = a->boundary;
    in.attributes = a->attributes;
    auto e = guideme::evaluate_guideme(d.attributes, *d.labels, ids, in, a->placement, a->options.params);
    in.anchors = e.anchors;
    nlohmann::json report = guideme_report(in, e.run, a->options.params);
    report["dataset"] = a->data;
    report["truth_labels"] = ids;
    report["clicks"] = e.clicks();
    report["placement"] = {{"count", a->placement.count}, {"seed", a->placement.seed},
                           {"snap_radius", a->placement.snap_radius}};
    report["dice"] = e.dice();
    report["confusion"] = {{"tp", e.confusion.tp}, {"fp", e.confusion.fp}, {"fn", e.confusion.fn}};
    if (!a->png.empty())  // before --refine changes the feature
      io::write_png(a->png, lasso_picture(d.attributes[in.boundary[0]], in.axis, in.index,
                                          guideme::agreement_slice(e.run.feature, *d.labels, ids, in.axis, in.index),
                                          {{40, 200, 40}, {230, 40, 40}, {40, 90, 255}}, e.run.lasso_path, e.anchors));
    // Dice against the number of prompts, as interactive-segmentation challenges report it.
    std::vector<double> dice_after{e.dice()};
    if (a->corrections > 0) {
      guideme::Prompt first;
      first.axis = in.axis;
      first.index = in.index;
      first.points = e.anchors;
      guideme::PromptSession session(d.attributes, in.boundary, in.attributes, first, a->options.params);
      nlohmann::json log = nlohmann::json::array();
      for (int k = 0; k < a->corrections; ++k) {
        const auto p = guideme::correction_prompt(session.result().feature, *d.labels, ids, in.axis, a->placement);
        if (!p) break;
        session.add(*p);
        const Confusion c = guideme::score_feature(session.result().feature, *d.labels, ids);
        dice_after.push_back(c.dice());
        nlohmann::json entry = prompt_json(*p, session.result(), session.last_update_ms());
        entry["dice"] = c.dice();
        log.push_back(entry);
      }
      report["corrections"] = log;
      report["dice_after_prompts"] = dice_after;
      e.run = session.result();
    }
    std::optional<guideme::ScreenRefinement> refined;
    if (a->refine) {
      const auto camera = render::Camera::framing(display, view[0], view[1], render::ProjectionKind::orthographic)
                              .screen_projection(size[0], size[1], render::world_to_display(grid, display));
      guideme::AnchorPlacement clicks = a->placement;
      if (a->refine_clicks) clicks.count = *a->refine_clicks;
      refined = guideme::refine_against_truth(e.run.feature, *d.labels, ids, camera, clicks);
      nlohmann::json polygon = nlohmann::json::array();
      for (const auto& p : refined->polygon) polygon.push_back({p.x, p.y});
      report["refine"] = {{"view",
                           {{"azimuth", view[0]},
                            {"elevation", view[1]},
                            {"projection", "orthographic"},
                            {"geometry", a->geometry},
                            {"exaggerate_z", a->exaggerate}}},
                          {"viewport", {size[0], size[1]}},
                          {"polygon", polygon},
                          {"removed", refined->removed},
                          {"dice", refined->dice()},
                          {"confusion",
                           {{"tp", refined->confusion.tp}, {"fp", refined->confusion.fp}, {"fn", refined->confusion.fn}}}};
    }
    if (!a->report.empty()) {
      std::ofstream f(a->report);
      f << report.dump(2) << "\n";
      if (!f) throw IoError("cannot write the report", a->report);
    }
    if (!a->out.empty()) io::write_labels(a->out, feature_labels(e.run.feature, a->label));
    if (a->json) {
      std::cout << report.dump(2) << "\n";
      return;
    }
    std::printf("truth %s on %s = %lld, %d clicks, seed %llu\n", a->label.c_str(),
                std::string(axis_name(in.axis)).c_str(), static_cast<long long>(in.index), e.clicks(),
                static_cast<unsigned long long>(a->placement.seed));
    std::printf("dice %.4f  (tp %lld, fp %lld, fn %lld)\n", e.dice(), static_cast<long long>(e.confusion.tp),
                static_cast<long long>(e.confusion.fp), static_cast<long long>(e.confusion.fn));
    if (refined)
      std::printf("refined: dice %.4f  (keep lasso, %zu clicks in view %s, removed %lld voxels; tp %lld, fp %lld, fn %lld)\n",
                  refined->dice(), refined->polygon.size(), a->refine->c_str(), static_cast<long long>(refined->removed),
                  static_cast<long long>(refined->confusion.tp), static_cast<long long>(refined->confusion.fp),
                  static_cast<long long>(refined->confusion.fn));
    if (dice_after.size() > 1) {
      std::printf("dice after 1..%zu prompts:", dice_after.size());
      for (const double v : dice_after) std::printf(" %.4f", v);
      std::printf("\n");
    }
    std::printf("tuning: %d iterations, R %.4f -> %.4f\n", e.run.tuning.iterations(), e.run.tuning.initial.R,
                e.run.tuning.final.R);
    const auto& t = e.run.times;
    std::printf("timing: confidence %.1f ms, live-wire %.1f ms, tuning %.1f ms, classify %.1f ms, components %.1f ms, "
                "total %.1f ms\n",
                t.confidence, t.livewire, t.tuning, t.classify, t.components, t.total);
    print_warnings(e.run.warnings);
  });
}

const bool registered = register_command(63, add_eval_guideme);
}  // namespace

}  // namespace mvtf::cli
