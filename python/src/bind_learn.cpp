// mvtf.learn: the learning kernels of the sample-based TFs (src/mvtf/learn, §4.3) — k-means,
// Gaussian mixtures by EM, binned and exact 2D KDE, FastMap. Points are (n, d) float64
// arrays read in place (no copy when already float64 and C-ordered); results are new
// arrays.
#include "bind_learn.hpp"

#include "mvtf/learn/fastmap.hpp"
#include "mvtf/learn/gmm.hpp"
#include "mvtf/learn/kde.hpp"
#include "mvtf/learn/kmeans.hpp"

namespace mvtf::python {

namespace {

PointsView points_of(const carray<double>& a, const char* what) {
  if (a.ndim() != 2) throw ArgumentError("expected an (n, d) array of points", {}, what);
  return {a.data(), static_cast<std::size_t>(a.shape(0)), static_cast<std::size_t>(a.shape(1))};
}

std::span<const double> weights_of(const std::optional<carray<double>>& w, std::size_t n, const char* what) {
  if (!w) return {};
  if (w->ndim() != 1 || static_cast<std::size_t>(w->shape(0)) != n)
    throw ArgumentError("expected one weight per point (" + std::to_string(n) + ")", {}, what);
  return {w->data(), n};
}

std::span<const double> span_of(const carray<double>& a, const char* what) {
  if (a.ndim() != 1) throw ArgumentError("expected a 1D array", {}, what);
  return {a.data(), static_cast<std::size_t>(a.size())};
}


py::dict kmeans_dict(KMeansResult&& r, std::size_t dim) {
  py::dict d;
  const auto k = static_cast<py::ssize_t>(r.centers.size() / std::max<std::size_t>(dim, 1));
  const auto n = static_cast<py::ssize_t>(r.labels.size());
  d["centers"] = adopt(std::move(r.centers), {k, static_cast<py::ssize_t>(dim)});
  d["labels"] = adopt(std::move(r.labels), {n});
  d["inertia"] = r.inertia;
  d["iterations"] = r.iterations;
  d["converged"] = r.converged;
  return d;
}

py::dict kde_dict(Kde2D&& k) {
  py::dict d;
  const int b = k.bins;
  d["density"] = adopt(std::move(k.density), {b, b}).attr("T");
  d["bandwidth"] = py::make_tuple(k.bandwidth[0], k.bandwidth[1], k.bandwidth[2]);
  d["total_weight"] = k.total_weight;
  return d;
}

}  // namespace

py::array eigen_array(const Eigen::MatrixXd& m) {
  std::vector<double> v(static_cast<std::size_t>(m.size()));
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) v[static_cast<std::size_t>(r * m.cols() + c)] = m(r, c);
  if (m.cols() == 1) return adopt(std::move(v), {m.rows()});
  return adopt(std::move(v), {m.rows(), m.cols()});
}

