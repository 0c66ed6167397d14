// Transfer functions generated from user-selected samples (§4.3), expressed in the one TF
// model of tf/:
//
//  * KDE HDTF (§4.3.2): per adjacent attribute pair, a 2D KDE of the samples on the B × B
//    bin grid (learn/kde.hpp; Gaussian kernel, bandwidth of eq. 4.5), normalised to a peak
//    of 1; the group's pair map is that density where it exceeds the threshold (0.15), so
//    opacity follows the density and outliers fall away. Several groups share one HDTF and
//    are told apart by its ID map.
//  * Gaussian TFs on a projection (§4.3.3): FastMap (learn/fastmap.hpp) of the samples to
//    2D, k-means then EM (learn/gmm.hpp, k = 3), each component a Gaussian widget (eq.
//    4.10) of a ProjectedTF over the FastMap projection, which classifies any voxel.
#pragma once

#include <memory>
#include <vector>

#include "mvtf/learn/fastmap.hpp"
#include "mvtf/learn/gmm.hpp"
#include "mvtf/sampling/query.hpp"
#include "mvtf/tf/transfer_function.hpp"

namespace mvtf {

struct KdeTfParams {
  int bins = kDefaultBins;  // B
  double threshold = 0.15;  // on the density normalised to its peak (§4.3.2)
  double factor = 0;        // Silverman's factor of eq. 4.5; 0: 1.06 n^(-1/5)
  float opacity = 1;        // the group's opacity (pair maps carry the density shape)
};

// The HDTF axes of a sample set: its attributes in order, with the dataset ranges the
// samples were binned over, none locked.
std::vector<HdAxis> hdtf_axes(const SampleSet& samples);

// One HDTF group from samples over `axes` (which must name the samples' attributes in
// order, with ranges). ArgumentError for a mismatch, fewer than 2 axes, threshold not in
// [0, 1) or bins not in [1, kMaxTfBins].
HdGroup kde_hdtf_group(const SampleSet& samples, const std::vector<HdAxis>& axes, const TfGroup& info,
                       const KdeTfParams& params = {});

// The largest threshold at which kde_hdtf_group(samples, axes, ..., params) keeps at least
// the share `keep` of the samples (selection_coverage of the group alone; locked axes as
// the classifier reads them), instead of a threshold fixed on the density's peak: 0.15
// keeps 65 % of a skewed selection and 100 % of a compact one. ArgumentError unless keep
// is in (0, 1], and for what kde_hdtf_group refuses.
double kde_threshold_keeping(const SampleSet& samples, const std::vector<HdAxis>& axes, double keep,
                             const KdeTfParams& params = {});

// An HDTF with one group per sample set (groups[i] from samples[i]; all over the same
// attributes), named `name`, binned at params.bins. ArgumentError when the counts differ,
// the sets read different attributes, ids repeat, or there are more than kMaxHdGroups.
TransferFunction kde_transfer_function(const std::vector<SampleSet>& samples, const std::vector<TfGroup>& groups,
                                       const KdeTfParams& params = {}, const std::string& name = "kde");

// Adds a KDE group to an existing HDTF (replacing the group with the same id). The samples
// must read the TF's axes in order.
void add_kde_group(TransferFunction& tf, const SampleSet& samples, const TfGroup& info, const KdeTfParams& params = {});

struct GmmTfParams {
  GmmOptions gmm;            // k = 3, EM until the log-likelihood converges
  FastMapOptions fastmap;    // 2 dimensions
  int bins = kDefaultBins;   // quantization of the projected axes
  float opacity = 1;         // α_max of every widget (eq. 4.10)
  float cutoff = 3;          // Mahalanobis radius of each widget
  Label first_id = 1;        // component j becomes group first_id + j
  std::string group_name = "component";  // groups are named "<group_name> <j+1>"
};

struct GmmTf {
  TransferFunction tf;  // kind ProjectedTF
  GaussianMixture mixture;
  std::shared_ptr<const FastMapProjection> projection;
  std::vector<double> coordinates;  // the samples' projected (u, v), count × 2
};

// FastMap of the samples (attribute values normalised by the dataset ranges) then GMM-EM
// in the projected plane; one Gaussian widget and group per component. The projected axes
// span the widgets' bounds plus 5 % on each side, so voxels projected beyond them clamp to
// transparent edge bins. ArgumentError when there are fewer samples than components.
GmmTf gmm_transfer_function(const SampleSet& samples, const GmmTfParams& params = {}, const std::string& name = "gmm");

// The fraction of `samples` that `tf` classifies (group != 0), each at its own values: how
// much of the user's selection the generated TF keeps. The KDE threshold, relative to the
// density's peak, also drops the tail of a skewed selection, not only its outliers (a
// selection whose values pile up at one end keeps little of the rest), and the GMM's
// cutoff drops what lies far from every component; users read this to set them. Every
// input of the TF must be one of the samples' attributes (ArgumentError naming it); 0 for
// an empty set.
double selection_coverage(const TransferFunction& tf, const SampleSet& samples);

}  // namespace mvtf
