// mvtf.synth: the synthetic datasets with ground truth (src/mvtf/synth, docs/datasets.md).
#include "bindings.hpp"
#include "mvtf/synth/synth.hpp"

namespace mvtf::python {

namespace {
// None (the default size), N (N³) or (x, y, z); 0 in a dimension keeps its default.
Index3 size_of(const py::object& size) {
  if (size.is_none()) return {0, 0, 0};
  if (py::isinstance<py::int_>(size)) {
    const auto n = size.cast<std::int64_t>();
    return {n, n, n};
  }
  const auto v = size.cast<std::vector<std::int64_t>>();
  if (v.size() != 3) throw ArgumentError("expected N or (x, y, z)", {}, "size");
  return {v[0], v[1], v[2]};
}
}  // namespace

void bind_synth(py::module_& m) {
  m.def("dataset_names", &synth::dataset_names);
  m.def(
      "default_size",
      [](const std::string& name) {
        const Index3 s = synth::default_size(name);
        return py::make_tuple(s[0], s[1], s[2]);
      },
      py::arg("name"), "(x, y, z) voxels of the dataset's default size");
  m.def(
      "make_dataset",
      [](const std::string& name, py::object size, std::uint64_t seed, bool noise, py::object progress,
         std::shared_ptr<PyCancelToken> cancel) {
        CallProgress call(std::move(progress), std::move(cancel));
        synth::SynthOptions o;
        o.size = size_of(size);
        o.seed = seed;
        o.noise = noise;
        o.progress = call.progress();
        return PyDataset::from(call.run([&] { return synth::make_dataset(name, o); }));
      },
      py::arg("name"), py::kw_only(), py::arg("size") = py::none(), py::arg("seed") = 1, py::arg("noise") = true,
      MVTF_PROGRESS_ARGS,
      "'shells', 'tumor', 'seismic' or 'hurricane' with its ground-truth labels; deterministic for a seed. "
      "Releases the GIL; progress(stage, fraction) is called per block of slices.");
}

}  // namespace mvtf::python
