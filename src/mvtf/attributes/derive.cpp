// Named derived attributes (§3.2): parses "KIND:key=value,..." requests and runs the
// kernels of gradient.hpp, occlusion.hpp, local_statistics.hpp, size.hpp and seismic.hpp
// on one attribute of a dataset.
#include "mvtf/attributes/derive.hpp"

#include <set>
#include <sstream>

#include "mvtf/attributes/gradient.hpp"
#include "mvtf/attributes/seismic.hpp"

namespace mvtf::attributes {

namespace {

const std::map<std::string, std::set<std::string>>& known_keys() {
  static const std::map<std::string, std::set<std::string>> keys = {
      {"gradmag", {}},
      {"occlusion", {"R", "eta"}},
      {"stats", {"rmax", "conf", "normality", "radius"}},
      {"size", {"range", "min", "max", "levels", "contrast", "polarity"}},
      {"instantaneous", {}},
      {"semblance", {"traces", "samples"}},
      {"phase_entropy", {"bins", "traces", "samples"}},
  };
  return keys;
}

[[noreturn]] void bad(const AttributeSpec& spec, const std::string& why) {
  throw ArgumentError("'" + spec.text + "': " + why, {}, "--attr");
}

double number(const AttributeSpec& spec, const std::string& key, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  bad(spec, key + " must be a number, got '" + text + "'");
}

int integer(const AttributeSpec& spec, const std::string& key, const std::string& text) {
  const double v = number(spec, key, text);
  if (v != static_cast<int>(v)) bad(spec, key + " must be an integer, got '" + text + "'");
  return static_cast<int>(v);
}

// A seismic window of (2·traces+1)² traces × (2·samples+1) samples per voxel: the cost
// grows with its size, so both half-widths are bounded (a 33 × 33 × 129 window at most).
constexpr int kMaxHalfTraces = 16, kMaxHalfSamples = 64;
void check_window(const AttributeSpec& spec, int half_traces, int half_samples) {
  if (half_traces < 0 || half_traces > kMaxHalfTraces || half_samples < 0 || half_samples > kMaxHalfSamples)
    bad(spec, "traces must be in 0.." + std::to_string(kMaxHalfTraces) + " and samples in 0.." +
                  std::to_string(kMaxHalfSamples));
}

template <class Fn>
void each(const AttributeSpec& spec, Fn&& fn) {
  for (const auto& [k, v] : spec.params) fn(k, v);
}

// "250-500", "-1000--200", "0.5..2e3".
Range parse_range(const AttributeSpec& spec, const std::string& text) {
  std::size_t split = text.find("..");
  std::size_t skip = 2;
  if (split == std::string::npos) {
    skip = 1;
    for (std::size_t i = 1; i < text.size(); ++i)
      if (text[i] == '-' && text[i - 1] != 'e' && text[i - 1] != 'E' && text[i - 1] != '-') {
        split = i;
        break;
      }
  }
  if (split == std::string::npos) bad(spec, "range must be LO-HI or LO..HI, got '" + text + "'");
  const double lo = number(spec, "range", text.substr(0, split)), hi = number(spec, "range", text.substr(split + skip));
  if (!(lo <= hi)) bad(spec, "range needs LO <= HI, got '" + text + "'");
  return {static_cast<float>(lo), static_cast<float>(hi)};
}

}  // namespace

AttributeSpec parse_attribute_spec(const std::string& text) {
  AttributeSpec spec;
  spec.text = text;
  const std::size_t colon = text.find(':');
  spec.kind = text.substr(0, colon);
  const auto kind = known_keys().find(spec.kind);
  if (kind == known_keys().end()) bad(spec, "unknown attribute '" + spec.kind + "' (gradmag, occlusion, stats, size, instantaneous, semblance, phase_entropy)");
  if (colon == std::string::npos) return spec;
  std::stringstream in(text.substr(colon + 1));
  std::string item;
  while (std::getline(in, item, ',')) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) bad(spec, "expected key=value, got '" + item + "'");
    const std::string key = item.substr(0, eq);
    if (!kind->second.count(key)) {
      std::string list;
      for (const auto& k : kind->second) list += (list.empty() ? "" : ", ") + k;
      bad(spec, "unknown parameter '" + key + "' for " + spec.kind + (list.empty() ? " (none)" : " (" + list + ")"));
    }
    if (!spec.params.emplace(key, item.substr(eq + 1)).second) bad(spec, "parameter '" + key + "' given twice");
  }
  // Values are checked now, before any volume is read.
  if (spec.kind == "occlusion") occlusion_params(spec);
  if (spec.kind == "stats") statistics_params(spec);
  if (spec.kind == "size") size_params(spec);
  if (spec.kind == "semblance") semblance_params(spec);
  if (spec.kind == "phase_entropy") phase_entropy_params(spec);
  return spec;
}

OcclusionParams occlusion_params(const AttributeSpec& spec) {
  OcclusionParams p;
  each(spec, [&](const std::string& k, const std::string& v) {
    if (k == "R") p.radius = integer(spec, k, v);
    if (k == "eta") p.eta = number(spec, k, v);
  });
  if (p.radius < 0) bad(spec, "R must be >= 0");
  if (!(p.eta > 0)) bad(spec, "eta must be > 0");
  return p;
}

