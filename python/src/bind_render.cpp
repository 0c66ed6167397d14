// mvtf.render: the CPU ray caster (src/mvtf/render, §4.5) from Python — an orbit Camera,
// a Renderer holding a TF / tags / context layer over a dataset, frames as (height, width, 4)
// uint8 RGBA arrays that own the renderer's raster (no copy), picking and back-projection.
#include <Eigen/Core>

#include "bind_render.hpp"

#include "bind_tf.hpp"
#include "mvtf/render/camera.hpp"
#include "mvtf/render/colormap.hpp"
#include "mvtf/render/picking.hpp"
#include "mvtf/render/raycaster.hpp"
#include "mvtf/render/scene.hpp"
#include "mvtf/store/progressive.hpp"

namespace mvtf::python {

namespace {

using render::Camera;
using render::Renderer;

py::array matrix4(const Eigen::Matrix4d& m) {
  std::vector<double> v(16);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) v[static_cast<std::size_t>(r * 4 + c)] = m(r, c);
  return adopt(std::move(v), {4, 4});
}

py::tuple vec3_tuple(const Eigen::Vector3d& v) { return py::make_tuple(v.x(), v.y(), v.z()); }

Eigen::Vector3d vec3_of(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

render::ProjectionKind projection_kind(const std::string& s) {
  if (s == "perspective") return render::ProjectionKind::perspective;
  if (s == "orthographic") return render::ProjectionKind::orthographic;
  throw ArgumentError("projection must be 'perspective' or 'orthographic', not '" + s + "'", {}, "projection");
}

Grid grid_of(const py::object& obj) {
  if (py::isinstance<PyDataset>(obj)) return obj.cast<const PyDataset&>().attributes.grid();
  if (py::isinstance<LabelVolume>(obj)) return obj.cast<const LabelVolume&>().grid();
  return obj.cast<Grid>();
}

Rgba background_of(const std::array<float, 4>& b) { return {b[0], b[1], b[2], b[3]}; }

render::RenderSettings settings_of(int width, int height, double step, const std::string& shading,
                                   std::array<float, 4> background, int coarse_level) {
  render::RenderSettings s;
  s.width = width;
  s.height = height;
  s.step = step;
  s.shading = render::shading_from_string(shading);
  s.background = background_of(background);
  s.coarse_level = coarse_level;
  return s;
}

py::array frame(const Renderer& r, const Camera& cam, const render::RenderSettings& s, py::object progress,
                std::shared_ptr<PyCancelToken> cancel) {
  CallProgress call(std::move(progress), std::move(cancel));
  render::Frame f = call.run([&] { return render::render_frame(r, cam, s, call.progress()); });
  return raster_array(std::move(f.image));
}

// A frame of a store-backed renderer: rendered again (after the cache loaded what the last
// frame asked for) until every sample came from the level its ray's footprint asked for
// (at least coarse_level) or `max_frames` ran.
py::tuple cached_frame(PyRenderer& r, const Camera& cam, const render::RenderSettings& s, int max_frames,
                       py::object progress, std::shared_ptr<PyCancelToken> cancel) {
  CallProgress call(std::move(progress), std::move(cancel));
  store::ProgressiveResult p = call.run([&] {
    std::lock_guard<std::mutex> lock(r.frames);
    return store::render_until_resident(r.renderer, *r.cache, cam, s, max_frames, call.progress());
  });
  store::check_bricks_read(*r.cache, r.cache->store().root().string());
  return py::make_tuple(raster_array(std::move(p.frame.image)), p.frame.level_used, p.frames);
}

#define MVTF_FRAME_ARGS                                                                                    \
  py::arg("width") = 512, py::arg("height") = 512, py::arg("step") = 0.5, py::arg("shading") = "occlusion", \
      py::arg("background") = std::array<float, 4>{0, 0, 0, 1}, py::arg("coarse_level") = 0

void bind_camera(py::module_& m) {
  py::class_<Camera>(m, "Camera",
                     "Orbit camera around `target` (world coordinates); azimuth/elevation in degrees, up = +z by "
                     "default. Its matrices follow OpenGL conventions (see src/mvtf/render/camera.hpp).")
      .def(py::init<>())
      .def_static(
          "framing",
          [](py::object grid, double azimuth, double elevation, const std::string& projection) {
            return Camera::framing(grid_of(grid), azimuth, elevation, projection_kind(projection));
          },
          py::arg("grid"), py::arg("azimuth") = 30.0, py::arg("elevation") = 20.0,
          py::arg("projection") = "perspective",
          "A camera framing a Grid, Dataset or Labels at (azimuth, elevation).")
      .def_property(
          "target", [](const Camera& c) { return vec3_tuple(c.target); },
          [](Camera& c, std::array<double, 3> v) { c.target = vec3_of(v); })
      .def_readwrite("azimuth", &Camera::azimuth)
      .def_readwrite("elevation", &Camera::elevation)
      .def_readwrite("distance", &Camera::distance)
      .def_property(
          "projection_kind",
          [](const Camera& c) {
            return std::string(c.projection_kind == render::ProjectionKind::perspective ? "perspective" : "orthographic");
          },
          [](Camera& c, const std::string& s) { c.projection_kind = projection_kind(s); })
      .def_readwrite("fov_y", &Camera::fov_y)
      .def_readwrite("ortho_height", &Camera::ortho_height)
      .def_readwrite("scene_radius", &Camera::scene_radius)
      .def_property(
          "up", [](const Camera& c) { return vec3_tuple(c.up); },
          [](Camera& c, std::array<double, 3> v) { c.up = vec3_of(v); })
      .def_property(
          "front", [](const Camera& c) { return vec3_tuple(c.front); },
          [](Camera& c, std::array<double, 3> v) { c.front = vec3_of(v); })
      .def_property_readonly("eye", [](const Camera& c) { return vec3_tuple(c.eye()); })
      .def("orbit", &Camera::orbit, py::arg("d_azimuth"), py::arg("d_elevation"))
      .def("pan", &Camera::pan, py::arg("dx"), py::arg("dy"))
      .def("zoom", &Camera::zoom, py::arg("factor"))
      .def("view", [](const Camera& c) { return matrix4(c.view()); }, "world -> eye, 4x4")
      .def("projection", [](const Camera& c, double aspect) { return matrix4(c.projection(aspect)); },
           py::arg("aspect"), "eye -> clip for a viewport aspect (width / height), 4x4")
      .def("view_projection", [](const Camera& c, double aspect) { return matrix4(c.view_projection(aspect)); },
           py::arg("aspect"))
      .def(
          "screen_projection",
          [](const Camera& c, int width, int height) {
            const auto p = c.screen_projection(width, height);
            return py::make_tuple(matrix4(p.view_projection), py::make_tuple(p.x0, p.y0, p.width, p.height));
          },
          py::arg("width"), py::arg("height"),
          "(view_projection, viewport) as mvtf.guideme.refine_with_screen_lasso takes them.");
}

void bind_renderer(py::module_& m) {
  py::class_<PyRenderer>(m, "Renderer",
                         "The ray caster over a dataset's attributes: a TF layer, a tag layer (labels) and a "
                         "translucent context layer.")
      .def(py::init<const PyDataset&>(), py::arg("dataset"))
      .def("set_tf", [](PyRenderer& r, const TransferFunction& tf) { r.renderer.set_tf(tf); }, py::arg("tf"))
      .def("clear_tf", [](PyRenderer& r) { r.renderer.clear_tf(); })
      .def(
          "set_tags",
          [](PyRenderer& r, std::shared_ptr<LabelVolume> tags, float opacity, std::vector<int> hidden) {
            std::vector<Label> h;
            for (int id : hidden) h.push_back(checked_label(id, "hidden"));
            // The renderer keeps its own copy: the caller may edit the Labels afterwards.
            r.renderer.set_tags(std::make_shared<const LabelVolume>(*tags), opacity, std::move(h));
          },
          py::arg("tags"), py::arg("opacity") = 1.0f, py::arg("hidden") = std::vector<int>{})
      .def("clear_tags", [](PyRenderer& r) { r.renderer.clear_tags(); })
      .def(
          "set_context",
          [](PyRenderer& r, const TransferFunction& tf, float opacity_scale) { r.renderer.set_context(tf, opacity_scale); },
          py::arg("tf"), py::arg("opacity_scale") = 0.3f)
      .def("clear_context", [](PyRenderer& r) { r.renderer.clear_context(); })
      .def(
          "render",
          [](PyRenderer& r, const Camera& cam, int width, int height, double step, const std::string& shading,
             std::array<float, 4> background, int coarse_level, int max_frames, py::object progress,
             std::shared_ptr<PyCancelToken> cancel) -> py::object {
            const auto s = settings_of(width, height, step, shading, background, coarse_level);
            if (r.cache) return cached_frame(r, cam, s, max_frames, std::move(progress), std::move(cancel));
            return frame(r.renderer, cam, s, std::move(progress), std::move(cancel));
          },
          py::arg("camera"), py::kw_only(), MVTF_FRAME_ARGS, py::arg("max_frames") = 200, MVTF_PROGRESS_ARGS,
          "A frame as (height, width, 4) uint8 RGBA (straight alpha, over `background`). Releases the GIL. A "
          "store-backed renderer returns (image, level_used, frames): it renders again until every sample came "
          "from the level its ray's screen footprint calls for, at least `coarse_level` (bricks load in the "
          "background), or max_frames ran.")
      .def(
          "voxel_rgba",
          [](const PyRenderer& r, std::array<std::int64_t, 3> v) {
            const Rgba c = r.renderer.voxel_rgba({v[0], v[1], v[2]});
            return py::make_tuple(c.r, c.g, c.b, c.a);
          },
          py::arg("voxel"), "The classification of voxel (x, y, z) itself, RGBA floats.")
      .def(
          "pick",
          [](const PyRenderer& r, const Camera& cam, int width, int height, std::pair<double, double> screen,
             float threshold) -> py::object {
            const auto hit = render::pick(r.renderer, cam, width, height, {screen.first, screen.second}, threshold);
            if (!hit) return py::none();
            py::dict d;
            d["voxel"] = py::make_tuple(hit->voxel[0], hit->voxel[1], hit->voxel[2]);
            d["world"] = vec3_tuple(hit->world);
            d["t"] = hit->t;
            d["opacity"] = hit->opacity;
            return d;
          },
          py::arg("camera"), py::arg("width"), py::arg("height"), py::arg("screen"), py::kw_only(),
          py::arg("threshold") = 0.3f,
          "The first voxel along the ray through screen point (sx, sy) whose opacity exceeds the threshold, or None.");
}

}  // namespace

void bind_render(py::module_& m) {
  bind_camera(m);
  bind_renderer(m);
  m.def(
      "render",
      [](const PyDataset& d, std::shared_ptr<TransferFunction> tf, std::optional<Camera> camera,
         std::shared_ptr<LabelVolume> tags, std::shared_ptr<TransferFunction> context, int width, int height,
         double step, const std::string& shading, std::array<float, 4> background, int coarse_level,
         py::object progress, std::shared_ptr<PyCancelToken> cancel) {
        PyRenderer r(d);
        if (tf) r.renderer.set_tf(*tf);
        if (tags) r.renderer.set_tags(std::make_shared<const LabelVolume>(*tags));
        if (context) r.renderer.set_context(*context);
        const Camera cam = camera ? *camera : Camera::framing(d.attributes.grid(), 30, 20);
        return frame(r.renderer, cam, settings_of(width, height, step, shading, background, coarse_level),
                     std::move(progress), std::move(cancel));
      },
      py::arg("dataset"), py::arg("tf") = nullptr, py::kw_only(), py::arg("camera") = py::none(),
      py::arg("tags") = nullptr, py::arg("context") = nullptr, MVTF_FRAME_ARGS, MVTF_PROGRESS_ARGS,
      "One frame of the dataset with a TF and/or tags (labels) and/or a context TF, as (height, width, 4) uint8 "
      "RGBA; camera defaults to Camera.framing(dataset, 30, 20). Releases the GIL.");
  m.def(
      "back_project",
      [](const carray<double>& polygon, const Camera& cam, int width, int height, py::object grid) {
        if (polygon.ndim() != 2 || polygon.shape(1) != 2)
          throw ArgumentError("expected (n, 2) screen points", {}, "polygon");
        std::vector<imgproc::Point2> poly;
        for (py::ssize_t i = 0; i < polygon.shape(0); ++i) poly.push_back({polygon.at(i, 0), polygon.at(i, 1)});
        return adopt_volume(render::back_project(poly, cam, width, height, grid_of(grid)));
      },
      py::arg("polygon"), py::arg("camera"), py::arg("width"), py::arg("height"), py::arg("grid"),
      "1 on the voxels of `grid` (a Grid, Dataset or Labels) whose centres project inside the screen polygon, "
      "(z, y, x) uint8.");
  m.def(
      "colorize",
      [](const carray<float>& slice, std::pair<float, float> window, const std::string& colormap) {
        return raster_array(colorize(image_from<float>(slice, "slice"), Colormap::named(colormap),
                                     {window.first, window.second}));
      },
      py::arg("slice"), py::arg("window"), py::kw_only(), py::arg("colormap") = "gray",
      "A (height, width) float slice through a colour map over window (lo, hi): (height, width, 3) uint8.");
  m.def(
      "overlay_labels",
      [](py::array_t<std::uint8_t, py::array::c_style> image, const carray<Label>& labels, const LabelVolume& table,
         float opacity) {
        io::Raster r;
        if (image.ndim() != 3 || image.shape(2) != 3) throw ArgumentError("expected (height, width, 3) uint8", {}, "image");
        r.height = static_cast<int>(image.shape(0));
        r.width = static_cast<int>(image.shape(1));
        r.channels = 3;
        r.pixels.assign(image.data(), image.data() + image.size());
        overlay_labels(r, image_from<Label>(labels, "labels"), table, opacity);
        return raster_array(std::move(r));
      },
      py::arg("image"), py::arg("labels"), py::arg("table"), py::kw_only(), py::arg("opacity") = 0.4f,
      "The RGB image with the label slice's colours (from `table`) blended over it: a new image.");
  m.def("colormaps", &Colormap::names);
  m.def(
      "context_tf",
      [](const PyDataset& d, const std::string& attribute, float opacity) {
        return std::make_shared<TransferFunction>(render::context_tf(attribute, d.attributes[attribute].range, opacity));
      },
      py::arg("dataset"), py::arg("attribute"), py::kw_only(), py::arg("opacity") = 1.0f,
      "The ready-made translucent context TF of an attribute (render/scene.hpp): diverging for signed data, "
      "gray ramp otherwise; pass as context= (its opacity is scaled down there).");
}

}  // namespace mvtf::python
