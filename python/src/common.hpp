// Shared by the binding files of the Python module `mvtf`: how library memory becomes
// NumPy arrays (and back), how long calls release the GIL with a progress callback and a
// cancellation token, and the Python-side dataset/label/volume holders.
//
// Memory layout. Volumes are x fastest and contiguous, so a C-ordered NumPy array of shape
// (z, y, x) — (z, y, x, c) for interleaved components — aliases them exactly:
//
//   library offset  i + nx * (j + ny * k)   ==   numpy a[k, j, i]  (strides nx*ny*s, nx*s, s)
//
// Arrays handed to Python alias library memory and keep its owner alive through their
// `base` (a capsule holding a shared_ptr, or the owning Python object), so no copy happens
// on the way out. On the way in a NumPy array must become library-owned memory (Volume
// owns a std::vector), which is one copy; functions that only read a volume or an image
// (metrics, live-wire, lasso images) take NumPy arrays through non-owning views and copy
// only when the dtype or the layout does not match.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mvtf/analysis/metrics.hpp"
#include "mvtf/core/dataset.hpp"
#include "mvtf/core/progress.hpp"
#include "mvtf/core/slice.hpp"

namespace mvtf::python {

namespace py = pybind11;

// ---- the Python-side holders -------------------------------------------------------

// mvtf.CancelToken: set from any Python thread while a call runs with the GIL released.
struct PyCancelToken {
  CancelToken flag{false};
};

// mvtf.Dataset. Labels are shared so that a NumPy view of them outlives reassignment.
struct PyDataset {
  std::string name, description;
  MultiVolume attributes;
  std::shared_ptr<LabelVolume> labels;
  // Spacing, origin and direction of the first attribute added to an empty dataset.
  Grid proto;

  static std::shared_ptr<PyDataset> from(Dataset&& d);
  // A library Dataset; the attributes are shared, the labels copied (Dataset holds them by
  // value).
  Dataset to_dataset() const;
};

// The attribute list as of now. Calls that release the GIL work on such a copy (it shares
// the volumes), so that another Python thread editing the dataset meanwhile cannot pull the
// list from under them.
inline MultiVolume snapshot(const PyDataset& d) { return d.attributes; }

// The grid of a C-ordered (z, y, x[, ...]) array with `proto`'s spacing, origin, direction.
Grid grid_of_shape(const py::buffer_info& info, const Grid& proto, const std::string& what);

// ---- library memory -> NumPy --------------------------------------------------------

// A capsule that keeps `owner` alive until NumPy drops the array.
template <class T>
py::capsule keep_alive(std::shared_ptr<T> owner) {
  return py::capsule(new std::shared_ptr<T>(std::move(owner)),
                     [](void* p) { delete static_cast<std::shared_ptr<T>*>(p); });
}

// (z, y, x) — or (z, y, x, components) when components > 1 — over `data`, owned by `base`.
template <class T>
py::array volume_array(T* data, const Grid& g, int components, py::handle base) {
  std::vector<py::ssize_t> shape{g.dims[2], g.dims[1], g.dims[0]};
  if (components > 1) shape.push_back(components);
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t s = sizeof(T);
  for (std::size_t i = shape.size(); i-- > 0;) {
    strides[i] = s;
    s *= shape[i];
  }
  return py::array(py::dtype::of<T>(), shape, strides, data, base);
}

// Moves `v` to the heap and returns a NumPy array of `shape` that owns it (no copy).
template <class T>
py::array adopt(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, heap->data(), owner);
}

template <class T>
py::array adopt_volume(Volume<T>&& v) {
  const Grid g = v.grid();
  return adopt(std::move(v.values()), {g.dims[2], g.dims[1], g.dims[0]});
}

// An image as (height, width); rows are the slice's higher axis (core/slice.hpp), which is
// exactly what indexing a (z, y, x) array gives: a[k] (axis z), a[:, j, :] (y), a[:, :, i] (x).
template <class T>
py::array adopt_image(Image<T>&& img) {
  const int h = img.height, w = img.width;
  return adopt(std::move(img.pixels), {h, w});
}

