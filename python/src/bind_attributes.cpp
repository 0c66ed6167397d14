// mvtf.attributes: derived attributes by request string (src/mvtf/attributes/derive.hpp,
// §3.2), computed into the dataset in place.
#include "bindings.hpp"
#include "mvtf/attributes/derive.hpp"

namespace mvtf::python {

void bind_attributes(py::module_& m) {
  m.def(
      "derived_attribute_names",
      [](const std::string& spec) { return attributes::derived_attribute_names(attributes::parse_attribute_spec(spec)); },
      py::arg("spec"), "The attribute names `spec` adds, e.g. 'stats' -> ['mean', 'stddev'].");
  m.def(
      "derive",
      [](PyDataset& d, const std::string& spec_text, std::optional<std::string> source, py::object progress,
         std::shared_ptr<PyCancelToken> cancel) {
        const auto spec = attributes::parse_attribute_spec(spec_text);
        const std::string src =
            source ? d.attributes[*source].name : d.attributes.at(d.attributes.context_index()).name;
        CallProgress call(std::move(progress), std::move(cancel));
        // Computed on a copy of the attribute list (attributes are shared, so it is cheap):
        // a cancelled or failed derive leaves the dataset as it was.
        MultiVolume mv = d.attributes;
        call.run([&] { attributes::derive(mv, src, spec, call.progress()); });
        d.attributes = std::move(mv);
        return attributes::derived_attribute_names(spec);
      },
      py::arg("dataset"), py::arg("spec"), py::kw_only(), py::arg("source") = py::none(), MVTF_PROGRESS_ARGS,
      "Adds the attributes of `spec` (gradmag | occlusion[:R=40,eta=0.005] | stats[:rmax=8,...] | size[:...]) "
      "computed from `source` (default: the context attribute); returns their names. Releases the GIL.");
}

}  // namespace mvtf::python
