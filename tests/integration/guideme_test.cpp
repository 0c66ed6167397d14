// GuideME on the synthetic datasets with ground truth, through the evaluation harness
// (anchors placed on the truth contour, src/mvtf/guideme/evaluate.hpp), and the `mvtf`
// subcommands end to end. All parameters are the reference's defaults.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "mvtf/guideme/evaluate.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/io/image.hpp"
#include "mvtf/render/camera.hpp"
#include "mvtf_cli.hpp"
#include "mvtf/synth/synth.hpp"

using namespace mvtf;
using namespace mvtf::guideme;

namespace {

const Dataset& tumor() {
  static const Dataset d = synth::make_dataset("tumor", {});
  return d;
}
const Dataset& seismic() {
  static const Dataset d = synth::make_dataset("seismic", {});
  return d;
}

struct Case {
  const char* name;
  std::vector<Label> ids;
  Axis axis;
  std::vector<std::string> boundary;
  std::vector<std::string> attributes;  // empty: all
};

// On the slice with the most truth voxels; by default 12 clicks, seed 1, the default
// method (the evidence tuning with leak control).
EvalResult run(const Dataset& d, const Case& c, const GuideMeParams& params = {}, const AnchorPlacement& placement = {}) {
  GuideMeInput in;
  in.axis = c.axis;
  in.index = largest_label_slice(*d.labels, c.ids, c.axis);
  in.boundary = c.boundary;
  in.attributes = c.attributes;
  const EvalResult e = evaluate_guideme(d.attributes, *d.labels, c.ids, in, placement, params);
  std::printf("[ guideme ] %-12s axis %s index %3lld: dice %.4f, %d clicks (seed %llu), %d iterations, tuning %.1f "
              "ms, classify %.1f ms, components %.1f ms\n",
              c.name, std::string(axis_name(c.axis)).c_str(), static_cast<long long>(in.index), e.dice(),
              e.clicks(), static_cast<unsigned long long>(placement.seed), e.run.tuning.iterations(),
              e.run.times.tuning, e.run.times.classify, e.run.times.components);
  return e;
}

// The dissertation's method exactly (--reference).
GuideMeParams reference() {
  GuideMeParams p;
  p.reference = true;
  return p;
}

// The reference with the two tuning options beyond it (TuningParams), at `depth`.
GuideMeParams full_scan(int depth) {
  GuideMeParams p = reference();
  p.tuning.full_scan = true;
  p.tuning.depth = depth;
  return p;
}

}  // namespace

// The issue's targets on the 4-channel tumour phantom (160x216x176): tumour core (enhancing
// rim + necrosis, boundary from T1c) >= 0.85, edema (boundary from FLAIR) >= 0.80, with at
// most 12 anchors — on a slice along each axis.
TEST(GuideMeTumor, Core_DiceAtLeast085OnEveryAxis) {
  for (Axis axis : {Axis::X, Axis::Y, Axis::Z}) {
    const EvalResult e = run(tumor(), {"core", {8, 9}, axis, {"T1c"}, {}});
    EXPECT_LE(e.clicks(), 12);
    EXPECT_GE(e.dice(), 0.85) << axis_name(axis);
  }
}

TEST(GuideMeTumor, Edema_DiceAtLeast080OnEveryAxis) {
  for (Axis axis : {Axis::X, Axis::Y, Axis::Z}) {
    const EvalResult e = run(tumor(), {"edema", {7}, axis, {"FLAIR"}, {}});
    EXPECT_LE(e.clicks(), 12);
    EXPECT_GE(e.dice(), 0.80) << axis_name(axis);
  }
}

TEST(GuideMeTumor, FewerClicks_SameLasso) {
  // The live-wire snaps to the tumour's edges, so 4 clicks do as well as 12.
  GuideMeInput in;
  in.axis = Axis::Z;
  in.index = largest_label_slice(*tumor().labels, {8, 9}, Axis::Z);
  in.boundary = {"T1c"};
  AnchorPlacement p;
  p.count = 4;
  const EvalResult e = evaluate_guideme(tumor().attributes, *tumor().labels, {8, 9}, in, p);
  EXPECT_EQ(e.clicks(), 4);
  EXPECT_GE(e.dice(), 0.85);
}

// Beyond the reference (TuningParams::full_scan, depth): on other seeds of the phantom the
// edema's lasso slice can cross the core and graze a ventricle or the cortex, whose pixels
// stretch f0 towards CSF and grey-matter values; the greedy rule cannot drop them (each
// first drop only costs lasso pixels), and the component spreads through the grey matter on
// other slices, where R on the lasso's slice does not see it. Seeds 1-8 along each axis: 5
// of the 24 edema runs at 0.53-0.68 with the reference's tuning, all >= 0.899 with the full
// scan judged on 16 slices either side (the core: 0.89-0.96). One failing run per axis here.
// The default method (the lasso's evidence, leak control) reaches 0.926-0.928 on them.
TEST(GuideMeTumor, Edema_OtherSeeds_FullScanWithDepthRecovers) {
  for (const auto& [seed, axis] :
       std::vector<std::pair<std::uint64_t, Axis>>{{2, Axis::Z}, {3, Axis::Y}, {6, Axis::X}}) {
    synth::SynthOptions o;
    o.seed = seed;
    const Dataset d = synth::make_dataset("tumor", o);
    const Case edema{"edema", {7}, axis, {"FLAIR"}, {}};
    const double greedy = run(d, edema, reference()).dice();
    const EvalResult e = run(d, edema, full_scan(16));
    EXPECT_GE(e.dice(), 0.89) << seed;  // 0.899, 0.931, 0.937
    EXPECT_GT(e.dice() - greedy, 0.2) << seed;  // from 0.594, 0.527, 0.571
    EXPECT_GE(run(d, edema).dice(), 0.92) << seed;  // the default: 0.926, 0.928, 0.927
  }
}