// ---- NumPy -> library ---------------------------------------------------------------

template <class T>
using carray = py::array_t<T, py::array::c_style | py::array::forcecast>;

// `obj` as a C-ordered array of T: itself when it is one, else a converted copy.
// ArgumentError naming `what` when it cannot be converted.
template <class T>
carray<T> to_carray(const py::handle& obj, const std::string& what) {
  auto a = carray<T>::ensure(obj);
  if (!a) throw ArgumentError("expected an array of numbers", {}, what);
  return a;
}

// obj != 0 as a C-ordered uint8 array: a selection mask (a new 0/1 array).
inline carray<std::uint8_t> nonzero_mask(const py::handle& obj, const std::string& what) {
  py::array a = py::array::ensure(obj);
  if (!a) throw ArgumentError("expected an array", {}, what);
  return to_carray<std::uint8_t>(a.attr("__ne__")(0), what);
}

// A 2D (height, width) array copied into an Image (images are small: one slice).
template <class T>
Image<T> image_from(const carray<T>& a, const std::string& what) {
  if (a.ndim() != 2) throw ArgumentError("expected a 2D (height, width) array, got " + std::to_string(a.ndim()) + "D", {}, what);
  Image<T> img(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
  std::copy(a.data(), a.data() + a.size(), img.pixels.begin());
  return img;
}

// A non-owning view of a 3D (z, y, x) array; `a` must outlive the view. `like`, if given,
// supplies spacing/origin and must have the same dims.
template <class T>
VolumeView<const T> view_of(const carray<T>& a, const std::string& what, const Grid* like = nullptr) {
  if (a.ndim() != 3) throw ArgumentError("expected a 3D (z, y, x) array, got " + std::to_string(a.ndim()) + "D", {}, what);
  Grid g = like ? *like : Grid{};
  const Index3 dims{a.shape(2), a.shape(1), a.shape(0)};
  if (like && like->dims != dims)
    throw ArgumentError("array of shape (" + std::to_string(dims[2]) + ", " + std::to_string(dims[1]) + ", " +
                            std::to_string(dims[0]) + ") does not match the grid " + like->describe(),
                        {}, what);
  g.dims = dims;
  return {a.data(), g};
}

// {'dice', 'jaccard', 'tp', 'fp', 'fn', 'tn'} of a confusion count.
py::dict confusion_dict(const Confusion& c);

// A label volume given as mvtf.Labels or as any integer array (copied to uint16 when it
// is not one already). `storage` keeps a converted array alive.
VolumeView<const Label> label_view(py::handle obj, carray<Label>& storage, const std::string& what);

// ---- long calls ---------------------------------------------------------------------

// One call's progress: the Python callback (or none) and the token. The callback runs on
// the calling thread between blocks of work (core/parallel.hpp), so it takes the GIL only
// then; it also checks for Ctrl-C. An exception raised by the callback (or a
// KeyboardInterrupt) stops the call — the library sees it as a cancellation — and is
// re-raised in Python once the call has unwound.
class CallProgress {
 public:
  CallProgress(py::object callback, std::shared_ptr<PyCancelToken> cancel);
  CallProgress(const CallProgress&) = delete;
  CallProgress& operator=(const CallProgress&) = delete;

  const Progress& progress() const { return progress_; }

  // Runs fn() with the GIL released; a cancellation caused by the callback re-raises the
  // callback's exception.
  template <class Fn>
  auto run(Fn&& fn) -> decltype(fn()) {
    try {
      py::gil_scoped_release nogil;
      return fn();
    } catch (const Cancelled&) {
      if (error_) std::rethrow_exception(error_);
      throw;
    }
  }

 private:
  void step(const std::string& stage, double fraction);

  py::object callback_;
  std::shared_ptr<PyCancelToken> cancel_;  // held: the token must outlive the call
  std::exception_ptr error_;
  Progress progress_;
};

}  // namespace mvtf::python