void bind_learn(py::module_& m) {
  register_fastmap_projection();

  m.def(
      "kmeans",
      [](const carray<double>& points, int k, std::optional<carray<double>> weights, int max_iterations,
         std::uint64_t seed, std::optional<carray<double>> initial) {
        const PointsView p = points_of(points, "points");
        const auto w = weights_of(weights, p.count, "weights");
        KMeansOptions o{k, max_iterations, seed};
        std::vector<double> init;
        if (initial) init.assign(initial->data(), initial->data() + initial->size());
        KMeansResult r;
        {
          py::gil_scoped_release nogil;
          r = initial ? kmeans(p, w, std::move(init), o) : kmeans(p, w, o);
        }
        return kmeans_dict(std::move(r), p.dim);
      },
      py::arg("points"), py::kw_only(), py::arg("k") = 3, py::arg("weights") = py::none(),
      py::arg("max_iterations") = 100, py::arg("seed") = 1, py::arg("initial") = py::none(),
      "Lloyd's k-means (seeded random initial means, or `initial` (k, d)): {'centers', 'labels', 'inertia', "
      "'iterations', 'converged'}.");

  py::class_<GaussianMixture, std::shared_ptr<GaussianMixture>>(m, "GaussianMixture", "A GMM fitted by EM (§4.3.3).")
      .def_property_readonly("weights",
                             [](const GaussianMixture& g) {
                               std::vector<double> w;
                               for (const auto& c : g.components) w.push_back(c.weight);
                               return adopt(std::move(w), {static_cast<py::ssize_t>(g.components.size())});
                             })
      .def_property_readonly("means",
                             [](const GaussianMixture& g) {
                               py::list out;
                               for (const auto& c : g.components) out.append(eigen_array(c.mean));
                               return out;
                             })
      .def_property_readonly("covariances",
                             [](const GaussianMixture& g) {
                               py::list out;
                               for (const auto& c : g.components) out.append(eigen_array(c.covariance));
                               return out;
                             })
      .def_readonly("log_likelihood", &GaussianMixture::log_likelihood)
      .def_readonly("mean_log_likelihood", &GaussianMixture::mean_log_likelihood)
      .def_readonly("iterations", &GaussianMixture::iterations)
      .def_readonly("converged", &GaussianMixture::converged)
      .def_property_readonly("dim", &GaussianMixture::dim)
      .def(
          "log_density",
          [](const GaussianMixture& g, const carray<double>& x) {
            const PointsView p = points_of(x, "x");
            if (p.dim != g.dim()) throw ArgumentError("points have " + std::to_string(p.dim) + " dimensions, the GMM " + std::to_string(g.dim()), {}, "x");
            std::vector<double> out(p.count);
            for (std::size_t i = 0; i < p.count; ++i) out[i] = g.log_density(p.row(i));
            return adopt(std::move(out), {static_cast<py::ssize_t>(p.count)});
          },
          py::arg("x"), "ln p(x | θ) per row of an (n, d) array (eq. 4.8)")
      .def(
          "predict",
          [](const GaussianMixture& g, const carray<double>& x) {
            const PointsView p = points_of(x, "x");
            if (p.dim != g.dim()) throw ArgumentError("points have " + std::to_string(p.dim) + " dimensions, the GMM " + std::to_string(g.dim()), {}, "x");
            std::vector<std::int32_t> out(p.count);
            for (std::size_t i = 0; i < p.count; ++i) out[i] = g.predict(p.row(i));
            return adopt(std::move(out), {static_cast<py::ssize_t>(p.count)});
          },
          py::arg("x"), "the most responsible component per row");
  m.def(
      "fit_gmm",
      [](const carray<double>& points, int k, std::optional<carray<double>> weights, int max_iterations,
         double tolerance, double reg_covar, std::uint64_t seed, int kmeans_iterations) {
        const PointsView p = points_of(points, "points");
        const auto w = weights_of(weights, p.count, "weights");
        GmmOptions o;
        o.k = k;
        o.max_iterations = max_iterations;
        o.tolerance = tolerance;
        o.reg_covar = reg_covar;
        o.seed = seed;
        o.kmeans_iterations = kmeans_iterations;
        py::gil_scoped_release nogil;
        return std::make_shared<GaussianMixture>(fit_gmm(p, w, o));
      },
      py::arg("points"), py::kw_only(), py::arg("k") = 3, py::arg("weights") = py::none(),
      py::arg("max_iterations") = 100, py::arg("tolerance") = 1e-3, py::arg("reg_covar") = 1e-6, py::arg("seed") = 1,
      py::arg("kmeans_iterations") = 100,
      "k-means, then EM (the iteration and reg_covar of scikit-learn's GaussianMixture).");

  m.def(
      "silverman_bandwidth",
      [](const carray<double>& x, const carray<double>& y, std::optional<carray<double>> weights, double factor) {
        const auto xs = span_of(x, "x");
        const auto b = silverman_bandwidth(xs, span_of(y, "y"), weights_of(weights, xs.size(), "weights"), factor);
        return py::make_tuple(b[0], b[1], b[2]);
      },
      py::arg("x"), py::arg("y"), py::kw_only(), py::arg("weights") = py::none(), py::arg("factor") = 0.0,
      "h² Σ of the samples, (hxx, hxy, hyy) in bin units.");
  m.def(
      "kde_2d",
      [](const carray<double>& x, const carray<double>& y, int bins, std::optional<carray<double>> weights,
         double factor, std::optional<std::array<double, 3>> bandwidth, double truncation, bool exact) {
        const auto xs = span_of(x, "x"), ys = span_of(y, "y");
        const auto w = weights_of(weights, xs.size(), "weights");
        KdeOptions o;
        o.factor = factor;
        if (bandwidth) o.bandwidth = *bandwidth;
        o.truncation = truncation;
        Kde2D k;
        {
          py::gil_scoped_release nogil;
          k = exact ? kde_2d_exact(xs, ys, w, bins, o) : kde_2d_binned(xs, ys, w, bins, o);
        }
        return kde_dict(std::move(k));
      },
      py::arg("x"), py::arg("y"), py::kw_only(), py::arg("bins"), py::arg("weights") = py::none(),
      py::arg("factor") = 0.0, py::arg("bandwidth") = py::none(), py::arg("truncation") = 4.0, py::arg("exact") = false,
      "2D KDE on a bins x bins grid, coordinates in bin units (eq. 4.5): {'density' [bx, by], 'bandwidth', "
      "'total_weight'}; binned (Wand 1994) unless exact=True.");

  py::class_<PyProjection>(m, "Projection", "A projection of attribute vectors to 2D (tf/projection.hpp).")
      .def_property_readonly("type", [](const PyProjection& p) { return p.projection->type(); })
      .def_property_readonly("input_count", [](const PyProjection& p) { return p.projection->input_count(); })
      .def(
          "project",
          [](const PyProjection& p, const carray<float>& values) {
            if (values.ndim() != 2 || static_cast<std::size_t>(values.shape(1)) != p.projection->input_count())
              throw ArgumentError("expected (n, " + std::to_string(p.projection->input_count()) + ") values", {}, "values");
            const auto n = static_cast<std::size_t>(values.shape(0));
            std::vector<float> out(2 * n);
            for (std::size_t i = 0; i < n; ++i) {
              const auto uv = p.projection->project(values.data() + i * p.projection->input_count());
              out[2 * i] = uv[0];
              out[2 * i + 1] = uv[1];
            }
            return adopt(std::move(out), {static_cast<py::ssize_t>(n), 2});
          },
          py::arg("values"), "(u, v) of each row of an (n, input_count) array, attribute units.")
      .def(
          "to_dict",
          [](const PyProjection& p) {
            return py::module_::import("json").attr("loads")(projection_to_json(*p.projection).dump());
          },
          "{'type', 'parameters'}: what a projected TF's 'projection' member holds.");
  m.def(
      "fastmap",
      [](const carray<double>& samples, std::vector<std::pair<float, float>> normalisation, int dimensions,
         int pivot_iterations, std::uint64_t seed) {
        const PointsView p = points_of(samples, "samples");
        std::vector<Range> norm;
        for (const auto& [lo, hi] : normalisation) norm.push_back({lo, hi});
        FastMapResult r;
        {
          py::gil_scoped_release nogil;
          r = fastmap(p, norm, {dimensions, pivot_iterations, seed});
        }
        py::dict d;
        d["coordinates"] = adopt(std::move(r.coordinates), {static_cast<py::ssize_t>(p.count), dimensions});
        d["projection"] = PyProjection{r.projection};
        return d;
      },
      py::arg("samples"), py::kw_only(), py::arg("normalisation") = std::vector<std::pair<float, float>>{},
      py::arg("dimensions") = 2, py::arg("pivot_iterations") = 5, py::arg("seed") = 1,
      "FastMap (Alg. 4.1) of (n, d) samples: {'coordinates' (n, dimensions), 'projection' (a Projection usable in "
      "a projected TF)}; normalisation: per attribute (lo, hi) mapped onto [0, 1] (default the samples' range).");
}

}  // namespace mvtf::python
