// The Python module `mvtf`: the library's jobs as functions over NumPy arrays. Each
// library module has a submodule (mvtf.io, mvtf.synth, ...), importable as such
// (`import mvtf.io`); docs/python.md is the user guide.
#include "bindings.hpp"

namespace {

mvtf::python::py::module_ submodule(mvtf::python::py::module_& m, const char* name, const char* doc) {
  namespace py = mvtf::python::py;
  py::module_ sub = m.def_submodule(name, doc);
  // def_submodule only sets the attribute; registering it lets `import mvtf.io` work.
  py::module_::import("sys").attr("modules")[(std::string("mvtf.") + name).c_str()] = sub;
  return sub;
}

}  // namespace

PYBIND11_MODULE(mvtf, m) {
  namespace py = mvtf::python::py;
  m.doc() = "mvtf: multivariate transfer function design (volumes as NumPy arrays, zero-copy where possible)";
  m.attr("__version__") = MVTF_VERSION;
  mvtf::python::bind_core(m);
  auto io = submodule(m, "io", "Reading and writing volumes, label volumes, datasets and images");
  mvtf::python::bind_io(io);
  auto synth = submodule(m, "synth", "Synthetic datasets with ground truth (docs/datasets.md)");
  mvtf::python::bind_synth(synth);
  auto attributes = submodule(m, "attributes", "Derived attributes (gradient, occlusion, statistics, size; §3.2)");
  mvtf::python::bind_attributes(attributes);
  auto tf = submodule(m, "tf", "The transfer-function model: JSON files, classification");
  mvtf::python::bind_tf(tf);
  auto analysis = submodule(m, "analysis", "Histograms, PCP geometry, combination scores, Dice");
  mvtf::python::bind_analysis(analysis);
  auto guideme = submodule(m, "guideme", "GuideME (§5): boundary confidence, live-wire, TF tuning, extraction");
  mvtf::python::bind_guideme(guideme);
  auto render = submodule(m, "render", "The CPU ray caster: camera, frames as RGBA arrays, picking, colour maps");
  mvtf::python::bind_render(render);
  auto learn = submodule(m, "learn", "k-means, Gaussian mixtures (EM), 2D KDE, FastMap (§4.3)");
  mvtf::python::bind_learn(learn);
  auto sampling = submodule(m, "sampling", "Sample selection, sample-based TFs (KDE HDTF, Gaussian TFs), refinement (§4.3-4.4)");
  mvtf::python::bind_sampling(sampling);
  auto store = submodule(m, "store", "The bricked multiresolution Zarr store: build, open, read, GMM brick query (§6)");
  mvtf::python::bind_store(store);
}