// The real tumour cases' failure, reproduced at their size (240 x 240 x 155, the judge's two
// channels FLAIR and T1c, 12 clicks on the truth's outline without snapping): the
// reference's whole tumour is the whole brain (0.092, 1.73 M voxels, 19 % of the volume),
// and its sanity check says so; the default finds the tumour (0.981), without a warning.
TEST(GuideMeTumor, BratsSized_WholeTumour_ReferenceTakesTheBrainAndWarns) {
  synth::SynthOptions o;
  o.size = {240, 240, 155};
  const Dataset d = synth::make_dataset("tumor", o);
  AnchorPlacement stand_in;
  stand_in.snap_radius = 0;
  const Case whole{"whole", {7, 8, 9}, Axis::Z, {"FLAIR"}, {"FLAIR", "T1c"}};
  const EvalResult ref = run(d, whole, reference(), stand_in);
  EXPECT_LT(ref.dice(), 0.2);
  EXPECT_GT(ref.run.extraction.voxels, 1'000'000);
  ASSERT_FALSE(ref.run.warnings.empty());
  EXPECT_NE(ref.run.warnings[0].find("times the volume its lasso suggests"), std::string::npos) << ref.run.warnings[0];
  const EvalResult e = run(d, whole, {}, stand_in);
  EXPECT_GE(e.dice(), 0.95);
  EXPECT_TRUE(e.run.warnings.empty());
  const Case core{"core", {8, 9}, Axis::Z, {"T1c"}, {"FLAIR", "T1c"}};
  EXPECT_GE(run(d, core, {}, stand_in).dice(), 0.95);  // 0.979; the reference 0.962
}

// `synth brats` (the head as the challenges prepare theirs: skull-stripped, z-scored, the
// tumour at the brain's edge, CSF-like necrosis, periventricular FLAIR hyperintensity), FLAIR
// and T1c, the stand-in's clicks: the reference takes the whole volume for both features
// (its zero background is the brain's mean); the default finds the whole tumour, and the
// core after its retry with the rest of the slice as evidence (the first TF, "not as
// bright as edema", is the whole brain, and its sanity checks say so). Seeds 1-3: whole
// 0.968, 0.942, 0.964; core 0.979, 0.715, 0.780 (the necrosis of seeds 2 and 3 opens onto the
// stripped background on its slice, so no hole closes around it).
TEST(GuideMeTumor, SynthBrats_EdgeTumourAndCsfLikeNecrosis_DefaultHoldsReferenceFails) {
  const Dataset d = synth::make_dataset("brats", {});
  AnchorPlacement stand_in;
  stand_in.snap_radius = 0;
  const Case whole{"whole", {7, 8, 9}, Axis::Z, {"FLAIR"}, {"FLAIR", "T1c"}};
  const Case core{"core", {8, 9}, Axis::Z, {"T1c"}, {"FLAIR", "T1c"}};
  EXPECT_LT(run(d, whole, reference(), stand_in).dice(), 0.1);
  EXPECT_LT(run(d, core, reference(), stand_in).dice(), 0.1);
  const EvalResult w = run(d, whole, {}, stand_in);
  EXPECT_GE(w.dice(), 0.95);
  EXPECT_TRUE(w.run.warnings.empty());
  const EvalResult c = run(d, core, {}, stand_in);
  EXPECT_GE(c.dice(), 0.95);
  EXPECT_TRUE(c.run.retuned);
  EXPECT_TRUE(c.run.warnings.empty());
}

// The seismic targets of the issue (channel and salt dome >= 0.85) are NOT reached from
// the time-slice lasso alone; these tests pin what the method reaches with the
// reference's method (0.829, 0.849) and the default (0.803, 0.845), so that a regression shows (both pass after §5.4's fine
// tuning, below). Why the gap (docs/guideme.md): R is computed on the lasso's slice, and the errors
// lie off it — the channel's false positives in the wavelet's side lobes above and below
// the sand, the salt's misses in its crest above the time slice. The TF family is not the
// limit: a search over the same binary AND TFs that sees the 3D truth
// (bench/analysis/tf_oracle.py) reaches 0.918 and 0.867. On vertical sections the lasso
// must hold the crest and the TF then spans nearly every value (Dice < 0.1); time slices
// (a user's better choice here) give the numbers below.
TEST(GuideMeSeismic, Channel_TimeSlice_PinsReachedDice) {
  const Case channel{"channel", {1}, Axis::Z, {"inst_amplitude"}, {}};
  EXPECT_GE(run(seismic(), channel, reference()).dice(), 0.82);  // 0.829
  EXPECT_GE(run(seismic(), channel).dice(), 0.80);                // 0.803
}

TEST(GuideMeSeismic, SaltDome_TimeSlice_PinsReachedDice) {
  const Case salt{"salt dome", {2}, Axis::Z, {"semblance"}, {}};
  EXPECT_GE(run(seismic(), salt, reference()).dice(), 0.83);  // 0.849; 0.815 before the Hilbert transform padded its traces
  EXPECT_GE(run(seismic(), salt).dice(), 0.84);               // 0.845
}

// The full scan on the seismic features, over anchor seeds 1-8 (12 clicks): the channel
// 0.843-0.886 (seven of eight >= 0.85), the salt 0.849-0.862 (four of eight); the greedy
// rule gives 0.829 and 0.849 for every seed. Not the issue's line (seed 1 stays below, and
// more clicks make the channel less stable, not more): pinned so that a change shows.
TEST(GuideMeSeismic, FullScan_OverAnchorSeeds) {
  std::vector<double> channel, salt;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    AnchorPlacement p;
    p.seed = seed;
    channel.push_back(run(seismic(), {"channel", {1}, Axis::Z, {"inst_amplitude"}, {}}, full_scan(0), p).dice());
    salt.push_back(run(seismic(), {"salt dome", {2}, Axis::Z, {"semblance"}, {}}, full_scan(0), p).dice());
  }
  const auto at_least = [](const std::vector<double>& v, double t) {
    return std::count_if(v.begin(), v.end(), [&](double d) { return d >= t; });
  };
  EXPECT_GE(*std::min_element(channel.begin(), channel.end()), 0.84);
  EXPECT_GE(at_least(channel, 0.85), 7);
  EXPECT_GE(*std::min_element(salt.begin(), salt.end()), 0.845);
  EXPECT_GE(at_least(salt, 0.85), 4);
}

