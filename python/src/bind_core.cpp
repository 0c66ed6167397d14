// Core types of the Python module: library errors as Python exceptions, the cancellation
// token, Grid, Volume (a file's volume of any dtype), Labels and Dataset — each array
// property a zero-copy NumPy view (see common.hpp for the layout and who owns what).
#include <sstream>

#include "bindings.hpp"
#include "mvtf/core/quantize.hpp"

namespace mvtf::python {

namespace {

// The exception types live as long as the interpreter; handles are leaked on purpose so
// that no Python object is destroyed after finalisation.
struct ErrorTypes {
  py::handle error, format, io, argument, cancelled;
};
ErrorTypes& error_types() {
  static ErrorTypes t;
  return t;
}

py::handle new_exception(py::module_& m, const char* name, py::tuple bases, const char* doc) {
  const std::string full = std::string("mvtf.") + name;
  PyObject* t = PyErr_NewExceptionWithDoc(full.c_str(), doc, bases.ptr(), nullptr);
  if (!t) throw py::error_already_set();
  m.attr(name) = py::handle(t);
  return py::handle(t);
}

void raise(py::handle type, const Error& e) {
  py::object exc = type(e.what());
  exc.attr("message") = e.message();
  exc.attr("file") = e.file();
  exc.attr("field") = e.field();
  PyErr_SetObject(type.ptr(), exc.ptr());
}

void bind_errors(py::module_& m) {
  auto& t = error_types();
  t.error = new_exception(m, "Error", py::make_tuple(py::handle(PyExc_RuntimeError)),
                          "Any failure inside the mvtf library. str(e) is 'file: field: message'; the parts are "
                          "e.file, e.field and e.message.");
  t.format = new_exception(m, "FormatError", py::make_tuple(t.error),
                           "A file's content is not what its format allows.");
  t.io = new_exception(m, "IoError", py::make_tuple(t.error, py::handle(PyExc_OSError)),
                       "The operating system refused (missing file, permission, disk full).");
  t.argument = new_exception(m, "ArgumentError", py::make_tuple(t.error, py::handle(PyExc_ValueError)),
                             "A value the function cannot honour (unknown name, out-of-range index).");
  t.cancelled = new_exception(m, "Cancelled", py::make_tuple(t.error),
                              "A long call was stopped through its CancelToken.");
  py::register_exception_translator([](std::exception_ptr p) {
    const auto& types = error_types();
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Cancelled& e) {
      raise(types.cancelled, e);
    } catch (const FormatError& e) {
      raise(types.format, e);
    } catch (const IoError& e) {
      raise(types.io, e);
    } catch (const ArgumentError& e) {
      raise(types.argument, e);
    } catch (const Error& e) {
      raise(types.error, e);
    }
  });
}

template <class A>
py::tuple tuple3(const A& a) {
  return py::make_tuple(a[0], a[1], a[2]);
}

Vec3 vec3(const py::sequence& s, const char* what) {
  if (py::len(s) != 3) throw ArgumentError("expected 3 values (x, y, z)", {}, what);
  return {s[0].cast<double>(), s[1].cast<double>(), s[2].cast<double>()};
}

Grid make_grid(const py::object& spacing, const py::object& origin, const py::object& direction) {
  Grid g;
  if (!spacing.is_none()) g.spacing = vec3(spacing, "spacing");
  if (!origin.is_none()) g.origin = vec3(origin, "origin");
  if (!direction.is_none()) {
    auto rows = direction.cast<std::vector<std::vector<double>>>();
    if (rows.size() != 3) throw ArgumentError("expected a 3x3 matrix", {}, "direction");
    for (int r = 0; r < 3; ++r) {
      if (rows[r].size() != 3) throw ArgumentError("expected a 3x3 matrix", {}, "direction");
      for (int c = 0; c < 3; ++c) g.direction[r][c] = rows[r][c];
    }
  }
  return g;
}

py::list direction_list(const Grid& g) {
  py::list rows;
  for (const auto& r : g.direction) rows.append(tuple3(r));
  return rows;
}

// Copies any numeric array into an AnyVolume of the same dtype: (z, y, x) or (z, y, x, c).
AnyVolume any_from_array(py::array a, const Grid& proto) {
  if (!a.dtype().attr("isnative").cast<bool>()) a = a.attr("astype")(a.dtype().attr("newbyteorder")("="));
  const DType t = dtype_from_numpy(a.dtype());
  if (a.ndim() != 3 && a.ndim() != 4)
    throw ArgumentError("expected a (z, y, x) or (z, y, x, components) array, got " + std::to_string(a.ndim()) + "D",
                        {}, "array");
  a = py::array::ensure(a, py::array::c_style);
  AnyVolume v;
  v.grid = grid_of_shape(a.request(), proto, "array");
  v.dtype = t;
  v.components = a.ndim() == 4 ? static_cast<int>(a.shape(3)) : 1;
  if (v.components < 1) throw ArgumentError("components must be at least 1", {}, "array");
  v.bytes.resize(static_cast<std::size_t>(a.nbytes()));
  std::memcpy(v.bytes.data(), a.data(), v.bytes.size());
  return v;
}

py::array any_array(const AnyVolume& v, py::handle owner) {
  return dispatch(v.dtype, [&](auto tag) {
    using T = decltype(tag);
    return volume_array(const_cast<T*>(v.as<T>()), v.grid, v.components, owner);
  });
}

void bind_grid(py::module_& m) {
  py::class_<Grid>(m, "Grid",
                   "The sampling grid of a volume: dims (x, y, z), spacing, origin and direction (columns = the "
                   "world directions of the index axes). NumPy arrays of it have shape (z, y, x).")
      .def(py::init([](py::sequence dims, py::object spacing, py::object origin, py::object direction) {
             Grid g = make_grid(spacing, origin, direction);
             if (py::len(dims) != 3) throw ArgumentError("expected 3 dims (x, y, z)", {}, "dims");
             for (int i = 0; i < 3; ++i) g.dims[i] = dims[i].cast<std::int64_t>();
             return g;
           }),
           py::arg("dims"), py::arg("spacing") = py::none(), py::arg("origin") = py::none(),
           py::arg("direction") = py::none())
      .def_property(
          "dims", [](const Grid& g) { return tuple3(g.dims); },
          [](Grid& g, py::sequence s) {
            if (py::len(s) != 3) throw ArgumentError("expected 3 dims (x, y, z)", {}, "dims");
            for (int i = 0; i < 3; ++i) g.dims[i] = s[i].cast<std::int64_t>();
          },
          "voxels along x, y, z")
      .def_property_readonly(
          "shape", [](const Grid& g) { return py::make_tuple(g.dims[2], g.dims[1], g.dims[0]); },
          "(z, y, x): the shape of the NumPy arrays")
      .def_property(
          "spacing", [](const Grid& g) { return tuple3(g.spacing); },
          [](Grid& g, py::sequence s) { g.spacing = vec3(s, "spacing"); })
      .def_property(
          "origin", [](const Grid& g) { return tuple3(g.origin); },
          [](Grid& g, py::sequence s) { g.origin = vec3(s, "origin"); })
      .def_property(
          "direction", direction_list,
          [](Grid& g, py::object d) { g.direction = make_grid(py::none(), py::none(), d).direction; })
      .def_property_readonly("voxel_count", &Grid::voxel_count)
      .def("world", [](const Grid& g, py::sequence ijk) { return tuple3(g.world(vec3(ijk, "ijk"))); },
           py::arg("ijk"), "world position of index (i, j, k) = (x, y, z)")
      .def("same_as", &Grid::same_as)
      .def("__eq__", [](const Grid& a, const Grid& b) { return a.dims == b.dims && a.same_as(b); })
      .def("__repr__", [](const Grid& g) { return "mvtf.Grid(" + g.describe() + ")"; });
}

void bind_cancel(py::module_& m) {
  py::class_<PyCancelToken, std::shared_ptr<PyCancelToken>>(
      m, "CancelToken",
      "Pass as cancel= to a long call; cancel() from another thread (or from the progress callback) makes the "
      "call raise mvtf.Cancelled at its next progress step.")
      .def(py::init<>())
      .def("cancel", [](PyCancelToken& t) { t.flag.store(true); })
      .def("reset", [](PyCancelToken& t) { t.flag.store(false); })
      .def_property_readonly("cancelled", [](const PyCancelToken& t) { return t.flag.load(); });
}

void bind_volume(py::module_& m) {
  py::class_<AnyVolume, std::shared_ptr<AnyVolume>>(
      m, "Volume",
      "A volume as a file holds it: any scalar dtype, `components` interleaved values per voxel, a grid, and "
      "slope/intercept (physical = stored * slope + intercept). `array` is a writable zero-copy view of shape "
      "(z, y, x), or (z, y, x, components).")
      .def(py::init([](py::array array, py::object spacing, py::object origin, py::object direction,
                       std::vector<std::string> component_names, double slope, double intercept) {
             AnyVolume v = any_from_array(std::move(array), make_grid(spacing, origin, direction));
             if (!component_names.empty() && static_cast<int>(component_names.size()) != v.components)
               throw ArgumentError(std::to_string(component_names.size()) + " component names for " +
                                       std::to_string(v.components) + " components",
                                   {}, "component_names");
             v.component_names = std::move(component_names);
             v.slope = slope;
             v.intercept = intercept;
             return std::make_shared<AnyVolume>(std::move(v));
           }),
           "Copies `array` ((z, y, x) or (z, y, x, components); uint8..float64) into a new volume.",
           py::arg("array"), py::arg("spacing") = py::none(), py::arg("origin") = py::none(),
           py::arg("direction") = py::none(), py::arg("component_names") = std::vector<std::string>{},
           py::arg("slope") = 1.0, py::arg("intercept") = 0.0)
      .def_property_readonly("array", [](py::object self) { return any_array(self.cast<const AnyVolume&>(), self); })
      .def_property("grid", [](const AnyVolume& v) { return v.grid; },
                    [](AnyVolume& v, const Grid& g) {
                      if (g.dims != v.grid.dims) throw ArgumentError("the new grid must keep the dims", {}, "grid");
                      v.grid = g;
                    })
      .def_property_readonly("spacing", [](const AnyVolume& v) { return tuple3(v.grid.spacing); })
      .def_property_readonly("origin", [](const AnyVolume& v) { return tuple3(v.grid.origin); })
      .def_property_readonly("dtype", [](const AnyVolume& v) { return std::string(dtype_name(v.dtype)); })
      .def_readonly("components", &AnyVolume::components)
      .def_readwrite("slope", &AnyVolume::slope)
      .def_readwrite("intercept", &AnyVolume::intercept)
      .def_readwrite("component_names", &AnyVolume::component_names)
      .def(
          "to_float",
          [](const AnyVolume& v, int component) {
            if (component < 0 || component >= v.components)
              throw ArgumentError("component " + std::to_string(component) + " out of range (" +
                                      std::to_string(v.components) + " components)",
                                  {}, "component");
            return adopt_volume(v.to_float(component));
          },
          py::arg("component") = 0, "Component as float32 physical values (a new array: converted, so copied).")
      .def("__repr__", [](const AnyVolume& v) {
        return "mvtf.Volume(" + std::string(dtype_name(v.dtype)) + ", " + std::to_string(v.components) +
               " component(s), " + v.grid.describe() + ")";
      });
}

void bind_labels(py::module_& m) {
  py::class_<LabelInfo>(m, "LabelInfo", "Name and colour of one label id.")
      .def(py::init([](int id, std::string name, std::array<std::uint8_t, 3> color) {
             return LabelInfo{checked_label(id, "id"), std::move(name), color};
           }),
           py::arg("id"), py::arg("name") = "", py::arg("color") = std::array<std::uint8_t, 3>{255, 255, 255})
      .def_readonly("id", &LabelInfo::id)
      .def_readwrite("name", &LabelInfo::name)
      .def_readwrite("color", &LabelInfo::color)
      .def("__repr__", [](const LabelInfo& i) {
        return "mvtf.LabelInfo(" + std::to_string(i.id) + ", '" + i.name + "')";
      });

  py::class_<LabelVolume, std::shared_ptr<LabelVolume>>(
      m, "Labels",
      "A label volume: one uint16 id per voxel (0 = unlabelled) and a table naming and colouring the ids. "
      "`array` is a writable zero-copy (z, y, x) uint16 view.")
      .def(py::init([](py::array array, py::object spacing, py::object origin, py::object direction, py::dict names) {
             carray<Label> storage;
             const auto view = label_view(array, storage, "array");
             Grid g = make_grid(spacing, origin, direction);
             g.dims = view.dims();
             auto l = std::make_shared<LabelVolume>(
                 Volume<Label>(g, std::vector<Label>(view.data(), view.data() + view.size())));
             for (auto [k, v] : names) {
               const Label id = checked_label(k.cast<int>(), "names");
               if (py::isinstance<py::str>(v))
                 l->set_info({id, v.cast<std::string>(), default_label_color(id)});
               else
                 l->set_info(v.cast<LabelInfo>());
             }
             return l;
           }),
           "Copies an integer (z, y, x) array (converted to uint16). names: {id: name or LabelInfo}.",
           py::arg("array"), py::arg("spacing") = py::none(), py::arg("origin") = py::none(),
           py::arg("direction") = py::none(), py::arg("names") = py::dict())
      .def_property_readonly("array",
                             [](py::object self) {
                               auto& l = self.cast<LabelVolume&>();
                               return volume_array(l.voxels().data(), l.grid(), 1, self);
                             })
      .def_property_readonly("grid", [](const LabelVolume& l) { return l.grid(); })
      .def_property_readonly("infos", &LabelVolume::infos)
      .def_property_readonly("names",
                             [](const LabelVolume& l) {
                               py::dict d;
                               for (const auto& i : l.infos()) d[py::int_(i.id)] = i.name;
                               return d;
                             })
      .def(
          "set_info",
          [](LabelVolume& l, int id, std::string name, std::optional<std::array<std::uint8_t, 3>> color) {
            const Label lid = checked_label(id, "id");
            l.set_info({lid, std::move(name), color ? *color : default_label_color(lid)});
          },
          py::arg("id"), py::arg("name"), py::arg("color") = py::none())
      .def("present_ids", &LabelVolume::present_ids, "ids that occur in the voxels, ascending, 0 excluded")
      .def("__repr__", [](const LabelVolume& l) {
        return "mvtf.Labels(" + l.grid().describe() + ", " + std::to_string(l.infos().size()) + " named ids)";
      });
}

// Rebuilds the attribute list, e.g. after voxels were written through a view (so the
// ranges are recomputed) or to drop one attribute.
void rebuild(PyDataset& d, const std::string& drop = {}) {
  MultiVolume mv(d.attributes.grid());
  const std::string context = d.attributes.empty() ? "" : d.attributes.at(d.attributes.context_index()).name;
  for (const auto& a : d.attributes.attributes())
    if (a.name != drop) mv.add(a.name, a.volume);
  if (!mv.empty() && context != drop) mv.set_context(context);
  d.attributes = std::move(mv);
}

void add_attribute(PyDataset& d, const std::string& name, py::object array) {
  auto a = to_carray<float>(array, name);
  if (a.ndim() != 3) throw ArgumentError("expected a (z, y, x) array, got " + std::to_string(a.ndim()) + "D", {}, name);
  const Grid g = grid_of_shape(a.request(), d.attributes.empty() ? d.proto : d.attributes.grid(), name);
  if (!d.attributes.empty() && g.dims != d.attributes.grid().dims)
    throw ArgumentError("array of shape (" + std::to_string(g.dims[2]) + ", " + std::to_string(g.dims[1]) + ", " +
                            std::to_string(g.dims[0]) + ") differs from the dataset grid " +
                            d.attributes.grid().describe(),
                        {}, name);
  d.attributes.add(name, Volume<float>(g, std::vector<float>(a.data(), a.data() + a.size())));
}

py::array attribute_array(const PyDataset& d, const std::string& name) {
  const Attribute& a = d.attributes[name];
  return volume_array(a.volume->data(), a.volume->grid(), 1, keep_alive(a.volume));
}

void bind_dataset(py::module_& m) {
  py::class_<PyDataset, std::shared_ptr<PyDataset>>(
      m, "Dataset",
      "A multivariate dataset: named float32 attributes on one grid (each with its value range), one of them the "
      "context attribute, optionally a label volume. ds[name] is a writable zero-copy (z, y, x) view of an "
      "attribute; call refresh_ranges() after writing through one.")
      .def(py::init([](py::dict attributes, py::object spacing, py::object origin, py::object direction,
                       std::string name, std::shared_ptr<LabelVolume> labels, std::optional<std::string> context,
                       std::string description) {
             auto d = std::make_shared<PyDataset>();
             d->proto = make_grid(spacing, origin, direction);
             d->name = std::move(name);
             d->description = std::move(description);
             for (auto [k, v] : attributes) add_attribute(*d, k.cast<std::string>(), py::reinterpret_borrow<py::object>(v));
             if (context) d->attributes.set_context(*context);
             if (labels) {
               if (d->attributes.empty() || labels->grid().dims != d->attributes.grid().dims)
                 throw ArgumentError("label volume " + labels->grid().describe() + " does not match the dataset grid " +
                                         d->attributes.grid().describe(),
                                     {}, "labels");
               d->labels = std::move(labels);
             }
             return d;
           }),
           "attributes: {name: (z, y, x) array}, each copied to float32 in insertion order.",
           py::arg("attributes") = py::dict(), py::kw_only(), py::arg("spacing") = py::none(),
           py::arg("origin") = py::none(), py::arg("direction") = py::none(), py::arg("name") = "",
           py::arg("labels") = nullptr, py::arg("context") = py::none(), py::arg("description") = "")
      .def_readwrite("name", &PyDataset::name)
      .def_readwrite("description", &PyDataset::description)
      .def_property_readonly("grid", [](const PyDataset& d) { return d.attributes.empty() ? d.proto : d.attributes.grid(); })
      .def_property_readonly("shape", [](const PyDataset& d) {
        const auto& g = d.attributes.grid();
        return py::make_tuple(g.dims[2], g.dims[1], g.dims[0]);
      })
      .def_property_readonly("spacing", [](const PyDataset& d) {
        return tuple3(d.attributes.empty() ? d.proto.spacing : d.attributes.grid().spacing);
      })
      .def_property_readonly("origin", [](const PyDataset& d) {
        return tuple3(d.attributes.empty() ? d.proto.origin : d.attributes.grid().origin);
      })
      .def_property_readonly("names", [](const PyDataset& d) { return d.attributes.names(); })
      .def("keys", [](const PyDataset& d) { return d.attributes.names(); })
      .def_property(
          "context",
          [](const PyDataset& d) -> py::object {
            if (d.attributes.empty()) return py::none();
            return py::str(d.attributes.at(d.attributes.context_index()).name);
          },
          [](PyDataset& d, const std::string& name) { d.attributes.set_context(name); })
      .def_property(
          "labels", [](const PyDataset& d) { return d.labels; },
          [](PyDataset& d, std::shared_ptr<LabelVolume> l) {
            if (l && (d.attributes.empty() || l->grid().dims != d.attributes.grid().dims))
              throw ArgumentError("label volume " + l->grid().describe() + " does not match the dataset grid " +
                                      d.attributes.grid().describe(),
                                  {}, "labels");
            d.labels = std::move(l);
          })
      .def("__getitem__", &attribute_array, py::arg("name"))
      .def("__setitem__", [](PyDataset& d, const std::string& name, py::object a) {
        if (d.attributes.find(name)) rebuild(d, name);
        add_attribute(d, name, std::move(a));
      })
      .def("__delitem__", [](PyDataset& d, const std::string& name) {
        (void)d.attributes[name];
        rebuild(d, name);
      })
      .def("add", &add_attribute, py::arg("name"), py::arg("array"),
           "Adds a (z, y, x) array (copied to float32) as a new attribute.")
      .def("__contains__", [](const PyDataset& d, const std::string& n) { return d.attributes.find(n).has_value(); })
      .def("__len__", [](const PyDataset& d) { return d.attributes.size(); })
      .def("__iter__", [](const PyDataset& d) { return py::iter(py::cast(d.attributes.names())); })
      .def(
          "range", [](const PyDataset& d, const std::string& n) {
            const Range r = d.attributes[n].range;
            return py::make_tuple(r.min, r.max);
          },
          py::arg("name"), "finite (min, max) of the attribute (as of its last add or refresh_ranges())")
      .def(
          "robust_range",
          [](const PyDataset& d, const std::string& n, double lo, double hi) {
            const Range r = robust_range(d.attributes[n].volume->view(), lo, hi);
            return py::make_tuple(r.min, r.max);
          },
          py::arg("name"), py::arg("lo_percent") = 1.0, py::arg("hi_percent") = 99.0)
      .def("refresh_ranges", [](PyDataset& d) { rebuild(d); },
           "Recomputes every attribute's value range (after writing through a view).")
      .def(
          "to_volume",
          [](const PyDataset& d, std::optional<std::string> name) {
            if (name) return std::make_shared<AnyVolume>(to_any(*d.attributes[*name].volume));
            std::vector<const Volume<float>*> parts;
            for (const auto& a : d.attributes.attributes()) parts.push_back(a.volume.get());
            if (parts.empty()) throw ArgumentError("the dataset has no attributes", {}, "name");
            if (parts.size() == 1) return std::make_shared<AnyVolume>(to_any(*parts[0]));
            AnyVolume v = interleave(parts);
            v.component_names = d.attributes.names();
            return std::make_shared<AnyVolume>(std::move(v));
          },
          py::arg("name") = py::none(),
          "One attribute, or all as interleaved components, as a new Volume (a copy) for the volume writers.")
      .def("__repr__", [](const PyDataset& d) {
        std::ostringstream s;
        s << "mvtf.Dataset('" << d.name << "', " << (d.attributes.empty() ? d.proto : d.attributes.grid()).describe()
          << ", attributes [";
        const auto names = d.attributes.names();
        for (std::size_t i = 0; i < names.size(); ++i) s << (i ? ", " : "") << names[i];
        s << "]" << (d.labels ? ", labels" : "") << ")";
        return s.str();
      });
}

}  // namespace

