// Ready-made layers for renders that come without a hand-made TF: the translucent context
// TF of an attribute (tag renders, §4.5 and §5.4: the feature in the context of, e.g.,
// seismic amplitude or CT intensity).
#pragma once

#include <string>

#include "mvtf/tf/transfer_function.hpp"

namespace mvtf::render {

// A 1D TF over `attribute` on `range`. Signed data (min < 0 < max with neither end less
// than half the other, e.g. seismic amplitude): opacity grows linearly with |v| from 0 at v = 0 to `opacity` at the
// ends, coloured by the diverging "seismic" map. Otherwise: 0 up to 15% of the range, then linear to `opacity` at max,
// coloured by "gray". Group id 1, named after the attribute.
TransferFunction context_tf(const std::string& attribute, Range range, float opacity = 1);

}  // namespace mvtf::render
