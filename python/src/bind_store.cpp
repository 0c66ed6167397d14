// mvtf.store: the bricked multiresolution Zarr store (src/mvtf/store, §6.1–6.2) — build one
// from a dataset in memory or a file (streamed, under a memory budget), open it, read
// levels, boxes and bricks, and run the two-stage GMM brick query with its exact
// histograms and PCP.
#include "bind_render.hpp"
#include "mvtf/store/build.hpp"
#include "mvtf/store/query.hpp"
#include "mvtf/store/source.hpp"
#include "mvtf/store/store.hpp"
#include "mvtf/store/store_source.hpp"

namespace mvtf::python {

namespace {

using store::Store;

Index3 index3_of(const py::object& o, const char* what) {
  if (py::isinstance<py::int_>(o)) {
    const auto n = o.cast<std::int64_t>();
    return {n, n, n};
  }
  const auto v = o.cast<std::vector<std::int64_t>>();
  if (v.size() != 3) throw ArgumentError("expected N or (x, y, z)", {}, what);
  return {v[0], v[1], v[2]};
}

py::tuple tuple3(const Index3& a) { return py::make_tuple(a[0], a[1], a[2]); }

std::size_t attribute_index(const Store& s, const py::object& a) {
  if (py::isinstance<py::int_>(a)) {
    const auto i = a.cast<std::size_t>();
    if (i >= s.attribute_count())
      throw ArgumentError("attribute index " + std::to_string(i) + " out of range (" +
                              std::to_string(s.attribute_count()) + " attributes)",
                          {}, "attribute");
    return i;
  }
  const auto name = a.cast<std::string>();
  const auto& names = s.info().attributes;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return i;
  std::string have;
  for (const auto& n : names) have += (have.empty() ? "" : ", ") + n;
  throw ArgumentError("no attribute '" + name + "' in the store (have: " + have + ")", {}, "attribute");
}

void check_level(const Store& s, int level) {
  if (level < 0 || level >= s.levels())
    throw ArgumentError("level " + std::to_string(level) + " out of range (" + std::to_string(s.levels()) + " levels)",
                        {}, "level");
}

py::dict info_dict(const store::StoreInfo& i) {
  py::dict d;
  d["grid"] = i.grid;
  d["attributes"] = i.attributes;
  py::list ranges;
  for (const auto& r : i.ranges) ranges.append(py::make_tuple(r.min, r.max));
  d["ranges"] = ranges;
  d["chunk"] = tuple3(i.chunk);
  d["codec"] = store::codec_name(i.codec);
  d["levels"] = i.levels;
  d["complete"] = i.complete;
  d["gmm_components"] = i.gmm_components;
  d["gmm_bins"] = i.gmm_bins;
  d["source"] = i.source;
  return d;
}

// {pair: [polygon, ...]} with pair an index i (attributes i, i+1) or a name pair.
std::vector<store::PairQuery> pairs_of(const Store& s, const py::dict& pairs) {
  std::vector<store::PairQuery> out;
  for (auto [k, v] : pairs) {
    store::PairQuery q;
    if (py::isinstance<py::int_>(k)) {
      q.pair = k.cast<std::size_t>();
    } else {
      const auto names = k.cast<std::pair<std::string, std::string>>();
      q.pair = attribute_index(s, py::str(names.first));
      if (q.pair + 1 >= s.attribute_count() || s.info().attributes[q.pair + 1] != names.second)
        throw ArgumentError("'" + names.first + "', '" + names.second + "' is not an adjacent attribute pair", {},
                            "pairs");
    }
    if (q.pair + 1 >= s.attribute_count())
      throw ArgumentError("pair " + std::to_string(q.pair) + " out of range", {}, "pairs");
    for (auto poly : v) {
      auto a = to_carray<double>(poly, "pairs");
      if (a.ndim() != 2 || a.shape(1) != 2) throw ArgumentError("expected (n, 2) polygon vertices", {}, "pairs");
      std::vector<store::Vec2> vertices;
      for (py::ssize_t i = 0; i < a.shape(0); ++i) vertices.push_back({a.at(i, 0), a.at(i, 1)});
      q.polygons.emplace_back(std::move(vertices));
    }
    out.push_back(std::move(q));
  }
  return out;
}

py::dict report_dict(const store::BuildReport& r) {
  py::dict d;
  d["chunks_written"] = r.chunks_written;
  d["chunks_kept"] = r.chunks_kept;
  d["source_bytes"] = r.source_bytes;
  d["box_chunks"] = r.box_chunks;
  d["seconds"] = r.seconds;
  return d;
}

py::array bricks_array(std::vector<std::int64_t>&& b) {
  const auto n = static_cast<py::ssize_t>(b.size());
  return adopt(std::move(b), {n});
}

}  // namespace

void bind_store(py::module_& m) {
  py::class_<Store, std::shared_ptr<Store>>(m, "Store", "An opened store (Zarr v2 hierarchy, store/store.hpp).")
      .def(py::init([](const std::string& path, bool allow_incomplete) {
             return std::make_shared<Store>(path, allow_incomplete);
           }),
           py::arg("path"), py::arg("allow_incomplete") = false)
      .def_property_readonly("info", [](const Store& s) { return info_dict(s.info()); })
      .def_property_readonly("levels", &Store::levels)
      .def_property_readonly("attributes", [](const Store& s) { return s.info().attributes; })
      .def("dims", [](const Store& s, int level) { return tuple3(s.info().dims(level)); }, py::arg("level") = 0,
           "(x, y, z) voxels of a level")
      .def("bricks", [](const Store& s, int level) { return tuple3(s.info().bricks(level)); }, py::arg("level") = 0,
           "(x, y, z) bricks of a level")
      .def(
          "read_volume",
          [](const Store& s, py::object attribute, int level) {
            check_level(s, level);
            const auto a = attribute_index(s, attribute);
            Volume<float> v;
            {
              py::gil_scoped_release nogil;
              v = s.read_volume(level, a);
            }
            return adopt_volume(std::move(v));
          },
          py::arg("attribute"), py::arg("level") = 0, "One attribute at one level, (z, y, x) float32.")
      .def(
          "read_level",
          [](const Store& s, int level) {
            check_level(s, level);
            Dataset d;
            {
              py::gil_scoped_release nogil;
              d.attributes = s.read_level(level);
            }
            d.name = s.root().filename().string();
            return PyDataset::from(std::move(d));
          },
          py::arg("level") = 0, "Every attribute of one level as a Dataset (level spacing), for data that fits.")
      .def(
          "read_box",
          [](const Store& s, py::object attribute, py::object lo, py::object hi, int level) {
            check_level(s, level);
            const auto a = attribute_index(s, attribute);
            const Index3 l = index3_of(lo, "lo"), h = index3_of(hi, "hi");
            const Index3 dims = s.info().dims(level);
            for (int i = 0; i < 3; ++i)
              if (l[i] < 0 || h[i] > dims[i] || l[i] >= h[i])
                throw ArgumentError("box must satisfy 0 <= lo < hi <= dims (" + std::to_string(dims[0]) + ", " +
                                        std::to_string(dims[1]) + ", " + std::to_string(dims[2]) + ")",
                                    {}, "box");
            Grid g;
            g.dims = {h[0] - l[0], h[1] - l[1], h[2] - l[2]};
            Volume<float> v(g);
            {
              py::gil_scoped_release nogil;
              s.read_box(level, a, l, h, v.data());
            }
            return adopt_volume(std::move(v));
          },
          py::arg("attribute"), py::arg("lo"), py::arg("hi"), py::arg("level") = 0,
          "Voxels [lo, hi) (x, y, z) of one attribute at one level, (z, y, x) float32.")
      .def(
          "brick_range",
          [](const Store& s, py::object attribute, std::int64_t brick) {
            if (brick < 0 || brick >= s.info().brick_count(0))
              throw ArgumentError("brick " + std::to_string(brick) + " out of range", {}, "brick");
            const Range r = s.brick_range(attribute_index(s, attribute), brick);
            return py::make_tuple(r.min, r.max);
          },
          py::arg("attribute"), py::arg("brick"), "(min, max) covering the finite values of a level-0 brick (a superset: the range table's blocks; (inf, -inf): none)")
      .def_property_readonly("has_gmm", &Store::has_gmm)
      .def(
          "gaussians",
          [](const Store& s, std::int64_t brick, std::size_t pair) {
            if (!s.has_gmm()) throw ArgumentError("the store has no GMMs", {}, "gmm");
            if (brick < 0 || brick >= s.info().brick_count(0) || pair + 1 >= s.attribute_count())
              throw ArgumentError("brick or pair out of range", {}, "brick");
            py::list out;
            const store::BrickGaussian* g = s.gaussians(brick, pair);
            for (int j = 0; j < s.info().gmm_components; ++j) {
              py::dict d;
              d["weight"] = g[j].weight;
              d["mean"] = py::make_tuple(g[j].mean[0], g[j].mean[1]);
              d["covariance"] = py::make_tuple(py::make_tuple(g[j].sxx, g[j].sxy), py::make_tuple(g[j].sxy, g[j].syy));
              out.append(d);
            }
            return out;
          },
          py::arg("brick"), py::arg("pair"), "The GMM of a level-0 brick over attributes (pair, pair + 1).");

  m.def(
      "renderer",
      [](std::shared_ptr<Store> s, std::uint64_t cache_bytes, int loader_threads) {
        auto cache = std::make_shared<store::BrickCache>(s, store::CacheOptions{cache_bytes, loader_threads, 0.125});
        auto source = std::make_shared<store::CachedStoreSource>(cache);
        return std::make_unique<PyRenderer>(std::static_pointer_cast<const render::SampleSource>(source), cache);
      },
      py::arg("store"), py::kw_only(), py::arg("cache_bytes") = std::uint64_t{1} << 30, py::arg("loader_threads") = 2,
      "A mvtf.render.Renderer over the store through a brick cache of `cache_bytes` (out of core, §6.1.1).");
  m.def("open", [](const std::string& path, bool allow_incomplete) { return std::make_shared<Store>(path, allow_incomplete); },
        py::arg("path"), py::arg("allow_incomplete") = false);
  m.def(
      "build",
      [](py::object input, const std::string& out, py::object chunk, const std::string& codec, int levels,
         std::uint64_t memory_budget, int threads, int gmm_components, int gmm_bins, std::string scratch_dir,
         py::object progress, std::shared_ptr<PyCancelToken> cancel) {
        store::BuildOptions o;
        o.chunk = index3_of(chunk, "chunk");
        o.codec = store::parse_codec(codec);
        o.levels = levels;
        o.memory_budget = memory_budget;
        o.threads = threads;
        o.gmm_components = gmm_components;
        o.gmm_bins = gmm_bins;
        CallProgress call(std::move(progress), std::move(cancel));
        o.progress = call.progress();
        MultiVolume mv;
        std::unique_ptr<store::VolumeSource> source;
        if (py::isinstance<PyDataset>(input)) {
          mv = snapshot(input.cast<const PyDataset&>());
          source = store::memory_source(mv, "python:" + input.cast<const PyDataset&>().name);
        } else {
          const auto path = input.cast<std::string>();
          source = store::open_source(path, scratch_dir.empty() ? out + ".scratch" : scratch_dir);
        }
        return report_dict(call.run([&] { return store::build_store(*source, out, o); }));
      },
      py::arg("input"), py::arg("out"), py::kw_only(), py::arg("chunk") = 64, py::arg("codec") = "blosc",
      py::arg("levels") = 0, py::arg("memory_budget") = std::uint64_t{2} << 30, py::arg("threads") = 0,
      py::arg("gmm_components") = 3, py::arg("gmm_bins") = 32, py::arg("scratch_dir") = "", MVTF_PROGRESS_ARGS,
      "Builds (or resumes) a store at `out` from a Dataset or a file path (streamed: .nrrd, .nhdr, raw + JSON, "
      "SEG-Y, manifest; other formats are read whole). codec: 'blosc', 'blosc-zstd', 'zstd', 'none' (':LEVEL'). "
      "Returns the build report. Releases the GIL.");
  m.def(
      "select_bricks",
      [](const Store& s, py::dict pairs, double k_sigma) {
        const auto q = pairs_of(s, pairs);
        std::vector<std::int64_t> b;
        {
          py::gil_scoped_release nogil;
          b = store::select_bricks(s, q, k_sigma);
        }
        return bricks_array(std::move(b));
      },
      py::arg("store"), py::arg("pairs"), py::kw_only(), py::arg("k_sigma") = 3.0,
      "Stage 1 of the query: the level-0 bricks whose GMM meets the polygons (needs the store's GMMs).");
  m.def(
      "query",
      [](const Store& s, py::dict pairs, double k_sigma, int bins, bool exact, bool measure_missed, py::object progress,
         std::shared_ptr<PyCancelToken> cancel) {
        const auto q = pairs_of(s, pairs);
        store::QueryOptions o;
        o.k_sigma = k_sigma;
        o.bins = bins;
        o.exact = exact;
        o.measure_missed = measure_missed;
        CallProgress call(std::move(progress), std::move(cancel));
        o.progress = call.progress();
        store::QueryResult r = call.run([&] { return store::query_store(s, q, o); });
        py::dict d;
        d["bricks"] = bricks_array(std::move(r.bricks));
        d["brick_total"] = r.brick_total;
        d["voxels_scanned"] = r.voxels_scanned;
        d["matched"] = r.matched;
        d["matched_elsewhere"] = r.matched_elsewhere;
        d["missed_fraction"] = r.missed_fraction;
        d["times_ms"] = py::dict(py::arg("select") = r.select_ms, py::arg("exact") = r.exact_ms,
                                 py::arg("missed") = r.missed_ms);
        py::list singles, joints;
        for (auto& h : r.histograms) {
          const int b = h.bins;
          singles.append(py::make_tuple(h.attribute, adopt(std::move(h.counts), {b})));
        }
        for (auto& h : r.joints) joints.append(joint_histogram_tuple(std::move(h)));
        d["histograms"] = singles;
        d["joints"] = joints;
        d["pcp"] = std::make_shared<PcpGeometry>(std::move(r.pcp));
        return d;
      },
      py::arg("store"), py::arg("pairs"), py::kw_only(), py::arg("k_sigma") = 3.0, py::arg("bins") = kDefaultBins,
      py::arg("exact") = true, py::arg("measure_missed") = false, MVTF_PROGRESS_ARGS,
      "The two-stage query of §6.2. pairs: {i or (name_i, name_i+1): [(n, 2) polygon in that pair's value units, "
      "...]}. Returns {'bricks', 'brick_total', 'voxels_scanned', 'matched', 'matched_elsewhere', "
      "'missed_fraction', 'times_ms', 'histograms' [(attribute, counts)], 'joints' [(counts[bx, by], xedges, "
      "yedges)], 'pcp' (analysis.PcpGeometry)}. Releases the GIL.");
}

}  // namespace mvtf::python
