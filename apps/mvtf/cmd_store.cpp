// `mvtf store build|info|query`: the bricked multiresolution Zarr store of §6 (large
// volumes): build it from a file with bounded memory, describe it, query it with 2D
// polygon TF widgets through its per-brick GMMs.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.hpp"
#include "load.hpp"
#include "mvtf/store/build.hpp"
#include "mvtf/io/image.hpp"
#include "mvtf/render/raycaster.hpp"
#include "mvtf/store/progressive.hpp"
#include "mvtf/store/query.hpp"
#include "mvtf/store/store_source.hpp"
#include "mvtf/tf/tf_json.hpp"

namespace mvtf::cli {

namespace {

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

nlohmann::json describe(const store::Store& s) {
  const auto& i = s.info();
  nlohmann::json j = i.to_json();
  std::uint64_t bytes = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(s.root()))
    if (e.is_regular_file()) bytes += e.file_size();
  j["stored_bytes"] = bytes;
  j["voxels"] = i.grid.voxel_count();
  j["bricks_level0"] = i.brick_count(0);
  return j;
}

void add_build(CLI::App& store) {
  auto* sub = store.add_subcommand("build", "Build a store from a volume file, streaming with bounded memory");
  struct Args {
    std::string input, out, chunk = "64", codec = "blosc", memory = "2G";
    int levels = 0, gmm = 3, gmm_bins = 32, threads = 0;
    std::vector<std::string> derive;
    bool quiet = false, json = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("INPUT", a->input, "NRRD (.nrrd/.nhdr), raw (.raw + .json sidecar), SEG-Y or a dataset manifest")
      ->required();
  sub->add_option("--out", a->out, "the store folder (S.zarr); an unfinished build there is resumed")->required();
  sub->add_option("--chunk", a->chunk, "brick (chunk) size: N or X,Y,Z (default 64)");
  sub->add_option("--codec", a->codec, "blosc (lz4, default), blosc-zstd, zstd or none; optional :LEVEL");
  sub->add_option("--memory", a->memory, "peak memory budget of the whole process, e.g. 512M, 4G (default 2G)");
  sub->add_option("--levels", a->levels, "pyramid levels (default: until one brick holds the level)");
  sub->add_option("--gmm", a->gmm, "Gaussians per adjacent attribute pair per brick (default 3; 0: none)");
  sub->add_option("--gmm-bins", a->gmm_bins, "joint-histogram bins the GMMs are fitted to (default 32)");
  sub->add_option("--threads", a->threads, "worker threads (default: all cores)");
  sub->add_option("--derive", a->derive,
                  "ATTR or NAME=ATTR: add the gradient magnitude of ATTR (computed per box with a halo); repeatable");
  sub->add_flag("--quiet", a->quiet, "no progress");
  sub->add_flag("--json", a->json, "print the report as JSON");
  sub->callback([a] {
    store::BuildOptions o;
    o.chunk = parse_extent(a->chunk, "--chunk");
    o.codec = store::parse_codec(a->codec);
    o.memory_budget = parse_bytes(a->memory, "--memory");
    o.levels = a->levels;
    o.gmm_components = a->gmm;
    o.gmm_bins = a->gmm_bins;
    o.threads = a->threads;
    o.progress = progress_bar(a->quiet);
    const auto t0 = std::chrono::steady_clock::now();
    std::shared_ptr<const store::VolumeSource> source = store::open_source(a->input, a->out + ".scratch");
    if (!a->derive.empty()) {
      std::vector<store::Derivation> d;
      for (const auto& t : a->derive) d.push_back(store::parse_derivation(t, *source));
      source = store::derived_source(source, std::move(d));
    }
    const store::BuildReport r = store::build_store(*source, a->out, o);
    std::error_code ec;
    std::filesystem::remove_all(a->out + ".scratch", ec);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const nlohmann::json j = {{"chunks_written", r.chunks_written},
                              {"chunks_kept", r.chunks_kept},
                              {"source_bytes", r.source_bytes},
                              {"seconds", seconds},
                              {"mb_per_s", static_cast<double>(r.source_bytes) / 1e6 / seconds},
                              {"box_chunks", r.box_chunks},
                              {"peak_rss_mib", peak_rss_mib()}};
    if (a->json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("%s: %llu chunks written, %llu kept; %.1f MB in %.2f s (%.0f MB/s); peak memory %.0f MiB\n",
                  a->out.c_str(), static_cast<unsigned long long>(r.chunks_written),
                  static_cast<unsigned long long>(r.chunks_kept), static_cast<double>(r.source_bytes) / 1e6, seconds,
                  static_cast<double>(r.source_bytes) / 1e6 / seconds, peak_rss_mib());
    }
  });
}

void add_store_info(CLI::App& store) {
  auto* sub = store.add_subcommand("info", "Describe a store: grid, attributes, levels, bricks, GMMs, size");
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto checksum = std::make_shared<bool>(false);
  sub->add_option("STORE", *path, "the store folder")->required();
  sub->add_flag("--json", *json, "print JSON");
  sub->add_flag("--checksum", *checksum, "print only the store's checksum (FNV-1a of every file; MPI vs serial)");
  sub->callback([=] {
    if (*checksum) {
      std::printf("%016llx\n", static_cast<unsigned long long>(store::store_checksum(*path)));
      return;
    }
    const store::Store s(*path, true);
    const nlohmann::json j = describe(s);
    if (*json) {
      std::cout << j.dump(2) << "\n";
      return;
    }
    const auto& i = s.info();
    std::printf("%s: %s%s\n", path->c_str(), i.grid.describe().c_str(), i.complete ? "" : "  (build unfinished)");
    std::printf("chunks %lldx%lldx%lld, codec %s, %d levels, %lld bricks at level 0, %.1f MB stored\n",
                static_cast<long long>(i.chunk[0]), static_cast<long long>(i.chunk[1]),
                static_cast<long long>(i.chunk[2]), store::codec_name(i.codec).c_str(), i.levels,
                static_cast<long long>(i.brick_count(0)), j["stored_bytes"].get<double>() / 1e6);
    for (std::size_t k = 0; k < i.attributes.size(); ++k)
      std::printf("  %-16s [%g, %g]\n", i.attributes[k].c_str(), i.ranges[k].min, i.ranges[k].max);
    if (i.gmm_components) std::printf("GMMs: %d per adjacent pair per brick\n", i.gmm_components);
  });
}

// "X:x1,y1 x2,y2 x3,y3 ...": a polygon over the pair (X, next attribute), X by name or index.
store::PairQuery parse_polygon(const std::string& text, const store::StoreInfo& info) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos) throw ArgumentError("expected ATTRIBUTE:x,y x,y x,y ...", {}, "--polygon");
  const std::string attr = text.substr(0, colon);
  std::size_t pair = info.attributes.size();
  for (std::size_t i = 0; i < info.attributes.size(); ++i)
    if (info.attributes[i] == attr) pair = i;
  if (pair == info.attributes.size()) {
    try {
      pair = static_cast<std::size_t>(std::stoul(attr));
    } catch (const std::exception&) {
      throw ArgumentError("no attribute '" + attr + "'", {}, "--polygon");
    }
  }
  std::vector<store::Vec2> pts;
  std::stringstream ss(text.substr(colon + 1));
  std::string xy;
  while (ss >> xy) {
    const auto comma = xy.find(',');
    if (comma == std::string::npos) throw ArgumentError("vertex '" + xy + "' is not x,y", {}, "--polygon");
    try {
      pts.push_back({std::stod(xy.substr(0, comma)), std::stod(xy.substr(comma + 1))});
    } catch (const std::exception&) {
      throw ArgumentError("vertex '" + xy + "' is not x,y", {}, "--polygon");
    }
  }
  if (pts.size() < 3) throw ArgumentError("a polygon needs 3 vertices", {}, "--polygon");
  store::PairQuery q;
  q.pair = pair;
  q.polygons.emplace_back(std::move(pts));
  return q;
}

