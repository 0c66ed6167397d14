// `mvtf sample-tf DATA --axis x --index 100 --lasso "x,y x,y ..." | --wand "x,y x,y ..."
// --method kde|gmm [--threshold 0.15] --out tf.json`: a TF generated from the voxels
// selected on one slice (§4.3): a KDE HDTF group (§4.3.2) or FastMap + GMM Gaussian TFs
// (§4.3.3). Selections combine: the first --lasso/--wand is new, later ones add, each
// --remove-lasso/--remove-wand removes. --append adds the KDE group to an existing HDTF
// file (several HDTFs told apart by its ID map).
#include <cstdio>
#include <sstream>

#include "cli.hpp"
#include "guideme_args.hpp"
#include "load.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/sampling/generate.hpp"
#include "mvtf/sampling/lock.hpp"
#include "mvtf/sampling/selection.hpp"
#include "tf_cli.hpp"

namespace mvtf::cli {

namespace {

std::vector<imgproc::Point2> to_points(const std::vector<imgproc::Pixel>& px) {
  std::vector<imgproc::Point2> p;
  for (const auto& q : px) p.push_back({static_cast<double>(q.x), static_cast<double>(q.y)});
  return p;
}

Color parse_color(const std::string& s) {
  std::stringstream in(s);
  Color c;
  char k1 = 0, k2 = 0;
  if (!(in >> c.r >> k1 >> c.g >> k2 >> c.b) || k1 != ',' || k2 != ',' || !in.eof() || c.r < 0 || c.r > 1 ||
      c.g < 0 || c.g > 1 || c.b < 0 || c.b > 1)
    throw ArgumentError("expected r,g,b in [0, 1], got '" + s + "'", {}, "--color");
  return c;
}

void add_sample_tf(CLI::App& app) {
  auto* sub = app.add_subcommand("sample-tf",
                                 "Generate a TF from samples selected on a slice: KDE HDTF or FastMap + GMM Gaussian TFs");
  struct Args {
    std::string data, out, method = "kde", axis = "z";
    std::optional<std::int64_t> index;
    std::vector<std::string> lassos, wands, remove_lassos, remove_wands;
    std::optional<std::string> attributes, lock, wand_attribute, append, color;
    std::optional<double> keep;
    std::string group_name = "feature";
    int group_id = 0;
    KdeTfParams kde;
    GmmTfParams gmm;
    MagicWandParams wand;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("DATA", a->data, "dataset manifest, folder or volume file")->required();
  sub->add_option("--axis", a->axis, "slice axis (x, y, z, inline, crossline, time)")->capture_default_str();
  sub->add_option("--index", a->index, "slice index (default: the middle slice)");
  sub->add_option("--lasso", a->lassos, "lasso polygon on the slice \"x,y x,y ...\" (repeatable: added)");
  sub->add_option("--wand", a->wands, "magic-wand brush stroke \"x,y x,y ...\" (repeatable: added)");
  sub->add_option("--remove-lasso", a->remove_lassos, "lasso whose pixels are taken away (repeatable)");
  sub->add_option("--remove-wand", a->remove_wands, "wand stroke whose selection is taken away (repeatable)");
  sub->add_option("--method", a->method, "kde (HDTF, §4.3.2) or gmm (FastMap + GMM, §4.3.3)")
      ->check(CLI::IsMember({"kde", "gmm"}))
      ->capture_default_str();
  sub->add_option("--attributes", a->attributes, "attributes in axis order, comma-separated (default: all)");
  sub->add_option("--lock", a->lock,
                  "kde: attributes locked (context only, §4.6.2); gmm: left out of the FastMap. 'auto': those the "
                  "selection does not stand out in from the rest of the slice (histogram overlap > 0.5)");
  sub->add_option("--threshold", a->kde.threshold, "kde: density threshold on the normalised KDE")->capture_default_str();
  sub->add_option("--keep", a->keep,
                  "kde: instead of --threshold, the largest threshold whose TF keeps this share of the selected "
                  "samples, in (0, 1]")
      ->excludes("--threshold");
  sub->add_option("--bins", a->kde.bins, "bins per attribute (B)")->capture_default_str();
  sub->add_option("--bandwidth-factor", a->kde.factor, "kde: Silverman factor h of eq. 4.5 (0: 1.06 n^-1/5)")
      ->capture_default_str();
  sub->add_option("--k", a->gmm.gmm.k, "gmm: Gaussian components")->capture_default_str();
  sub->add_option("--seed", a->gmm.gmm.seed, "gmm: seed of k-means' random initial means")->capture_default_str();
  sub->add_option("--cutoff", a->gmm.cutoff, "gmm: Mahalanobis radius of the Gaussian widgets")->capture_default_str();
  sub->add_option("--wand-attribute", a->wand_attribute, "attribute the wand diffuses on (default: the context attribute)");
  sub->add_option("--wand-K", a->wand.K, "wand conductivity constant K (8-bit scale)")->capture_default_str();
  sub->add_option("--wand-iterations", a->wand.iterations, "wand diffusion iterations T")->capture_default_str();
  sub->add_option("--brush", a->wand.brush_radius, "wand brush radius (pixels)")->capture_default_str();
  sub->add_option("--wand-threshold", a->wand.threshold, "wand: selected where the seed density exceeds this")
      ->capture_default_str();
  sub->add_option("--group-name", a->group_name, "kde: name of the group")->capture_default_str();
  sub->add_option("--group-id", a->group_id, "kde: group id (default: the next free one)")->check(CLI::Range(1, 65535));
  sub->add_option("--color", a->color, "kde: group colour r,g,b in [0, 1]");
  sub->add_option("--append", a->append, "kde: add the group to this HDTF file (same attributes) instead of a new TF");
  sub->add_option("--out", a->out, "TF file to write (JSON)")->required();
  sub->add_flag("--quiet", a->quiet, "no summary");
  sub->callback([a] {
    const Dataset d = io::open_dataset(a->data);
    const MultiVolume& mv = d.attributes;
    const Axis axis = parse_axis(a->axis);
    const std::int64_t index = a->index.value_or(slice_count(mv.grid(), axis) / 2);
    if (index < 0 || index >= slice_count(mv.grid(), axis))
      throw ArgumentError("slice " + std::to_string(index) + " is out of range", {}, "--index");
    if (a->lassos.empty() && a->wands.empty()) throw ArgumentError("give at least one --lasso or --wand", {}, "--lasso");
    const auto shape = slice_shape(mv.grid(), axis);
    const std::string wand_attr = a->wand_attribute.value_or(mv.at(mv.context_index()).name);
    const Attribute& wa = mv[wand_attr];
    const Image<float> wand_slice =
        a->wands.empty() && a->remove_wands.empty() ? Image<float>() : extract_slice<float>(wa.volume->view(), axis, index);

    Image<std::uint8_t> selection;
    bool first = true;
    auto apply = [&](const Image<std::uint8_t>& region, bool remove) {
      combine_selection(selection, region, remove ? SelectionMode::remove : first ? SelectionMode::replace : SelectionMode::add);
      if (!remove) first = false;
    };
    for (const auto& l : a->lassos) apply(lasso_selection(to_points(parse_anchors(l)), shape[0], shape[1]), false);
    for (const auto& w : a->wands) apply(magic_wand(wand_slice, wa.range, parse_anchors(w), a->wand), false);
    for (const auto& l : a->remove_lassos) apply(lasso_selection(to_points(parse_anchors(l)), shape[0], shape[1]), true);
    for (const auto& w : a->remove_wands) apply(magic_wand(wand_slice, wa.range, parse_anchors(w), a->wand), true);

    std::vector<std::string> attrs = a->attributes ? split_list(*a->attributes, "--attributes") : mv.names();
    std::vector<std::string> locked;
    if (a->lock == "auto") {
      for (const auto& s : suggest_locked_axes(mv, axis, index, selection, attrs)) {
        if (s.locked) locked.push_back(s.attribute);
        if (!a->quiet) std::printf("%-16s overlap %.2f%s\n", s.attribute.c_str(), s.overlap, s.locked ? "  locked" : "");
      }
    } else if (a->lock) {
      locked = split_list(*a->lock, "--lock");
    }
    for (const auto& l : locked)
      if (std::find(attrs.begin(), attrs.end(), l) == attrs.end())
        throw ArgumentError("'" + l + "' is not among the TF's attributes", {}, "--lock");
    if (a->method == "gmm")
      for (const auto& l : locked) attrs.erase(std::find(attrs.begin(), attrs.end(), l));
    const SampleSet samples = query_samples(mv, axis, index, selection, attrs);

    TransferFunction tf;
    if (a->keep && a->method != "kde") throw ArgumentError("sets the KDE threshold: use it with --method kde", {}, "--keep");
    if (a->method == "kde") {
      if (a->append) {
        tf = read_tf(*a->append);
        if (!std::holds_alternative<HighDimensionalTF>(tf.kind))
          throw ArgumentError("not an HDTF", *a->append, "kind");
        a->kde.bins = tf.bins;
      } else {
        tf.name = "kde";
        tf.bins = a->kde.bins;
        HighDimensionalTF hd;
        hd.axes = hdtf_axes(samples);
        lock_named_axes(hd.axes, locked);
        tf.kind = hd;
      }
      auto& hd = std::get<HighDimensionalTF>(tf.kind);
      Label id = static_cast<Label>(a->group_id);
      if (id == 0) {
        id = 1;
        for (const auto& g : hd.groups) id = std::max<Label>(id, static_cast<Label>(g.info.id + 1));
      }
      if (a->keep) {
        a->kde.threshold = kde_threshold_keeping(samples, hd.axes, *a->keep, a->kde);
        if (!a->quiet) std::printf("threshold %.4f keeps %g of the samples\n", a->kde.threshold, *a->keep);
      }
      TfGroup info{id, a->group_name, {}};
      if (a->color) {
        info.color = parse_color(*a->color);
      } else {
        const auto c = default_label_color(id);
        info.color = {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f};
      }
      add_kde_group(tf, samples, info, a->kde);
    } else {
      a->gmm.bins = a->kde.bins;
      const GmmTf g = gmm_transfer_function(samples, a->gmm);
      tf = g.tf;
      if (!a->quiet)
        std::printf("GMM: %zu components, mean log-likelihood %.4f after %d EM iterations%s\n",
                    g.mixture.components.size(), g.mixture.mean_log_likelihood, g.mixture.iterations,
                    g.mixture.converged ? "" : " (not converged)");
    }
    write_tf(a->out, tf);
    if (!a->quiet)
      std::printf("%zu samples on slice %lld along %s -> %s TF with %zu group(s), classifying %.0f%% of them -> %s\n",
                  samples.count(), static_cast<long long>(index), std::string(axis_name(axis)).c_str(),
                  kind_name(tf.kind), tf_groups(tf).size(), 100 * selection_coverage(tf, samples), a->out.c_str());
  });
}

const bool registered = register_command(64, add_sample_tf);
}  // namespace

}  // namespace mvtf::cli
