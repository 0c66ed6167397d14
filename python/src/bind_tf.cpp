// mvtf.tf: the one TF model (src/mvtf/tf) from Python. A TransferFunction is built from
// its versioned JSON (docs/tf-json.md) — a file, a string or a dict of that schema — and
// written back the same way; classify() runs any kind over a dataset.
#include "bind_tf.hpp"
#include "mvtf/core/json_limit.hpp"

#include "mvtf/tf/classify.hpp"
#include "mvtf/tf/tf_json.hpp"

namespace mvtf::python {

namespace {

nlohmann::json json_of(const py::handle& obj) {
  if (py::isinstance<py::str>(obj)) return nlohmann::json::parse(obj.cast<std::string>(), json_depth_limit("", "json"));
  const std::string text = py::module_::import("json").attr("dumps")(obj).cast<std::string>();
  return nlohmann::json::parse(text, json_depth_limit("", "json"));
}

py::list groups_of(const TransferFunction& tf) {
  py::list out;
  for (const auto& g : tf_groups(tf)) {
    py::dict d;
    d["id"] = g.id;
    d["name"] = g.name;
    d["color"] = py::make_tuple(g.color.r, g.color.g, g.color.b);
    out.append(d);
  }
  return out;
}

}  // namespace

std::shared_ptr<TransferFunction> tf_from_object(const py::handle& obj, const std::string& file) {
  try {
    return std::make_shared<TransferFunction>(tf_from_json(json_of(obj), file));
  } catch (const nlohmann::json::exception& e) {  // a syntax error, or a number out of range (406)
    throw FormatError(e.what(), file, "json");
  }
}

std::shared_ptr<TransferFunction> binary_transfer_function(const BinaryTF& masks, const std::string& name) {
  auto tf = std::make_shared<TransferFunction>();
  tf->name = name;
  BinaryAndTF b;
  b.group = TfGroup{1, name, Color{1, 0.8f, 0.2f}};
  b.masks = masks;
  tf->kind = std::move(b);
  return tf;
}

const BinaryTF& binary_masks(const TransferFunction& tf, const std::string& what) {
  const auto* b = std::get_if<BinaryAndTF>(&tf.kind);
  if (!b) throw ArgumentError(std::string("expected a binary TF, got a ") + kind_name(tf.kind) + " TF", {}, what);
  return b->masks;
}

py::array rgba_array(Volume<Rgba8>&& v) {
  const Grid g = v.grid();
  auto* heap = new std::vector<Rgba8>(std::move(v.values()));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<Rgba8>*>(p); });
  static_assert(sizeof(Rgba8) == 4);
  return py::array(py::dtype::of<std::uint8_t>(), {g.dims[2], g.dims[1], g.dims[0], std::int64_t{4}},
                   reinterpret_cast<std::uint8_t*>(heap->data()), owner);
}

py::list masks_list(const BinaryTF& tf) {
  py::list out;
  for (const auto& m : tf.masks) {
    py::dict d;
    d["attribute"] = m.attribute;
    d["range"] = py::make_tuple(m.range.min, m.range.max);
    d["bins"] = adopt(std::vector<std::uint8_t>(m.bins), {static_cast<py::ssize_t>(m.bins.size())});
    d["selected"] = m.selected_count();
    const auto span = m.selected_span();
    d["span"] = py::make_tuple(span.first, span.second);
    out.append(d);
  }
  return out;
}

void bind_tf(py::module_& m) {
  py::class_<TransferFunction, std::shared_ptr<TransferFunction>>(
      m, "TransferFunction",
      "A transfer function of any kind of the TF model (1d, 2d, combined, hdtf, binary, visibility_appearance, "
      "projected), as its JSON schema (docs/tf-json.md) describes it.")
      .def(py::init([](py::object json) { return tf_from_object(json, {}); }), py::arg("json"),
           "From a JSON string or a dict of the TF schema ({'mvtf_tf': 1, ...}); FormatError names the field.")
      .def_property_readonly("kind", [](const TransferFunction& tf) { return std::string(kind_name(tf.kind)); })
      .def_readwrite("name", &TransferFunction::name)
      .def_readonly("bins", &TransferFunction::bins)
      .def_property_readonly("groups", &groups_of, "[{'id', 'name', 'color'}] ascending by id")
      .def_property_readonly("attributes", [](const TransferFunction& tf) { return tf_attributes(tf); })
      .def("to_json", [](const TransferFunction& tf, int indent) { return tf_to_string(tf, indent); },
           py::arg("indent") = 2)
      .def("to_dict",
           [](const TransferFunction& tf) { return py::module_::import("json").attr("loads")(tf_to_string(tf, -1)); })
      .def("validate", [](const TransferFunction& tf) { validate(tf); })
      .def_property_readonly(
          "masks",
          [](const TransferFunction& tf) { return masks_list(binary_masks(tf, "masks")); },
          "binary TFs: [{'attribute', 'range', 'bins' (uint8 array, 1 = selected), 'selected', 'span'}]")
      .def("__eq__", [](const TransferFunction& a, const TransferFunction& b) { return a == b; })
      .def("__repr__", [](const TransferFunction& tf) {
        return "mvtf.tf.TransferFunction(" + std::string(kind_name(tf.kind)) + (tf.name.empty() ? "" : ", '" + tf.name + "'") + ")";
      });

  m.def("read", [](const std::string& path) { return std::make_shared<TransferFunction>(read_tf(path)); },
        py::arg("path"), "A TF file; IoError when unreadable, FormatError naming the member on bad content.");
  m.def("write", &write_tf, py::arg("path"), py::arg("tf"));
  m.def(
      "from_json", [](py::object json, const std::string& file) { return tf_from_object(json, file); },
      py::arg("json"), py::arg("file") = "", "From a JSON string or dict; `file` only names the source in errors.");

  m.def(
      "classify",
      [](const PyDataset& d, const TransferFunction& tf, bool rgba, py::object progress,
         std::shared_ptr<PyCancelToken> cancel) -> py::object {
        const MultiVolume mv = snapshot(d);
        const CompiledTF compiled = compile_tf(tf, mv);
        auto labels = std::make_shared<LabelVolume>(d.attributes.grid());
        for (const auto& g : compiled.groups()) labels->set_info(to_label_info(g));
        std::optional<Volume<Rgba8>> colours;
        if (rgba) colours.emplace(d.attributes.grid());
        CallProgress call(std::move(progress), std::move(cancel));
        call.run([&] {
          classify(compiled, mv, labels->voxels().view(), colours ? colours->view() : VolumeView<Rgba8>{},
                   call.progress());
        });
        if (!rgba) return py::cast(labels);
        return py::make_tuple(labels, rgba_array(std::move(*colours)));
      },
      py::arg("dataset"), py::arg("tf"), py::kw_only(), py::arg("rgba") = false, MVTF_PROGRESS_ARGS,
      "Labels of every voxel (the TF's groups, named and coloured); with rgba=True also the (z, y, x, 4) uint8 "
      "colours and opacities, as (labels, rgba). Releases the GIL.");
}

}  // namespace mvtf::python