// The whole workflow of Figure 5.1, with the spatial fine tuning of §5.4 that the
// reference applied to its MRI features: seen from above, the salt's component spreads
// into the layers around the dome (with the default method 10 k of its 12 k false positives
// lie outside the dome's footprint), and a 12-click keep lasso around the dome's outline
// removes them. It cannot add the crest the TF missed.
TEST(GuideMeSeismic, SaltDome_RefinedFromAbove_DiceAtLeast085) {
  EvalResult e = run(seismic(), {"salt dome", {2}, Axis::Z, {"semblance"}, {}});
  const auto camera = render::Camera::framing(seismic().attributes.grid(), 0, 89.9, render::ProjectionKind::orthographic)
                          .screen_projection(512, 512);
  const ScreenRefinement r = refine_against_truth(e.run.feature, *seismic().labels, {2}, camera, {});
  std::printf("[ guideme ] salt dome refined from above: dice %.4f -> %.4f, %zu clicks, %lld voxels removed\n",
              e.dice(), r.dice(), r.polygon.size(), static_cast<long long>(r.removed));
  EXPECT_EQ(r.polygon.size(), 12u);
  EXPECT_EQ(r.confusion.tp + r.confusion.fp + r.removed, e.confusion.tp + e.confusion.fp);
  EXPECT_LT(r.confusion.fp, e.confusion.fp / 5);  // 12.1 k -> 2.2 k
  EXPECT_GE(r.dice(), 0.85);  // 0.897 (the reference: 0.888)
}

// The channel's false positives lie in the wavelet's side lobes above and below the sand,
// in its own columns, so only a view from the side separates them, and only in index
// geometry (`--geometry index`, unit voxels): in the survey's metres x milliseconds the box
// is 6.25 times flatter than its samples and the sand a band two pixels thick. There a
// keep lasso on the sand's outline takes the lobes off; the band winds with the folds,
// so it takes 48 clicks (24 give 0.836-0.849), like a free-hand lasso on the 3D view.
// Over anchor seeds 1-8 (the slice's 12 clicks and the lasso's 48): 0.859-0.866.
TEST(GuideMeSeismic, Channel_RefinedFromTheSideInIndexGeometry_DiceAtLeast085) {
  const Grid& grid = seismic().attributes.grid();
  const Grid display = render::display_grid(grid, render::Geometry::index);
  const auto camera = render::Camera::framing(display, 90, 0, render::ProjectionKind::orthographic)
                          .screen_projection(512, 512, render::world_to_display(grid, display));
  for (std::uint64_t seed : {1, 4, 7}) {
    AnchorPlacement p;
    p.seed = seed;
    EvalResult e = run(seismic(), {"channel", {1}, Axis::Z, {"inst_amplitude"}, {}}, {}, p);
    p.count = 48;
    const ScreenRefinement r = refine_against_truth(e.run.feature, *seismic().labels, {1}, camera, p);
    std::printf("[ guideme ] channel refined from the side (index geometry): dice %.4f -> %.4f, %zu clicks, fp "
                "%lld -> %lld, fn %lld -> %lld\n",
                e.dice(), r.dice(), r.polygon.size(), static_cast<long long>(e.confusion.fp),
                static_cast<long long>(r.confusion.fp), static_cast<long long>(e.confusion.fn),
                static_cast<long long>(r.confusion.fn));
    EXPECT_EQ(r.polygon.size(), 48u);
    EXPECT_LT(r.confusion.fp, e.confusion.fp * 2 / 3) << seed;  // 1797 -> 440 (seed 1)
    EXPECT_GE(r.dice(), 0.85) << seed;  // 0.908, 0.899, ... (from 0.803, 0.785; the reference: 0.864, 0.860, 0.859)
  }
  // In the physical geometry the same lasso cannot follow the band.
  const auto flat = render::Camera::framing(grid, 90, 0, render::ProjectionKind::orthographic).screen_projection(512, 512);
  EvalResult e = run(seismic(), {"channel", {1}, Axis::Z, {"inst_amplitude"}, {}});
  AnchorPlacement p;
  p.count = 48;
  EXPECT_LT(refine_against_truth(e.run.feature, *seismic().labels, {1}, flat, p).dice(), e.dice());
}

// Real data (scripts/fetch-data): ITK's T1 MRI of a head, against the brain of ITK's
// k-means segmentation that comes with it (classes 4-6: one 26-connected body of 128 k
// voxels). With one attribute the binary TF is a T1 interval, and the scalp and face have
// the brain's T1. The reference's tuning keeps f0's span (z: [29, 121]) and its component
// runs on from the brain's surface into them (73 k false positives on the z slice's run),
// which a keep lasso from the side must take off (0.859-0.870). The default method's band
// outside the lasso holds the dark tissue between brain and scalp, so the interval starts
// above it, and the opening cuts the necks that remain: 0.926-0.944 from the one lasso.
TEST(GuideMeRealData, ItkT1_Brain_OneLassoWithTheDefaults) {
  const std::filesystem::path dir = std::filesystem::path(MVTF_DATA_DIR) / "real" / "itk-kmeans-t1";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << dir.string() << " is absent: run scripts/fetch-data";
  const Dataset d = io::open_dataset((dir / "manifest.json").string());
  for (Axis axis : {Axis::X, Axis::Y, Axis::Z}) {
    const Case brain{"brain", {4, 5, 6}, axis, {"T1"}, {}};
    EXPECT_GE(run(d, brain).dice(), 0.90) << axis_name(axis);  // 0.941, 0.926, 0.944
    EvalResult e = run(d, brain, reference());
    EXPECT_GE(e.dice(), 0.75) << axis_name(axis);  // 0.755-0.772
    EXPECT_LT(e.dice(), 0.80) << axis_name(axis);
    const auto camera = render::Camera::framing(d.attributes.grid(), 90, 0, render::ProjectionKind::orthographic)
                            .screen_projection(512, 512);
    const ScreenRefinement r = refine_against_truth(e.run.feature, *d.labels, {4, 5, 6}, camera, {});
    std::printf("[ guideme ] brain refined from the side (reference): dice %.4f -> %.4f, %lld voxels removed\n",
                e.dice(), r.dice(), static_cast<long long>(r.removed));
    EXPECT_GE(r.dice(), 0.85) << axis_name(axis);  // 0.859-0.870
  }
}

