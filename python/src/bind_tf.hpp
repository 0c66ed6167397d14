// Shared by the bindings that produce or consume transfer functions (tf, guideme,
// analysis): TransferFunction objects from Python values and binary TFs as the TF model's
// BinaryAndTF.
#pragma once

#include "bindings.hpp"
#include "mvtf/tf/transfer_function.hpp"

namespace mvtf::python {

// From a JSON string or a dict/list of the TF schema.
std::shared_ptr<TransferFunction> tf_from_object(const py::handle& obj, const std::string& file);
// GuideME's tuned masks as a TF of kind "binary" (group 1 named `name`), so that they can be
// saved as TF JSON and classified like any other TF.
std::shared_ptr<TransferFunction> binary_transfer_function(const BinaryTF& masks, const std::string& name);
// The masks of a binary TF; ArgumentError naming `what` for other kinds.
const BinaryTF& binary_masks(const TransferFunction& tf, const std::string& what);
py::list masks_list(const BinaryTF& tf);
// An RGBA volume as a (z, y, x, 4) uint8 array that owns it.
py::array rgba_array(Volume<Rgba8>&& v);

}  // namespace mvtf::python
