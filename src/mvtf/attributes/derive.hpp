// Derived attributes by name, as `mvtf derive --attr KIND[:key=value,...]` and the other
// front ends request them (§3.2):
//
//   gradmag                               -> "gradmag"   gradient magnitude (gradient.hpp)
//   occlusion[:R=40,eta=0.005]            -> "occlusion" (occlusion.hpp)
//   stats[:rmax=8,conf=0.1,normality=0.999,radius=0|1]
//                                         -> "mean", "stddev" (+ "stats_radius" with radius=1)
//                                            adaptive local statistics (local_statistics.hpp)
//   size[:range=LO-HI,min=2,max=32,levels=4,contrast=0.05,polarity=both|bright|dark]
//                                         -> "size" (size.hpp); range also as LO..HI
//   instantaneous                         -> "inst_amplitude", "inst_phase" (seismic.hpp:
//                                            envelope and phase of the analytic trace)
//   semblance[:traces=1,samples=4]        -> "semblance" (Marfurt; seismic.hpp)
//   phase_entropy[:bins=16,traces=2,samples=1]
//                                         -> "phase_entropy" of the source's instantaneous
//                                            phase (seismic.hpp)
// The seismic kinds read traces along z (time or depth); traces/samples are half-widths.
//
// Defaults are the kernels' defaults. Bounds keep a job's cost in reach: rmax 1..32,
// traces 0..16, samples 0..64, bins 2..4096 (occlusion's cost does not depend on R).
// Unknown kinds, unknown keys, malformed values and values out of bounds are
// ArgumentErrors naming the field "--attr".
#pragma once

#include <map>
#include <string>
#include <vector>

#include "mvtf/attributes/local_statistics.hpp"
#include "mvtf/attributes/occlusion.hpp"
#include "mvtf/attributes/seismic.hpp"
#include "mvtf/attributes/size.hpp"
#include "mvtf/core/multivolume.hpp"

namespace mvtf::attributes {

struct AttributeSpec {
  std::string kind;                           // gradmag | occlusion | stats | size | seismic kinds
  std::map<std::string, std::string> params;  // as written
  std::string text;                           // the request as given
};

// Parses and checks a request (kind, keys and values).
AttributeSpec parse_attribute_spec(const std::string& text);

OcclusionParams occlusion_params(const AttributeSpec& spec);
LocalStatisticsParams statistics_params(const AttributeSpec& spec);
SizeParams size_params(const AttributeSpec& spec);
SemblanceParams semblance_params(const AttributeSpec& spec);
PhaseEntropyParams phase_entropy_params(const AttributeSpec& spec);

// The names of the attributes `spec` adds, in order.
std::vector<std::string> derived_attribute_names(const AttributeSpec& spec);

// Computes `spec` from attribute `source` of `mv` and adds the results under the names
// above (ArgumentError if one exists already).
void derive(MultiVolume& mv, const std::string& source, const AttributeSpec& spec, const Progress& progress = {});

}  // namespace mvtf::attributes
