// Shared by the bindings of learn/ and of the sample-based TFs built on it (sampling).
#pragma once

#include <Eigen/Core>

#include "bindings.hpp"
#include "mvtf/tf/projection.hpp"

namespace mvtf::python {

// mvtf.learn.Projection: a projection of the TF model (tf/projection.hpp), shared with the
// TFs that use it.
struct PyProjection {
  std::shared_ptr<const Projection> projection;
};

// A matrix as a new (rows, cols) array (a vector as (rows,)).
py::array eigen_array(const Eigen::MatrixXd& m);

}  // namespace mvtf::python
