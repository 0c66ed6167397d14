// Helpers shared by the binding files (see common.hpp).
#include "common.hpp"

namespace mvtf::python {

std::shared_ptr<PyDataset> PyDataset::from(Dataset&& d) {
  auto p = std::make_shared<PyDataset>();
  p->name = std::move(d.name);
  p->description = std::move(d.description);
  p->proto = d.attributes.grid();
  p->attributes = std::move(d.attributes);
  if (d.labels) p->labels = std::make_shared<LabelVolume>(std::move(*d.labels));
  return p;
}

Dataset PyDataset::to_dataset() const {
  Dataset d;
  d.name = name;
  d.description = description;
  d.attributes = attributes;
  if (labels) d.labels = *labels;
  return d;
}

py::dict confusion_dict(const Confusion& c) {
  py::dict d;
  d["dice"] = c.dice();
  d["jaccard"] = c.jaccard();
  d["tp"] = c.tp;
  d["fp"] = c.fp;
  d["fn"] = c.fn;
  d["tn"] = c.tn;
  return d;
}

Grid grid_of_shape(const py::buffer_info& info, const Grid& proto, const std::string& what) {
  if (info.ndim < 3)
    throw ArgumentError("expected a (z, y, x) array, got " + std::to_string(info.ndim) + " dimension(s)", {}, what);
  Grid g = proto;
  g.dims = {info.shape[2], info.shape[1], info.shape[0]};
  for (auto d : g.dims)
    if (d <= 0) throw ArgumentError("every dimension must be positive", {}, what);
  return g;
}

VolumeView<const Label> label_view(py::handle obj, carray<Label>& storage, const std::string& what) {
  if (py::isinstance<LabelVolume>(obj)) {
    const auto& l = obj.cast<const LabelVolume&>();
    return l.voxels().view();
  }
  if (py::isinstance<PyDataset>(obj)) {
    const auto& d = obj.cast<const PyDataset&>();
    if (!d.labels) throw ArgumentError("dataset has no label volume", {}, what);
    return d.labels->voxels().view();
  }
  py::array a = py::array::ensure(obj);
  if (!a) throw ArgumentError("expected mvtf.Labels or an integer array", {}, what);
  if (a.dtype().kind() != 'u' && a.dtype().kind() != 'i' && a.dtype().kind() != 'b')
    throw ArgumentError("label arrays must hold integers, not dtype " + py::str(py::handle(a.dtype())).cast<std::string>(), {},
                        what);
  storage = to_carray<Label>(a, what);
  return view_of<Label>(storage, what);
}

CallProgress::CallProgress(py::object callback, std::shared_ptr<PyCancelToken> cancel)
    : callback_(std::move(callback)),
      cancel_(std::move(cancel)),
      progress_([this](const std::string& stage, double fraction) { step(stage, fraction); },
                cancel_ ? &cancel_->flag : nullptr) {}

void CallProgress::step(const std::string& stage, double fraction) {
  if (error_) throw Cancelled();
  py::gil_scoped_acquire gil;
  try {
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (callback_ && !callback_.is_none()) callback_(stage, fraction);
  } catch (py::error_already_set&) {
    error_ = std::current_exception();
    throw Cancelled();
  }
}

}  // namespace mvtf::python
