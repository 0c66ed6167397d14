// Routes of the TF features (server/features.hpp), the sample selection and the
// sample-based TFs and refinement (server/samples.hpp); docs/http-api.md, "TF features",
// "Samples and sample-based TFs" and "Refinement".
#include "server/features.hpp"
#include "server/http_util.hpp"
#include "server/samples.hpp"

namespace mvtf::server {

namespace {

int bins_of(const Request& req) { return static_cast<int>(to_int(param(req, "bins", "64"), "bins", 2, 512)); }

}  // namespace

void add_hdtf_routes(const RouteContext& c) {
  Studio& s = c.studio;
  const auto ds = [&s](const Request& req) { return s.dataset(req.matches[1]); };
  const auto scene = c.scene;

  c.http.Put(R"(/api/datasets/([^/]+)/features/([^/]+))", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      send_json(res, put_feature(s, *d, req.matches[2], field_of<json>(body_json(req), "tf")));
    });
  });
  c.http.Get(R"(/api/datasets/([^/]+)/features)", [ds](const Request& req, Response& res) {
    guarded(res, [&] { send_json(res, features_json(*ds(req))); });
  });
  c.http.Delete(R"(/api/datasets/([^/]+)/features/([^/]+))", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] { send_json(res, delete_feature(s, *ds(req), req.matches[2])); });
  });

  c.http.Post(R"(/api/datasets/([^/]+)/samples)", [&s, ds](const Request& req, Response& res) {
    guarded(res, [&] { send_json(res, select_samples(s, *ds(req), body_json(req))); });
  });
  c.http.Get(R"(/api/datasets/([^/]+)/samples)", [ds](const Request& req, Response& res) {
    guarded(res, [&] { send_json(res, samples_json(*ds(req), split_list(param(req, "order")), bins_of(req))); });
  });
  c.http.Delete(R"(/api/datasets/([^/]+)/samples)", [ds](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      clear_samples(*d);
      send_json(res, samples_json(*d, {}, 64));
    });
  });
  c.http.Get(R"(/api/datasets/([^/]+)/samples/slice)", [ds](const Request& req, Response& res) {
    guarded(res, [&] {
      const auto index = to_int(required(req, "index"), "index", 0, 1LL << 40);
      send_bytes(res, samples_png(*ds(req), axis_param(param(req, "axis", "z")), index), "image/png");
    });
  });

  c.http.Get(R"(/api/datasets/([^/]+)/pcp)", [ds](const Request& req, Response& res) {
    guarded(res, [&] {
      send_json(res, volume_pcp(*ds(req), split_list(param(req, "order")), bins_of(req), param(req, "feature")));
    });
  });

  // Generated TFs: returned as TF JSON for the editors; with "feature" also put at once
  // (one round trip per threshold-slider step).
  Studio* studio = &s;
  const auto generated = [studio, ds](json (*make)(const DatasetState&, const json&)) {
    return [studio, ds, make](const Request& req, Response& res) {
      guarded(res, [&] {
        auto d = ds(req);
        const json b = body_json(req);
        json out = make(*d, b);
        if (b.contains("feature"))
          out["put"] = put_feature(*studio, *d, field_of<std::string>(b, "feature"), out["tf"]);
        send_json(res, out);
      });
    };
  };
  c.http.Post(R"(/api/datasets/([^/]+)/samples/kde)", generated(kde_tf));
  c.http.Post(R"(/api/datasets/([^/]+)/samples/gmm)", generated(gmm_tf));

  // Where a voxel's centre appears in a frame of the 3D view (scripted 3D-brush clicks,
  // slice cursors drawn in 3D).
  c.http.Get(R"(/api/datasets/([^/]+)/screen-point)", [&s, ds, scene](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      const auto parts = split_list(required(req, "voxel"));
      if (parts.size() != 3) throw HttpError(400, "voxel is x,y,z", "voxel");
      const Grid& g = d->attributes()->grid();
      Vec3 ijk{};
      for (int k = 0; k < 3; ++k) ijk[k] = static_cast<double>(to_int(parts[k], "voxel", 0, g.dims[k] - 1));
      const ViewParams v = view_of_query(req);
      check_view(v, s.limits().max_image_side);
      const Vec3 w = g.world(ijk);
      imgproc::Point2 p;
      const bool visible = scene(*d)->projection(v).project(Eigen::Vector3d(w[0], w[1], w[2]), p);
      send_json(res, {{"x", p.x}, {"y", p.y}, {"visible", visible}});
    });
  });

  c.http.Post(R"(/api/datasets/([^/]+)/refine)", [&s, ds, scene](const Request& req, Response& res) {
    guarded(res, [&] {
      auto d = ds(req);
      send_json(res, refine_region(s, *d, *scene(*d), body_json(req)));
    });
  });
}

}  // namespace mvtf::server
