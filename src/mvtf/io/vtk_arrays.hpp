// Private to io: what the .vti and legacy .vtk readers share about their arrays (names of a
// vector's elements, and which arrays a read returns). Implemented in vtk_image.cpp.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "mvtf/io/vtk_image.hpp"

namespace mvtf::io::detail {

// NAME for a scalar array; NAME_<given(c)> where the file names element c, else NAME_X/_Y/_Z
// for three elements (ParaView's names), NAME_0, NAME_1, ... otherwise.
std::vector<std::string> vtk_component_names(const std::string& name, int components,
                                             const std::function<std::string(int)>& given);

// `array` in its own type; with `array` empty the only array, or every array as float32
// components. read(i) returns array i with its component names.
AnyVolume vtk_select(const std::vector<VtkArrayInfo>& arrays, const std::string& array, const std::string& path,
                     const std::function<AnyVolume(std::size_t)>& read);

}  // namespace mvtf::io::detail
