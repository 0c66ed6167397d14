// The binding files of the Python module `mvtf`, one per library module; module.cpp calls
// each to fill its submodule.
#pragma once

#include "common.hpp"
#include "mvtf/analysis/histogram.hpp"
#include "mvtf/io/image.hpp"

namespace mvtf::python {

void bind_core(py::module_& m);        // mvtf: errors, CancelToken, Grid, Volume, Labels, Dataset
void bind_io(py::module_& m);          // mvtf.io
void bind_synth(py::module_& m);       // mvtf.synth
void bind_attributes(py::module_& m);  // mvtf.attributes
void bind_tf(py::module_& m);          // mvtf.tf
void bind_analysis(py::module_& m);    // mvtf.analysis
void bind_guideme(py::module_& m);     // mvtf.guideme
void bind_render(py::module_& m);      // mvtf.render
void bind_learn(py::module_& m);       // mvtf.learn
void bind_store(py::module_& m);       // mvtf.store (after analysis: returns PcpGeometry)
void bind_sampling(py::module_& m);    // mvtf.sampling (after learn and render: uses their types)

// The library DType of a NumPy dtype; ArgumentError for other kinds.
DType dtype_from_numpy(const py::dtype& dt);
// An int checked to be a label id (0..65535).
Label checked_label(int id, const std::string& what);

// A joint histogram as (counts[bx, by], xedges, yedges), like numpy.histogram2d.
py::tuple joint_histogram_tuple(Histogram2D&& h);

// An image raster as (height, width) or (height, width, channels) uint8, without a copy.
py::array raster_array(io::Raster&& r);

// The keyword arguments every long call takes: progress=None, cancel=None.
#define MVTF_PROGRESS_ARGS py::arg("progress") = py::none(), py::arg("cancel") = nullptr

}  // namespace mvtf::python
