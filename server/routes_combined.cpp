// Routes of the combined 2D+1D editor (server/combined.hpp) and of derived attributes
// computed in the background (server/derive_jobs.hpp); docs/http-api.md, "Combined
// editor" and "Derived attributes".
#include <memory>

#include "mvtf/tf/tf_json.hpp"
#include "server/combined.hpp"
#include "server/derive_jobs.hpp"
#include "server/http_util.hpp"

namespace mvtf::server {

namespace {

int bins_param(const std::string& s) { return static_cast<int>(to_int(s, "bins", 1, 1024)); }

std::optional<Range> range_params(const Request& req, const char* lo, const char* hi) {
  if (!req.has_param(lo) && !req.has_param(hi)) return std::nullopt;
  const Range r{static_cast<float>(to_double(required(req, lo), lo)),
                static_cast<float>(to_double(required(req, hi), hi))};
  if (!(r.max > r.min)) throw HttpError(400, std::string("the range needs ") + lo + " < " + hi, lo);
  return r;
}

}  // namespace

void add_combined_routes(const RouteContext& c) {
  Studio& s = c.studio;
  const auto ds = [&s](const Request& req) { return s.dataset(req.matches[1]); };

  c.http.Get(R"(/api/datasets/([^/]+)/histogram2d)", [ds](const Request& req, Response& res) {
    guarded(res, [&] {
      const auto mv = ds(req)->attributes();
      send_json(res, joint_histogram_json(*mv, required(req, "x"), required(req, "y"),
                                          bins_param(param(req, "bins", "128")), range_params(req, "x_lo", "x_hi"),
                                          range_params(req, "y_lo", "y_hi")));
    });
  });

  c.http.Post(R"(/api/datasets/([^/]+)/combined/tertiary-histogram)", [ds](const Request& req, Response& res) {
    guarded(res, [&] {
      const auto mv = ds(req)->attributes();
      const json b = body_json(req);
      const TransferFunction tf = tf_from_json(field_of<json>(b, "tf"), "tf");
      const auto entry = field_of<std::int64_t>(b, "entry");
      if (entry < 0) throw HttpError(400, "entry must be >= 0", "entry");
      const int bins = static_cast<int>(b.contains("bins") ? field_of<std::int64_t>(b, "bins") : 128);
      if (bins < 1 || bins > 1024) throw HttpError(400, "bins must be 1..1024", "bins");
      send_json(res, tertiary_histogram_json(*mv, tf, static_cast<std::size_t>(entry), bins));
    });
  });

  const auto statistics = std::make_shared<StatisticsCache>();
  c.http.Get(R"(/api/datasets/([^/]+)/combined/scores)", [ds, statistics](const Request& req, Response& res) {
    guarded(res, [&] {
      send_json(res, tertiary_scores_json(ds(req)->attributes(), *statistics, required(req, "primary"),
                                          required(req, "secondary"), to_double(param(req, "a", "0.4"), "a")));
    });
  });

  // One worker per server; the handlers share it and the server's destruction (which
  // drops the handlers) cancels and joins it.
  const auto jobs = std::make_shared<DeriveJobs>();
  c.http.Post(R"(/api/datasets/([^/]+)/derive)", [ds, jobs](const Request& req, Response& res) {
    guarded(res, [&] {
      const json b = body_json(req);
      const auto names = string_list(b.value("names", json::array()), "names");
      send_json(res, jobs->start(ds(req), b.value("source", std::string()), field_of<std::string>(b, "spec"), names));
    });
  });
  c.http.Get(R"(/api/datasets/([^/]+)/derive)", [ds, jobs](const Request& req, Response& res) {
    guarded(res, [&] { send_json(res, {{"jobs", jobs->list(ds(req)->id)}}); });
  });
  c.http.Get(R"(/api/derive/([A-Za-z0-9]+))", [jobs](const Request& req, Response& res) {
    guarded(res, [&] { send_json(res, jobs->status(req.matches[1])); });
  });
  c.http.Delete(R"(/api/derive/([A-Za-z0-9]+))", [jobs](const Request& req, Response& res) {
    guarded(res, [&] { send_json(res, jobs->cancel(req.matches[1])); });
  });
}

}  // namespace mvtf::server