LocalStatisticsParams statistics_params(const AttributeSpec& spec) {
  LocalStatisticsParams p;
  each(spec, [&](const std::string& k, const std::string& v) {
    if (k == "rmax") p.r_max = integer(spec, k, v);
    if (k == "conf") p.confidence = number(spec, k, v);
    if (k == "normality") p.normality_level = number(spec, k, v);
    if (k == "radius" && v != "0" && v != "1") bad(spec, "radius must be 0 or 1");
  });
  if (p.r_max < 1 || p.r_max > kMaxStatsRadius) bad(spec, "rmax must be in 1.." + std::to_string(kMaxStatsRadius));
  if (!(p.confidence > 0 && p.confidence < 1)) bad(spec, "conf must be in (0, 1)");
  if (!(p.normality_level > 0 && p.normality_level < 1)) bad(spec, "normality must be in (0, 1)");
  return p;
}

SizeParams size_params(const AttributeSpec& spec) {
  SizeParams p;
  each(spec, [&](const std::string& k, const std::string& v) {
    if (k == "range") p.intensity_range = parse_range(spec, v);
    if (k == "min") p.min_radius = number(spec, k, v);
    if (k == "max") p.max_radius = number(spec, k, v);
    if (k == "levels") p.levels_per_octave = integer(spec, k, v);
    if (k == "contrast") p.min_contrast = number(spec, k, v);
    if (k == "polarity") {
      if (v == "both")
        p.polarity = BlobPolarity::both;
      else if (v == "bright")
        p.polarity = BlobPolarity::bright;
      else if (v == "dark")
        p.polarity = BlobPolarity::dark;
      else
        bad(spec, "polarity must be both, bright or dark");
    }
  });
  try {
    scale_sigmas(p);
  } catch (const ArgumentError& e) {
    bad(spec, e.message());
  }
  return p;
}

SemblanceParams semblance_params(const AttributeSpec& spec) {
  SemblanceParams p;
  each(spec, [&](const std::string& k, const std::string& v) {
    if (k == "traces") p.half_traces = integer(spec, k, v);
    if (k == "samples") p.half_samples = integer(spec, k, v);
  });
  check_window(spec, p.half_traces, p.half_samples);
  return p;
}

PhaseEntropyParams phase_entropy_params(const AttributeSpec& spec) {
  PhaseEntropyParams p;
  each(spec, [&](const std::string& k, const std::string& v) {
    if (k == "bins") p.bins = integer(spec, k, v);
    if (k == "traces") p.half_traces = integer(spec, k, v);
    if (k == "samples") p.half_samples = integer(spec, k, v);
  });
  if (p.bins < 2 || p.bins > 4096) bad(spec, "bins must be in [2, 4096]");
  check_window(spec, p.half_traces, p.half_samples);
  return p;
}

std::vector<std::string> derived_attribute_names(const AttributeSpec& spec) {
  if (spec.kind == "gradmag") return {"gradmag"};
  if (spec.kind == "occlusion") return {"occlusion"};
  if (spec.kind == "stats") {
    const auto r = spec.params.find("radius");
    if (r != spec.params.end() && r->second == "1") return {"mean", "stddev", "stats_radius"};
    return {"mean", "stddev"};
  }
  if (spec.kind == "size") return {"size"};
  if (spec.kind == "instantaneous") return {"inst_amplitude", "inst_phase"};
  if (spec.kind == "semblance") return {"semblance"};
  if (spec.kind == "phase_entropy") return {"phase_entropy"};
  bad(spec, "unknown attribute '" + spec.kind + "'");
}

void derive(MultiVolume& mv, const std::string& source, const AttributeSpec& spec, const Progress& progress) {
  const Attribute& src = mv[source];
  const VolumeView<const float> in = src.volume->view();
  for (const std::string& name : derived_attribute_names(spec))
    if (mv.find(name)) bad(spec, "the dataset already has an attribute '" + name + "'");
  if (spec.kind == "gradmag") {
    mv.add("gradmag", gradient_magnitude(in, progress));
  } else if (spec.kind == "occlusion") {
    mv.add("occlusion", occlusion(in, occlusion_params(spec), progress));
  } else if (spec.kind == "stats") {
    LocalStatistics s = local_statistics(in, statistics_params(spec), progress);
    mv.add("mean", std::move(s.mean));
    mv.add("stddev", std::move(s.stddev));
    if (derived_attribute_names(spec).size() == 3) mv.add("stats_radius", std::move(s.radius));
  } else if (spec.kind == "size") {
    mv.add("size", size_volume(in, size_params(spec), progress));
  } else if (spec.kind == "instantaneous") {
    Volume<float> envelope(mv.grid()), phase(mv.grid());
    hilbert_envelope_phase(in, envelope.view(), phase.view(), progress);
    mv.add("inst_amplitude", std::move(envelope));
    mv.add("inst_phase", std::move(phase));
  } else if (spec.kind == "semblance") {
    const SemblanceParams p = semblance_params(spec);
    Volume<float> out(mv.grid());
    semblance(in, out.view(), p.half_traces, p.half_samples, progress);
    mv.add("semblance", std::move(out));
  } else if (spec.kind == "phase_entropy") {
    // The entropy of the source's instantaneous phase; the envelope is not kept.
    const PhaseEntropyParams p = phase_entropy_params(spec);
    Volume<float> envelope(mv.grid()), phase(mv.grid()), out(mv.grid());
    hilbert_envelope_phase(in, envelope.view(), phase.view(), progress);
    phase_entropy(phase.view(), out.view(), p.bins, p.half_traces, p.half_samples, progress);
    mv.add("phase_entropy", std::move(out));
  }
}

}  // namespace mvtf::attributes
