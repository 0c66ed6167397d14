// `mvtf render DATA [--tf tf.json] [--labels L.nrrd] [--context Amp] --azimuth 30
// --elevation 20 --size 800x800 --out frame.png`: one ray-cast frame (render/raycaster.hpp)
// of a dataset with a TF of any kind, a tag volume over a translucent context attribute,
// or both; PNG, or JPEG by extension (.jpg, .jpeg). DATA may be a bricked store
// (docs/store.md): it is then rendered out of core through a brick cache — a coarse first
// frame from whatever is resident, frames while the loaders bring in the bricks the rays
// asked for, then the frame with every brick resident (written), timed per phase with
// --timings.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.hpp"
#include "guideme_args.hpp"
#include "load.hpp"
#include "mvtf/io/dataset_io.hpp"
#include "mvtf/io/image.hpp"
#include "mvtf/render/raycaster.hpp"
#include "mvtf/render/scene.hpp"
#include "mvtf/store/progressive.hpp"
#include "mvtf/store/store_source.hpp"
#include "tf_cli.hpp"

namespace mvtf::cli {

namespace {

// "800x600" or "800"
std::pair<int, int> parse_size(const std::string& s) {
  int w = 0, h = 0;
  char x = 0, rest = 0;
  std::istringstream in(s);
  if (!(in >> w)) throw ArgumentError("expected WIDTHxHEIGHT, got '" + s + "'", {}, "--size");
  if (in >> x) {
    if ((x != 'x' && x != 'X') || !(in >> h) || (in >> rest))
      throw ArgumentError("expected WIDTHxHEIGHT, got '" + s + "'", {}, "--size");
  } else {
    h = w;
  }
  if (w < 1 || h < 1 || w > 16384 || h > 16384) throw ArgumentError("size must be 1..16384 per side", {}, "--size");
  return {w, h};
}

Rgba parse_background(const std::string& s) {
  if (s == "transparent") return {0, 0, 0, 0};
  const std::string expected = "r,g,b[,a] in [0,1] or 'transparent'";
  const std::vector<double> v = parse_numbers(s, "--background", expected);
  if (v.size() != 3 && v.size() != 4) throw ArgumentError("expected " + expected + ", got '" + s + "'", {}, "--background");
  for (double c : v)
    if (!(c >= 0 && c <= 1)) throw ArgumentError("colour components must be in [0, 1]", {}, "--background");
  const auto f = [&](std::size_t k) { return static_cast<float>(v[k]); };
  return {f(0), f(1), f(2), v.size() == 4 ? f(3) : 1.0f};
}

struct RenderArgs {
  std::string data, out;
  std::optional<std::string> tf, labels, context, show, hide, clip;
  float context_opacity = 0.03f, tag_opacity = 1;
  double azimuth = 30, elevation = 20, zoom = 1, step = 0.5;
  std::string size = "800x800", shading = "occlusion", up = "z", background = "0.08,0.08,0.1", geometry = "physical";
  double exaggerate = 1;
  bool ortho = false, quiet = false;
  int coarse = 0, quality = 90;
  // Stores only.
  std::string cache = "4G", level = "auto";
  int loaders = 2, max_frames = 200;
  std::optional<std::string> timings;
};

render::Camera camera_for(const RenderArgs& a, const Grid& display) {
  render::Camera cam = render::Camera::framing(
      display, a.azimuth, a.elevation, a.ortho ? render::ProjectionKind::orthographic : render::ProjectionKind::perspective);
  cam.up = parse_up(a.up);  // a front parallel to it is replaced by a horizontal one
  if (a.zoom != 1) cam.zoom(a.zoom);
  return cam;
}

render::RenderSettings settings_for(const RenderArgs& a, int width, int height, const Grid& display) {
  render::RenderSettings s;
  s.width = width;
  s.height = height;
  s.step = a.step;
  s.shading = render::shading_from_string(a.shading);
  s.background = parse_background(a.background);
  s.coarse_level = a.coarse;
  if (a.clip) s.clip = render::parse_clip(*a.clip, display, "--clip");
  return s;
}

void write_frame(const RenderArgs& a, const render::Frame& f) {
  if (ends_with(a.out, ".jpg") || ends_with(a.out, ".jpeg")) {
    io::write_jpeg(a.out, f.image, a.quality);  // alpha dropped: composite over an opaque background
  } else {
    io::write_png(a.out, f.image);
  }
}

// A store out of core (§6.1): the first frame (coarse level 2) shows whatever is resident
// (coarser levels are pinned), each next frame the bricks that have arrived since, until
// every ray reads the level its screen footprint calls for (no finer than --level); then
// one more frame with every brick resident, which is written. --timings records each
// phase (the scale run's figures).
void render_store(const RenderArgs& a, int width, int height) {
  if (a.labels) throw ArgumentError("tag volumes are rendered from in-core datasets only", a.data, "--labels");
  if (a.geometry != "physical" || a.exaggerate != 1)
    throw ArgumentError("a store is drawn in its physical geometry", a.data, "--geometry");
  using clock = std::chrono::steady_clock;
  const auto ms = [](clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(clock::now() - t0).count();
  };
  auto st = std::make_shared<store::Store>(a.data);
  const auto t_open = clock::now();
  auto cache = std::make_shared<store::BrickCache>(
      st, store::CacheOptions{parse_bytes(a.cache, "--cache"), a.loaders, 0.125});
  const double open_ms = ms(t_open);
  auto source = std::make_shared<store::CachedStoreSource>(cache);
  if (a.level == "auto") {
    source->set_finest_level(source->level_fitting_cache());
  } else {
    try {
      source->set_finest_level(std::stoi(a.level));
    } catch (const std::invalid_argument&) {
      throw ArgumentError("must be a level number or auto, got '" + a.level + "'", a.data, "--level");
    }
  }
  render::Renderer r(std::static_pointer_cast<const render::SampleSource>(source));
  if (a.tf) r.set_tf(read_tf(*a.tf));
  // As for datasets: --context draws that attribute translucently, and with nothing given
  // the first attribute is the TF.
  const std::string context = a.context.value_or(source->attribute_name(0));
  std::size_t index = source->attribute_count();
  for (std::size_t i = 0; i < source->attribute_count(); ++i)
    if (source->attribute_name(i) == context) index = i;
  if (index == source->attribute_count())
    throw ArgumentError("the store has no attribute '" + context + "'", a.data, "--context");
  if (a.context) {
    r.set_context(render::context_tf(context, source->attribute_range(index)), a.context_opacity);
  } else if (!a.tf) {
    r.set_tf(render::context_tf(context, source->attribute_range(index)));
  }
  const render::Camera cam = camera_for(a, source->grid());
  render::RenderSettings s = settings_for(a, width, height, source->grid());

  s.coarse_level = std::max(a.coarse, 2);
  auto t0 = clock::now();
  const render::Frame first = r.render(cam, s);
  const double first_ms = ms(t0);
  s.coarse_level = a.coarse;
  t0 = clock::now();
  const store::ProgressiveResult refined = store::render_until_resident(
      r, *cache, cam, s, a.max_frames, progress_bar(a.quiet));
  const double refine_ms = ms(t0);
  cache->begin_frame();
  t0 = clock::now();
  const render::Frame f = r.render(cam, s);
  const double resident_ms = ms(t0);
  write_frame(a, f);

  const store::CacheStats cs = cache->stats();
  if (a.timings) {
    const nlohmann::json j = {{"width", width},
                              {"height", height},
                              {"cache_open_ms", open_ms},
                              {"first_frame_ms", first_ms},
                              {"first_frame_level", first.level_used},
                              {"first_frame_samples", first.samples},
                              {"refine_frames", refined.frames},
                              {"refine_ms", refine_ms},
                              {"finest_level", source->finest_level()},
                              {"refined", f.coarser_reads == 0},
                              {"resident_frame_ms", resident_ms},
                              {"frame_level", f.level_used},
                              {"samples", f.samples},
                              {"cache_slots", cs.slots},
                              {"resident_bricks", cs.resident},
                              {"loads", cs.loads},
                              {"evictions", cs.evictions},
                              {"failed_bricks", cs.failed_bricks},
                              {"stalled", refined.stalled}};
    if (*a.timings == "-") {
      std::cout << j.dump(2) << "\n";
    } else {
      std::ofstream out(*a.timings);
      if (!(out << j.dump(2) << "\n")) throw IoError("cannot write", *a.timings);
    }
  }
  if (!a.quiet)
    std::printf("store %s: first frame (level %d) %.1f ms; level %d after %d frames (%.0f ms); resident frame "
                "%.1f ms, %llu samples; %llu bricks loaded, %llu evicted -> %s\n",
                st->info().grid.describe().c_str(), first.level_used, first_ms, refined.frame.level_used,
                refined.frames, refine_ms, resident_ms, static_cast<unsigned long long>(f.samples),
                static_cast<unsigned long long>(cs.loads), static_cast<unsigned long long>(cs.evictions),
                a.out.c_str());
  // The frame is written either way: it shows what could be read.
  store::check_bricks_read(*cache, a.data);
  if (refined.stalled)
    std::fprintf(stderr,
                 "mvtf: warning: refining stopped at level %d after %d frames: the bricks the view needs do not fit "
                 "the cache (%llu slots, %llu pinned; raise --cache)\n",
                 refined.frame.level_used, refined.frames, static_cast<unsigned long long>(cs.slots),
                 static_cast<unsigned long long>(cs.pinned));
}

void add_render(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "render",
      "Ray-cast one frame: a TF of any kind (--tf), and/or a label volume (--labels) over a translucent context "
      "attribute; directional occlusion shading by default");
  auto a = std::make_shared<RenderArgs>();
  sub->add_option("DATA", a->data, "dataset manifest, folder or volume file")->required();
  sub->add_option("--tf", a->tf, "TF file (JSON, any kind, see docs/tf-json.md)");
  sub->add_option("--labels", a->labels, "tag volume (.nrrd, .nii[.gz]) or a dataset with labels; rendered per §4.5");
  sub->add_option("--show", a->show, "draw only these label ids or names (comma-separated)");
  sub->add_option("--hide", a->hide, "do not draw these label ids or names");
  sub->add_option("--tag-opacity", a->tag_opacity, "opacity of the tags per voxel (default 1)")
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--context", a->context,
                  "context attribute drawn translucently around the tags or TF (default with --labels: the dataset's "
                  "context attribute)");
  sub->add_option("--context-opacity", a->context_opacity, "opacity scale of the context, per voxel (default 0.03)")
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--azimuth", a->azimuth, "degrees about the up axis (default 30)");
  sub->add_option("--elevation", a->elevation, "degrees above the horizontal (default 20)");
  sub->add_option("--zoom", a->zoom, "zoom factor, > 1 comes closer (default 1)");
  sub->add_flag("--ortho", a->ortho, "orthographic projection (default perspective, 30° field of view)");
  CLI::Option* up = sub->add_option(
      "--up", a->up, "world up axis: x, y, z, -x, -y, -z (default: -z where the data's z runs down, a survey's time or "
                     "an ocean's depth, else z)");
  CLI::Option* geometry = sub->add_option(
      "--geometry", a->geometry,
      "physical (spacing, origin, directions of the file) or index (unit voxels: for mixed units such as metres x "
      "milliseconds or degrees x metres; default: as the data's reader says, index for SEG-Y and ocean grids)");
  sub->add_option("--exaggerate-z", a->exaggerate, "stretch the z axis by this factor (vertical exaggeration)");
  sub->add_option("--clip", a->clip,
                  "clip plane: AXIS>FRACTION keeps the box beyond that fraction of its extent (y>0.5)");
  sub->add_option("--size", a->size, "WIDTHxHEIGHT in pixels (default 800x800)");
  sub->add_option("--step", a->step, "sample distance in voxels (default 0.5)");
  sub->add_option("--shading", a->shading, "occlusion (default), phong or none");
  sub->add_option("--background", a->background, "r,g,b[,a] in [0,1] or 'transparent' (default 0.08,0.08,0.1)");
  sub->add_option("--coarse", a->coarse, "progressive level: render 2^L times coarser and upsample (default 0)")
      ->check(CLI::Range(0, 8));
  sub->add_option("--quality", a->quality, "JPEG quality (default 90)")->check(CLI::Range(1, 100));
  sub->add_option("--cache", a->cache, "store: brick cache budget (default 4G)");
  sub->add_option("--level", a->level,
                  "store: finest data level drawn (rays read the level their screen footprint calls for, no finer), "
                  "N or auto (default): the finest level whose bricks all fit the cache");
  sub->add_option("--loaders", a->loaders, "store: brick loader threads (default 2)")->check(CLI::Range(1, 64));
  sub->add_option("--max-frames", a->max_frames, "store: give up refining after this many frames (default 200)")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--timings", a->timings, "store: write the phase timings as JSON to this file ('-': stdout)");
  sub->add_option("--out", a->out, "image: .png, or .jpg/.jpeg")->required();
  sub->add_flag("--quiet", a->quiet, "no progress output");
  sub->callback([a, up, geometry] {
    const bool jpeg = ends_with(a->out, ".jpg") || ends_with(a->out, ".jpeg");
    if (!jpeg && !ends_with(a->out, ".png"))
      throw ArgumentError("output must end in .png, .jpg or .jpeg", a->out, "--out");
    if (a->show && a->hide) throw ArgumentError("give --show or --hide, not both", {}, "--show");
    const auto [width, height] = parse_size(a->size);
    if (store::is_store(a->data)) {
      render_store(*a, width, height);
      return;
    }
    const Dataset d = io::open_dataset(a->data);
    // What the reader knows of how the data is seen (core/dataset.hpp), unless the user says.
    if (geometry->count() == 0 && d.display.index_geometry) a->geometry = "index";
    if (up->count() == 0 && d.display.z_down) a->up = "-z";
    auto mv = std::make_shared<MultiVolume>(d.attributes);
    const Grid display = render::display_grid(mv->grid(), render::geometry_from_string(a->geometry), a->exaggerate);
    render::Renderer r(std::make_shared<render::MultiVolumeSource>(mv, display));

    if (a->tf) {
      const TransferFunction tf = read_tf(*a->tf);
      compile_tf_file(tf, *a->tf, *mv);  // errors name the TF file
      r.set_tf(tf);
    }
    if (a->labels) {
      auto tags = std::make_shared<LabelVolume>(load_labels(*a->labels));
      std::vector<Label> hidden;
      if (a->hide) hidden = parse_label_ids(*a->hide, *tags, "--hide");
      if (a->show) {
        const std::vector<Label> shown = parse_label_ids(*a->show, *tags, "--show");
        for (Label id : tags->present_ids())
          if (std::find(shown.begin(), shown.end(), id) == shown.end()) hidden.push_back(id);
      }
      if (tags->grid().dims != mv->grid().dims)
        throw ArgumentError(
            "labels " + tags->grid().describe() + " differ from the dataset grid " + mv->grid().describe(), *a->labels,
            "--labels");
      r.set_tags(tags, a->tag_opacity, hidden);
    }
    const std::string context = a->context.value_or(mv->at(mv->context_index()).name);
    if (a->context || a->labels) {
      r.set_context(render::context_tf(context, (*mv)[context].range), a->context_opacity);
    } else if (!a->tf) {
      r.set_tf(render::context_tf(context, (*mv)[context].range));  // nothing given: the context attribute
    }

    const render::Camera cam = camera_for(*a, display);
    const render::RenderSettings s = settings_for(*a, width, height, display);
    const auto t0 = std::chrono::steady_clock::now();
    const render::Frame f = r.render(cam, s, progress_bar(a->quiet));
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    write_frame(*a, f);
    if (!a->quiet)
      std::printf("rendered %dx%d of %s in %.0f ms (%llu samples) -> %s\n", width, height,
                  mv->grid().describe().c_str(), ms, static_cast<unsigned long long>(f.samples), a->out.c_str());
  });
}

const bool registered = register_command(75, add_render);
}  // namespace

}  // namespace mvtf::cli