// The first group of an HDTF (or of a visibility TF, §6.1.2) whose axes are the store's
// attributes in order: its pair maps' widgets as polygons.
std::vector<store::PairQuery> tf_queries(const TransferFunction& tf, const store::StoreInfo& info,
                                         const std::string& file) {
  const HighDimensionalTF* hd = std::get_if<HighDimensionalTF>(&tf.kind);
  if (const auto* va = std::get_if<VisibilityAppearanceTF>(&tf.kind)) hd = &va->visibility;
  if (!hd) throw ArgumentError("the query takes an hdtf or visibility_appearance TF", file, "kind");
  if (hd->axes.size() != info.attributes.size())
    throw ArgumentError("the TF's axes must be the store's attributes in order", file, "axes");
  for (std::size_t i = 0; i < hd->axes.size(); ++i)
    if (hd->axes[i].attribute.name != info.attributes[i])
      throw ArgumentError("axis " + std::to_string(i) + " is '" + hd->axes[i].attribute.name + "', the store's is '" +
                              info.attributes[i] + "'",
                          file, "axes");
  if (hd->groups.empty()) throw ArgumentError("the TF has no group", file, "groups");
  std::vector<store::PairQuery> out;
  const auto& g = hd->groups.front();
  for (std::size_t p = 0; p < g.pairs.size(); ++p) {
    if (g.pairs[p].all || g.pairs[p].widgets.empty()) continue;
    store::PairQuery q;
    q.pair = p;
    for (const auto& w : g.pairs[p].widgets) q.polygons.emplace_back(store::widget_polygon(w));
    out.push_back(std::move(q));
  }
  return out;
}