DType dtype_from_numpy(const py::dtype& dt) {
  const char kind = dt.kind();
  const auto size = dt.itemsize();
  if (kind == 'u' || kind == 'b') {
    if (size == 1) return DType::u8;
    if (size == 2) return DType::u16;
    if (size == 4) return DType::u32;
    if (size == 8) return DType::u64;
  } else if (kind == 'i') {
    if (size == 1) return DType::i8;
    if (size == 2) return DType::i16;
    if (size == 4) return DType::i32;
    if (size == 8) return DType::i64;
  } else if (kind == 'f') {
    if (size == 4) return DType::f32;
    if (size == 8) return DType::f64;
  }
  throw ArgumentError("unsupported dtype " + py::str(py::handle(dt)).cast<std::string>() +
                          " (use uint8..uint64, int8..int64, float32 or float64)",
                      {}, "dtype");
}

Label checked_label(int id, const std::string& what) {
  if (id < 0 || id > 65535) throw ArgumentError("label id " + std::to_string(id) + " is not in [0, 65535]", {}, what);
  return static_cast<Label>(id);
}

void bind_core(py::module_& m) {
  bind_errors(m);
  bind_cancel(m);
  bind_grid(m);
  bind_volume(m);
  bind_labels(m);
  bind_dataset(m);
}

}  // namespace mvtf::python