using mvtf::testing::Cli;
using mvtf::testing::mvtf_cli;

// The 3D view options of `mvtf guideme` and `mvtf refine` lay the volume out and frame it
// as `mvtf render` does: the channel's side lasso from eval-guideme (index geometry),
// given to `mvtf guideme --keep-lasso` with the same anchors and view, refines the same
// feature to the same voxels; and in `mvtf refine`, time down (--up -z) mirrors the view,
// so the upper half of its screen holds what the lower half held with z up.
TEST(GuideMeCli, ScreenLassosOnTheRenderedView_IndexGeometryAndTimeDown) {
  const auto dir = std::filesystem::temp_directory_path() / ("mvtf_guideme_view_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string data = (dir / "seismic").string(), report = (dir / "eval.json").string();
  ASSERT_EQ(mvtf_cli("synth seismic --size 96,96,96 --quiet --out " + data).status, 0);
  const std::string view = " --ortho --azimuth 90 --elevation 0 --viewport 512x512 --geometry index --exaggerate-z 2";
  const Cli eval = mvtf_cli("eval-guideme " + data + " --label channel --axis z --boundary inst_amplitude --refine side "
                            "--refine-clicks 48 --geometry index --exaggerate-z 2 --report " + report);
  ASSERT_EQ(eval.status, 0) << eval.out;
  nlohmann::json j;
  std::ifstream(report) >> j;
  std::string anchors, polygon;
  for (const auto& a : j["anchors"]) anchors += std::to_string(a[0].get<int>()) + "," + std::to_string(a[1].get<int>()) + " ";
  // The keep lasso's points to the pixel: the stand-in's lie on pixel centres (x + 0.5).
  for (const auto& p : j["refine"]["polygon"])
    polygon += std::to_string(static_cast<int>(p[0].get<double>())) + "," +
               std::to_string(static_cast<int>(p[1].get<double>())) + " ";
  const std::string kept = (dir / "kept.nrrd").string(), kreport = (dir / "k.json").string();
  const Cli g = mvtf_cli("guideme " + data + " --axis z --index " + std::to_string(j["index"].get<int>()) +
                         " --boundary inst_amplitude --anchors \"" + anchors + "\" --quiet" + view + " --keep-lasso \"" +
                         polygon + "\" --out " + kept + " --report " + kreport);
  ASSERT_EQ(g.status, 0) << g.out;
  nlohmann::json k;
  std::ifstream(kreport) >> k;
  const auto& c = j["refine"]["confusion"];
  const std::int64_t refined = c["tp"].get<std::int64_t>() + c["fp"].get<std::int64_t>();
  // Half a pixel's shift of the lasso moves a few voxels on its outline, no more.
  EXPECT_NEAR(k["refined_voxels"].get<double>(), static_cast<double>(refined), 0.02 * refined);
  EXPECT_GT(k["refine"][0]["removed"].get<std::int64_t>(), 0);

  const std::string up = (dir / "up.nrrd").string(), down = (dir / "down.nrrd").string();
  const std::string side = " --classes 1 --ortho --azimuth 90 --elevation 0 --viewport 400x300 --geometry index";
  // The channel lies at 28 % of the time axis: in the screen's lower half with z up.
  ASSERT_EQ(mvtf_cli("refine " + kept + side + " --lasso3d \"-1,150 401,150 401,301 -1,301\" --out " + up).status, 0);
  ASSERT_EQ(mvtf_cli("refine " + kept + side + " --up -z --lasso3d \"-1,-1 401,-1 401,150 -1,150\" --out " + down).status,
            0);
  const LabelVolume a = io::read_labels(up), b = io::read_labels(down);
  EXPECT_EQ(a.voxels().values(), b.voxels().values());
  std::int64_t n = 0;
  for (Label v : a.voxels().values()) n += v != 0;
  EXPECT_GT(n, 0);
  std::filesystem::remove_all(dir);
}

// Corrective prompts from the command line: eval-guideme --corrections prints Dice after
// every prompt and logs each; the prompts it made, written as a prompts file, give
// `mvtf guideme --prompts` the same feature; and every bad prompts file gets one clear line.
TEST(GuideMeCli, PromptsFileAndCorrections_SameFeatureAndOneErrorEach) {
  const auto dir = std::filesystem::temp_directory_path() / ("mvtf_prompts_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string data = (dir / "tumor").string();
  ASSERT_EQ(mvtf_cli("synth tumor --size 80,108,88 --quiet --out " + data).status, 0);
  const std::string report = (dir / "eval.json").string();
  const Cli eval = mvtf_cli("eval-guideme " + data + " --label 7,8,9 --boundary FLAIR --no-snap --corrections 2 --report " +
                            report + " --out " + (dir / "eval.nrrd").string());
  ASSERT_EQ(eval.status, 0) << eval.out;
  EXPECT_NE(eval.out.find("dice after 1..3 prompts:"), std::string::npos) << eval.out;
  nlohmann::json j;
  std::ifstream(report) >> j;
  ASSERT_EQ(j["corrections"].size(), 2u) << j.dump();
  ASSERT_EQ(j["dice_after_prompts"].size(), 3u);
  EXPECT_EQ(j["placement"]["snap_radius"], 0);
  EXPECT_GE(j["dice_after_prompts"][2].get<double>(), j["dice_after_prompts"][0].get<double>() - 0.02);

  // A prompts file: eval's anchors as the first include lasso, then an exclude stroke.
  nlohmann::json prompts = {{"boundary", {"FLAIR"}}, {"prompts", nlohmann::json::array()}};
  nlohmann::json first = {{"kind", "include"}, {"shape", "lasso"}, {"axis", "z"}, {"index", j["index"]}, {"points", j["anchors"]}};
  prompts["prompts"].push_back(first);
  prompts["prompts"].push_back({{"kind", "exclude"}, {"shape", "stroke"}, {"axis", "x"}, {"index", 5}, {"points", {{3, 3}, {9, 9}}}, {"radius", 2}});
  const auto file = (dir / "prompts.json").string();
  std::ofstream(file) << prompts.dump();
  const std::string out = (dir / "f.nrrd").string(), greport = (dir / "g.json").string();
  const Cli g = mvtf_cli("guideme " + data + " --prompts " + file + " --quiet --out " + out + " --report " + greport);
  ASSERT_EQ(g.status, 0) << g.out;
  EXPECT_NE(g.out.find("prompt 1 (exclude stroke on x = 5)"), std::string::npos) << g.out;
  nlohmann::json gj;
  std::ifstream(greport) >> gj;
  ASSERT_EQ(gj["prompts"].size(), 2u);
  EXPECT_GT(gj["timing_ms"]["total"].get<double>(), gj["timing_ms"]["first"].get<double>());
  // The first prompt is `--anchors`: the same feature as `mvtf guideme` with those anchors.
  std::string anchors;
  for (const auto& a : j["anchors"]) anchors += std::to_string(a[0].get<int>()) + "," + std::to_string(a[1].get<int>()) + " ";
  const std::string areport = (dir / "a.json").string();
  ASSERT_EQ(mvtf_cli("guideme " + data + " --boundary FLAIR --index " + std::to_string(j["index"].get<int>()) +
                     " --anchors \"" + anchors + "\" --quiet --out " + out + " --report " + areport)
                .status,
            0);
  nlohmann::json aj;
  std::ifstream(areport) >> aj;
  EXPECT_EQ(gj["prompts"][0]["voxels"], aj["feature"]["voxels"]);

  const std::vector<std::pair<std::string, std::string>> bad{
      {"{", "not JSON"},
      {"{\"prompts\": []}", "at least one prompt"},
      {"{\"prompts\": [{\"kind\": \"exclude\", \"index\": 3, \"points\": [[1,1],[5,1],[5,5]]}]}", "first prompt must be an include lasso"},
      {"{\"prompts\": [{\"index\": 3, \"points\": [[1,1],[500,1],[5,5]]}]}", "off the 80x108 slice"},
      {"{\"prompts\": [{\"index\": 40, \"points\": [[10,10],[20,10],[20,20]]}, {\"kind\": \"exclude\", \"index\": 3, \"points\": [[10,10],[20,20],[20,10],[10,20]]}]}", "prompts[1]: the lasso crosses itself"},
      {"{\"prompts\": [{\"index\": 3, \"points\": []}]}", "at least 3 points"},
      {"{\"prompts\": [{\"index\": 300, \"points\": [[1,1],[5,1],[5,5]]}]}", "slice 300 is not on the z axis"},
      {"{\"prompts\": [{\"kind\": \"keep\", \"index\": 3, \"points\": [[1,1],[5,1],[5,5]]}]}", "\"include\" or \"exclude\""},
      {"{\"prompts\": [{\"points\": [[1,1],[5,1],[5,5]]}]}", "missing \"index\""},
  };
  for (const auto& [text, expect] : bad) {
    std::ofstream(file) << text;
    const Cli r = mvtf_cli("guideme " + data + " --boundary FLAIR --prompts " + file + " --quiet --out " + out);
    EXPECT_EQ(r.status, 1) << text << "\n" << r.out;
    EXPECT_NE(r.out.find(expect), std::string::npos) << text << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  }
  const Cli both = mvtf_cli("guideme " + data + " --boundary FLAIR --prompts " + file + " --anchors \"1,1 5,1 5,5\" --out " + out);
  EXPECT_NE(both.status, 0) << both.out;
  const Cli ref = mvtf_cli("eval-guideme " + data + " --label 7 --boundary FLAIR --corrections 1 --reference");
  EXPECT_EQ(ref.status, 1) << ref.out;
  EXPECT_NE(ref.out.find("--reference has none"), std::string::npos) << ref.out;
  std::filesystem::remove_all(dir);
}

// A feature nested in a parent from the command line: the core of `synth brats` inside the
// whole tumour GuideME found first (its --out), from the stand-in's clicks; the core keeps
// to it, the report counts the parent; and a parent that cannot be used gets one line each.
TEST(GuideMeCli, ParentFeature_CoreInsideTheWholeTumour_AndOneErrorEach) {
  const auto dir = std::filesystem::temp_directory_path() / ("mvtf_parent_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string data = (dir / "brats").string();
  ASSERT_EQ(mvtf_cli("synth brats --seed 2 --quiet --out " + data).status, 0);
  const auto clicks = [&](const std::string& labels, const std::string& boundary, const std::string& name) {
    const std::string report = (dir / (name + ".eval.json")).string();
    const Cli e = mvtf_cli("eval-guideme " + data + " --label " + labels + " --boundary " + boundary +
                           " --no-snap --report " + report);
    EXPECT_EQ(e.status, 0) << e.out;
    nlohmann::json j;
    std::ifstream(report) >> j;
    std::string anchors;
    for (const auto& a : j["anchors"]) anchors += std::to_string(a[0].get<int>()) + "," + std::to_string(a[1].get<int>()) + " ";
    return " --index " + std::to_string(j["index"].get<int>()) + " --anchors \"" + anchors + "\"";
  };
  const std::string whole = (dir / "whole.nrrd").string(), core = (dir / "core.nrrd").string(),
                    alone = (dir / "alone.nrrd").string(), report = (dir / "core.json").string();
  ASSERT_EQ(mvtf_cli("guideme " + data + " --boundary FLAIR" + clicks("7,8,9", "FLAIR", "whole") + " --quiet --out " + whole)
                .status,
            0);
  const std::string core_clicks = clicks("8,9", "T1c", "core");
  const Cli c = mvtf_cli("guideme " + data + " --boundary T1c" + core_clicks + " --parent " + whole + " --quiet --out " + core +
                         " --report " + report);
  ASSERT_EQ(c.status, 0) << c.out;
  ASSERT_EQ(mvtf_cli("guideme " + data + " --boundary T1c" + core_clicks + " --quiet --out " + alone).status, 0);
  nlohmann::json j;
  std::ifstream(report) >> j;
  const LabelVolume w = io::read_labels(whole), in = io::read_labels(core), out = io::read_labels(alone);
  std::int64_t parent = 0, outside = 0;
  for (std::int64_t i = 0; i < w.voxels().size(); ++i) {
    parent += w.voxels()[i] != 0;
    outside += in.voxels()[i] != 0 && w.voxels()[i] == 0;
  }
  EXPECT_EQ(j["feature"]["parent_voxels"], parent);
  EXPECT_EQ(outside, 0);
  const Cli dice = mvtf_cli("dice " + core + " " + data + " --a-label 1 --b-label 8,9");
  const Cli dice_alone = mvtf_cli("dice " + alone + " " + data + " --a-label 1 --b-label 8,9");
  std::printf("[ parent ] core in its whole tumour:\n%s[ parent ] alone:\n%s", dice.out.c_str(), dice_alone.out.c_str());

  const std::string small = (dir / "small").string();
  ASSERT_EQ(mvtf_cli("synth tumor --size 16,16,16 --quiet --out " + small).status, 0);
  const std::vector<std::pair<std::string, std::string>> bad{
      {whole + ":5", "no voxel of label 5"},
      {small + "/manifest.json", "the dataset"},
      {(dir / "nope.nrrd").string(), "nope.nrrd"},
  };
  for (const auto& [spec, expect] : bad) {
    const Cli r = mvtf_cli("guideme " + data + " --boundary T1c" + core_clicks + " --parent " + spec + " --quiet --out " + core);
    EXPECT_EQ(r.status, 1) << spec << "\n" << r.out;
    EXPECT_NE(r.out.find(expect), std::string::npos) << spec << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  }
  std::filesystem::remove_all(dir);
}

TEST(GuideMeCli, EvalGuideMeGuideMeLivewireConfidence_EndToEnd) {
  const auto dir = std::filesystem::temp_directory_path() / ("mvtf_guideme_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string data = (dir / "tumor").string();
  ASSERT_EQ(mvtf_cli("synth tumor --size 80,108,88 --quiet --out " + data).status, 0);

  const std::string report = (dir / "eval.json").string(), eval_png = (dir / "eval.png").string(),
                    eval_feature = (dir / "eval.nrrd").string();
  const Cli eval = mvtf_cli("eval-guideme " + data + " --label \"enhancing tumour,necrotic core\" --axis z "
                            "--boundary T1c --report " + report + " --png " + eval_png + " --out " + eval_feature);
  ASSERT_EQ(eval.status, 0) << eval.out;
  EXPECT_NE(eval.out.find("dice "), std::string::npos) << eval.out;
  EXPECT_NE(eval.out.find("12 clicks"), std::string::npos) << eval.out;
  nlohmann::json j;
  std::ifstream(report) >> j;
  EXPECT_GE(j["dice"].get<double>(), 0.7);
  EXPECT_EQ(j["iterations"].get<int>(), static_cast<int>(j["R"].size()));
  EXPECT_EQ(j["tf"].size(), 4u);
  for (const char* stage : {"confidence", "livewire", "tuning", "classify", "components", "total"})
    EXPECT_TRUE(j["timing_ms"].contains(stage)) << stage;

  // With the §5.4 stand-in: the summary and the report carry the refined Dice.
  const std::string rreport = (dir / "eval-refined.json").string();
  const Cli refined = mvtf_cli("eval-guideme " + data +
                               " --label 8,9 --axis z --boundary T1c --refine top --refine-clicks 16 --geometry index "
                               "--exaggerate-z 2 --report " + rreport + " --out " + (dir / "refined.nrrd").string());
  ASSERT_EQ(refined.status, 0) << refined.out;
  EXPECT_NE(refined.out.find("refined: dice "), std::string::npos) << refined.out;
  nlohmann::json rj;
  std::ifstream(rreport) >> rj;
  EXPECT_EQ(rj["clicks"].get<int>(), 12);
  EXPECT_EQ(rj["refine"]["polygon"].size(), 16u);
  EXPECT_EQ(rj["refine"]["view"]["elevation"].get<double>(), 89.9);
  EXPECT_EQ(rj["refine"]["view"]["geometry"], "index");
  EXPECT_EQ(rj["refine"]["view"]["exaggerate_z"].get<double>(), 2.0);
  const auto& rc = rj["refine"]["confusion"];
  EXPECT_EQ(rc["tp"].get<std::int64_t>() + rc["fp"].get<std::int64_t>() + rj["refine"]["removed"].get<std::int64_t>(),
            j["confusion"]["tp"].get<std::int64_t>() + j["confusion"]["fp"].get<std::int64_t>());
  EXPECT_TRUE(std::filesystem::exists(dir / "refined.nrrd"));
  for (const auto& [args, expect] : std::vector<std::pair<std::string, std::string>>{
           {"--refine sideways", "expected top, front, side or AZIMUTH,ELEVATION, got 'sideways'"},
           {"--refine top --viewport 0x100", "viewport sides must be in [1, 8192]"},
           {"--refine side --geometry world", "expected physical or index, got 'world'"},
           {"--refine side --exaggerate-z 0", "the z exaggeration must be positive"}}) {
    const Cli r = mvtf_cli("eval-guideme " + data + " --label 8,9 --axis z --boundary T1c " + args);
    EXPECT_EQ(r.status, 1) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(expect), std::string::npos) << args << "\n" << r.out;
  }

  // The same anchors through `mvtf guideme`, `mvtf livewire` and `mvtf confidence`.
  std::string anchors;
  for (const auto& a : j["anchors"]) anchors += std::to_string(a[0].get<int>()) + "," + std::to_string(a[1].get<int>()) + " ";
  const std::string index = std::to_string(j["index"].get<int>());
  const std::string label = (dir / "core.nrrd").string(), greport = (dir / "g.json").string(),
                    g_png = (dir / "g.png").string();
  const Cli g = mvtf_cli("guideme " + data + " --axis z --index " + index + " --boundary T1c --anchors \"" + anchors +
                         "\" --quiet --out " + label + " --report " + greport + " --png " + g_png);
  ASSERT_EQ(g.status, 0) << g.out;
  EXPECT_TRUE(std::filesystem::exists(label));

  nlohmann::json gj;
  std::ifstream(greport) >> gj;
  EXPECT_EQ(gj["feature"]["voxels"], j["feature"]["voxels"]);
  // §5.4 from the command line: seen from above (orthographic), a keep lasso over the
  // left part of the view keeps the feature's voxels whose centres project left of its
  // edge (the edge placed through the feature's middle column, found with the same camera).
  const LabelVolume whole = io::read_labels(label);
  const Grid& grid = whole.grid();
  const auto camera =
      render::Camera::framing(grid, 0, 89.9, render::ProjectionKind::orthographic).screen_projection(512, 512);
  auto screen_x = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    const Vec3 w = grid.world({double(x), double(y), double(z)});
    imgproc::Point2 p;
    EXPECT_TRUE(camera.project({w[0], w[1], w[2]}, p));
    return p.x;
  };
  std::int64_t x0 = grid.dims[0], x1 = -1;
  for (std::int64_t i = 0; i < whole.voxels().size(); ++i)
    if (whole.voxels()[i]) {
      x0 = std::min(x0, i % grid.dims[0]);
      x1 = std::max(x1, i % grid.dims[0]);
    }
  const int edge = static_cast<int>(std::floor(screen_x((x0 + x1) / 2, 0, 0))) + 1;
  const std::string kept = (dir / "kept.nrrd").string(), kreport = (dir / "k.json").string();
  const Cli k = mvtf_cli("guideme " + data + " --axis z --index " + index + " --boundary T1c --anchors \"" + anchors +
                         "\" --quiet --ortho --azimuth 0 --elevation 89.9 --viewport 512x512 --keep-lasso \"-1,-1 " +
                         std::to_string(edge) + ",-1 " + std::to_string(edge) + ",513 -1,513\" --out " + kept +
                         " --report " + kreport);
  ASSERT_EQ(k.status, 0) << k.out;
  const LabelVolume half = io::read_labels(kept);
  std::int64_t left = 0, right = 0, mismatched = 0;
  for (std::int64_t z = 0; z < grid.dims[2]; ++z)
    for (std::int64_t y = 0; y < grid.dims[1]; ++y)
      for (std::int64_t x = 0; x < grid.dims[0]; ++x) {
        if (!whole.voxels()(x, y, z)) continue;
        const bool inside = screen_x(x, y, z) < edge;
        (inside ? left : right) += 1;
        mismatched += (half.voxels()(x, y, z) != 0) != inside;
      }
  EXPECT_GT(left, 0);
  EXPECT_GT(right, 0);
  EXPECT_EQ(mismatched, 0);
  nlohmann::json kj;
  std::ifstream(kreport) >> kj;
  EXPECT_EQ(kj["refine"][0]["removed"].get<std::int64_t>(), right);
  EXPECT_EQ(kj["refined_voxels"].get<std::int64_t>(), left);
  const Cli gone = mvtf_cli("guideme " + data + " --axis z --index " + index + " --boundary T1c --anchors \"" +
                            anchors + "\" --quiet --remove-lasso \"-1,-1 513,-1 513,513 -1,513\" --out " + kept);
  ASSERT_EQ(gone.status, 0) << gone.out;
  EXPECT_NE(gone.out.find("remove lasso: " + std::to_string(left + right) + " voxels removed"), std::string::npos)
      << gone.out;

  const Cli lw = mvtf_cli("livewire " + data + " --axis z --index " + index + " --boundary T1c --anchors \"" + anchors +
                          "\" --out " + (dir / "path.json").string() + " --png " + (dir / "path.png").string());
  ASSERT_EQ(lw.status, 0) << lw.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "path.png"));
  // The --png picture of the lasso's slice: anchors red, the rest of the path yellow, and
  // every other pixel the gray slice with the feature/truth agreement blended in, told
  // apart by which channel dominates (green both, red feature only, blue truth only, gray neither).
  const std::int64_t slice = j["index"].get<std::int64_t>();
  const Dataset small = io::open_dataset(data);
  const LabelVolume eval_labels = io::read_labels(eval_feature);
  std::vector<std::array<int, 2>> path_pixels;
  nlohmann::json path_json;
  std::ifstream(dir / "path.json") >> path_json;  // the same anchors' live-wire, from mvtf livewire
  for (const auto& p : path_json["pixels"]) path_pixels.push_back({p[0].get<int>(), p[1].get<int>()});
  std::vector<std::array<int, 2>> anchor_pixels;
  for (const auto& p : j["anchors"]) anchor_pixels.push_back({p[0].get<int>(), p[1].get<int>()});
  const auto check_picture = [&](const std::string& png, auto expected_class) {
    const io::Raster pic = io::read_png(png);
    std::array<int, 5> seen{};
    if (pic.width != 80 || pic.height != 108 || pic.channels != 3) {
      ADD_FAILURE() << png << ": " << pic.width << "x" << pic.height << "x" << pic.channels
                    << ", not the 80x108 RGB slice";
      return seen;
    }
    for (int y = 0; y < pic.height; ++y)
      for (int x = 0; x < pic.width; ++x) {
        const std::uint8_t* c = &pic.pixels[(static_cast<std::size_t>(y) * pic.width + x) * 3];
        const std::array<int, 3> rgb{c[0], c[1], c[2]};
        const std::array<int, 2> xy{x, y};
        if (std::find(anchor_pixels.begin(), anchor_pixels.end(), xy) != anchor_pixels.end()) {
          EXPECT_EQ(rgb, (std::array<int, 3>{255, 40, 40})) << x << "," << y;
          continue;
        }
        if (std::find(path_pixels.begin(), path_pixels.end(), xy) != path_pixels.end()) {
          EXPECT_EQ(rgb, (std::array<int, 3>{255, 220, 0})) << x << "," << y;
          continue;
        }
        const int k = expected_class(x, y);
        ++seen[static_cast<std::size_t>(k)];
        const int r = rgb[0], g = rgb[1], b = rgb[2];
        const bool ok = k == 0   ? r == g && g == b
                        : k == 1 ? g > r && r == b
                        : k == 2 ? r > g && g == b
                        : k == 3 ? b > g && g > r
                                 : b > g && g > r;  // 4: guideme's cyan, (0, 220, 255)
        EXPECT_TRUE(ok) << "pixel " << x << "," << y << " class " << k << ": " << r << " " << g << " " << b;
      }
    return seen;
  };
  const auto agreement = [&](int x, int y) {
    const bool f = eval_labels.voxels()(x, y, slice) != 0;
    const Label t = small.labels->voxels()(x, y, slice);
    const bool in_t = t == 8 || t == 9;
    return f ? (in_t ? 1 : 2) : (in_t ? 3 : 0);
  };
  const auto seen = check_picture(eval_png, agreement);
  EXPECT_GT(seen[1], 50);  // the core's cross-section (78 pixels off the path), mostly found
  // mvtf guideme's picture: the feature's cross-section in cyan.
  const LabelVolume g_labels = io::read_labels(label);
  const auto g_seen = check_picture(g_png, [&](int x, int y) { return g_labels.voxels()(x, y, slice) ? 4 : 0; });
  EXPECT_EQ(g_seen[4], seen[1] + seen[2]);
  const Cli conf = mvtf_cli("confidence " + data + " --axis z --index " + index + " --boundary T1c,FLAIR --out " +
                            (dir / "conf.png").string());
  ASSERT_EQ(conf.status, 0) << conf.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "conf.png"));

  // Bad input: one clear line and exit status 1 each.
  const std::string base = "guideme " + data + " --out " + (dir / "x.nrrd").string() + " --quiet ";
  const std::vector<std::pair<std::string, std::string>> bad{
      {"--axis z --index 40 --boundary T1c --anchors \"10,10 20,20\"", "at least 3 anchors"},
      {"--axis z --index 40 --boundary T1c --anchors \"10,10 20,20 500,3\"", "outside the 80x108 slice"},
      {"--axis z --index 40 --boundary T1c --anchors \"10,10 10,10 10,10\"", "encloses no area"},
      {"--axis z --index 40 --boundary T9 --anchors \"10,10 20,20 10,30\"", "T9"},
      {"--axis z --index 40 --boundary T1c --attributes T1,nope --anchors \"10,10 20,20 10,30\"", "nope"},
      {"--axis z --index 88 --boundary T1c --anchors \"10,10 20,20 10,30\"", "outside [0, 88) along z"},
      {"--axis w --index 4 --boundary T1c --anchors \"10,10 20,20 10,30\"", "unknown axis"},
      {"--axis z --index 40 --boundary T1c --anchors \"10,10 20,20 10,30\" --keep-lasso \"1,1 5,5\"",
       "a screen lasso needs at least 3 points, got 2"},
      {"--axis z --index 40 --boundary T1c --anchors \"10,10 20,20 10,30\" --viewport 10x0", "viewport sides"},
      // The reference's tuning options without the reference.
      {"--axis z --index 40 --boundary T1c --anchors \"10,10 20,20 10,30\" --full-scan", "add --reference"},
      {"--axis z --index 40 --boundary T1c --anchors \"10,10 20,20 10,30\" --tuning-depth 4", "add --reference"},
  };
  for (const auto& [args, expect] : bad) {
    const Cli r = mvtf_cli(base + args);
    EXPECT_EQ(r.status, 1) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(expect), std::string::npos) << args << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  }
  // The tuning options and the picture: CLI11 refuses a negative depth before any work; a
  // picture that cannot be written fails the run, naming the file.
  const Cli depth =
      mvtf_cli(base + "--axis z --index 40 --boundary T1c --anchors \"10,10 20,20 10,30\" --tuning-depth -1");
  EXPECT_NE(depth.status, 0) << depth.out;
  EXPECT_NE(depth.out.find("--tuning-depth: Value -1 not in range 0 to 4096"), std::string::npos) << depth.out;
  const Cli png = mvtf_cli("guideme " + data + " --axis z --index " + index + " --boundary T1c --anchors \"" + anchors +
                           "\" --quiet --out " + (dir / "x.nrrd").string() + " --png " + (dir / "no" / "x.png").string());
  EXPECT_EQ(png.status, 1) << png.out;
  EXPECT_NE(png.out.find((dir / "no" / "x.png").string() + ": cannot create file"), std::string::npos) << png.out;
  std::filesystem::remove_all(dir);
}