void add_query(CLI::App& store) {
  auto* sub = store.add_subcommand(
      "query", "Select bricks by their GMMs against 2D polygon widgets (§6.2), then exact histograms and PCP");
  struct Args {
    std::string store, tf, pcp;
    std::vector<std::string> polygons;
    double k = 3;
    int bins = 256;
    bool missed = false, json = false, quiet = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("STORE", a->store, "the store folder")->required();
  sub->add_option("--polygon", a->polygons,
                  "ATTR:x,y x,y x,y ... a polygon over (ATTR, the next attribute); repeat for more (AND over pairs)");
  sub->add_option("--tf", a->tf, "an hdtf / visibility_appearance TF JSON over the store's attributes (group 1)");
  sub->add_option("--k", a->k, "ellipse level in standard deviations (default 3)");
  sub->add_option("--bins", a->bins, "histogram bins (default 256)");
  sub->add_option("--pcp", a->pcp, "write the PCP of the selection (JSON)");
  sub->add_flag("--missed", a->missed, "also scan the unselected bricks: report the missed-voxel fraction");
  sub->add_flag("--json", a->json, "print JSON");
  sub->add_flag("--quiet", a->quiet, "no progress");
  sub->callback([a] {
    const store::Store s(a->store);
    std::vector<store::PairQuery> q;
    for (const auto& p : a->polygons) q.push_back(parse_polygon(p, s.info()));
    if (!a->tf.empty())
      for (auto& e : tf_queries(read_tf(a->tf), s.info(), a->tf)) q.push_back(std::move(e));
    if (q.empty()) throw ArgumentError("give --polygon or --tf", {}, "--polygon");
    store::QueryOptions o;
    o.k_sigma = a->k;
    o.bins = a->bins;
    o.measure_missed = a->missed;
    o.progress = progress_bar(a->quiet || a->json);
    const store::QueryResult r = store::query_store(s, q, o);
    if (!a->pcp.empty()) {
      std::ofstream f(a->pcp);
      if (!f) throw IoError("cannot create", a->pcp);
      f << pcp_to_json(r.pcp).dump() << "\n";
    }
    nlohmann::json j = {{"bricks_selected", r.bricks.size()}, {"bricks_total", r.brick_total},
                        {"select_ms", r.select_ms},           {"exact_ms", r.exact_ms},
                        {"voxels_scanned", r.voxels_scanned}, {"matched", r.matched}};
    if (a->missed) {
      j["matched_elsewhere"] = r.matched_elsewhere;
      j["missed_fraction"] = r.missed_fraction;
    }
    if (a->json) {
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::printf("%zu of %lld bricks selected in %.2f ms; %llu of %llu voxels there match (exact pass %.1f ms)\n",
                r.bricks.size(), static_cast<long long>(r.brick_total), r.select_ms,
                static_cast<unsigned long long>(r.matched), static_cast<unsigned long long>(r.voxels_scanned),
                r.exact_ms);
    if (a->missed)
      std::printf("missed: %llu matching voxels in unselected bricks (fraction %.5f)\n",
                  static_cast<unsigned long long>(r.matched_elsewhere), r.missed_fraction);
  });
}

void add_store(CLI::App& app) {
  auto* sub = app.add_subcommand("store", "Large volumes: bricked multiresolution Zarr stores (build, info, query)");
  sub->require_subcommand(1);
  add_build(*sub);
  add_store_info(*sub);
  add_query(*sub);
}

const bool registered = register_command(90, add_store);
}  // namespace

}  // namespace mvtf::cli
