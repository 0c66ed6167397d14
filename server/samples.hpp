// The studio's sample selection and sample-based TFs (§4.3, docs/http-api.md "Samples"):
// per dataset, the voxels the user selected on slices (lasso, magic wand, brush; modes
// new/add/remove; sampling/selection.hpp), kept as one mask per slice so selections on
// several slices add up; their PCP layer (analysis/pcp.hpp); the KDE HDTF and the GMM
// Gaussian TFs generated from them (sampling/generate.hpp) as TF JSON for the browser to
// edit and put as a feature; and spatial refinement of TF groups into segment groups
// (§4.4, sampling/refine.hpp).
#pragma once

#include <string>

#include "server/scene3d.hpp"
#include "server/studio.hpp"

namespace mvtf::server {

// body: {"axis", "index", "tool": "lasso"|"wand"|"brush", "mode": "new"|"add"|"remove",
//        "polygon" (lasso) | "stroke" (wand, brush), "attribute" (wand; default the
//        context), "K", "T", "radius", "threshold" (wand), "radius" (brush)}.
// "new" clears the selections of every slice. Returns samples_json.
json select_samples(const Studio& studio, const DatasetState& d, const json& body);
void clear_samples(const DatasetState& d);
// {"count", "slices": [{"axis", "index", "pixels"}], "pcp": PCP layer of the samples over
//  `order` (empty: every attribute) at `bins`, {"attributes", "bins", "pair", "from", "to", "intensity"}}
json samples_json(const DatasetState& d, const std::vector<std::string>& order, int bins);
// The selection on one slice as RGBA PNG (selected pixels opaque yellow).
std::vector<std::uint8_t> samples_png(const DatasetState& d, Axis axis, std::int64_t index);

// The PCP of the whole volume over `order` (axes with 1D histograms, the context layer)
// plus one layer per group of feature `fid` (classified by its TF), as pcp_to_json.
json volume_pcp(const DatasetState& d, const std::vector<std::string>& order, int bins, const std::string& fid);

// KDE HDTF from the samples: body {"attributes", "locked": [names], "threshold", "bins",
// "group": {"id", "name", "color"}} -> {"tf": TF JSON, "samples": n}.
json kde_tf(const DatasetState& d, const json& body);
// Gaussian TFs on FastMap: body {"attributes", "k", "first_id", "cutoff", "opacity"} ->
// {"tf", "points": [[u, v]...] (at most 4000), "components": [{"group", "weight", "mean",
// "covariance"}]}.
json gmm_tf(const DatasetState& d, const json& body);

// §4.4: body {"tool": "pick"|"lasso3d"|"brush", "mode", "group" (target; absent or 0 with
// mode new: a new segment group named "name"), "from": [TF group ids] (default: every
// feature's groups), "points"+"view" (pick), "polygon"+"view" (lasso3d),
// "axis"+"index"+"stroke"+"radius" (brush), "closing" (default true)}.
// Returns Groups + {"group", "voxels", "seeds"}.
json refine_region(Studio& studio, DatasetState& d, Scene3D& scene, const json& body);

}  // namespace mvtf::server
