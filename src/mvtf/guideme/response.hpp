// The response function of GuideME's TF tuning (§5.3.1, eqs. 5.4–5.6):
//
//   R(I_s, I_c) = w_r * r(I_s, I_c) + (1 - w_r) * s(I_s, I_c),  subject to N_c >= N_min
//
// I_s the lasso image, I_c the dominant connected component of the classified image I_f
// (the component most frequent inside the lasso), r their binary cross-correlation
// (eq. 5.5), s a smoothness term in [-1, 0] (eq. 5.6).
#pragma once

#include <cstdint>
#include <vector>

#include "mvtf/core/slice.hpp"
#include "mvtf/imgproc/connected_components.hpp"

namespace mvtf::guideme {

struct ResponseParams {
  double w_r = 0.7;             // eq. 5.4 weight of r (§5.3.1: 0.7)
  double N_min_fraction = 0.9;  // N_min = N_min_fraction * |I_s| (§5.3.1: 90%)
};

struct Response {
  double r = 0, s = 0, R = 0;
  std::int64_t N_c = 0;  // pixels of I_c
  double N_min = 0;      // N_min_fraction * |I_s|
  bool feasible() const { return static_cast<double>(N_c) >= N_min; }
};

// Eq. 5.5: Pearson correlation of the two binary images over all their pixels; 0 when
// either is constant (its deviation is zero).
double correlation(const Image<std::uint8_t>& I_s, const Image<std::uint8_t>& I_c);

// Eq. 5.6: s = -(sum over p in P_s with I_c(p) = 1 of the number of its 8 neighbours n with
// I_c(n) = 0) / s_max, s_max = 2 |P_s|, where P_s are the non-boundary pixels of I_s
// (lasso pixels whose 8 neighbours are all in the lasso, so each stencil lies inside it).
// Only classified pixels count (p_c = 1, so each term p_c - p_cn is 0 or 1); s_max is the
// sum when |P_s| / 4 isolated pixels fill P_s (§5.3.1). 0 when P_s is empty.
double smoothness(const Image<std::uint8_t>& I_s, const Image<std::uint8_t>& I_c);

Response response(const Image<std::uint8_t>& I_s, const Image<std::uint8_t>& I_c, const ResponseParams& params = {});

// I_c: the connected component of I_f covering the most lasso pixels (ties: the lower
// label, i.e. the one met first in scan order); empty when I_f misses the lasso.
Image<std::uint8_t> dominant_component(const Image<std::uint8_t>& I_f, const Image<std::uint8_t>& I_s,
                                       imgproc::Connectivity connectivity = imgproc::Connectivity::c8);

// The same, fused and with buffers kept between calls, for the tuning loop: evaluates R of
// many classified images against one lasso image.
//
// With `slices` > 1 the classified image is a stack of that many slices (the lasso's slice
// at `lasso_slice`, x fastest, then y, then the stack) and its components are 3D (8 becomes
// 26, 4 becomes 6): I_c is the lasso slice's cross-section of the component most frequent
// inside the lasso, so a part of the component that leaves the slice and comes back onto it
// counts in I_c, as it will in the 3D extraction (§5.3.2). One slice is §5.3.1's I_c.
class ResponseEvaluator {
 public:
  ResponseEvaluator(const Image<std::uint8_t>& I_s, const ResponseParams& params,
                    imgproc::Connectivity connectivity = imgproc::Connectivity::c8, int slices = 1,
                    int lasso_slice = 0);
  // R(I_s, I_c); I_f holds `slices` slices of the lasso image's size.
  Response evaluate(const std::uint8_t* I_f);
  Response evaluate(const Image<std::uint8_t>& I_f);  // one slice
  std::int64_t lasso_pixels() const { return static_cast<std::int64_t>(lasso_.size()); }

 private:
  int w_, h_, slices_, lasso_slice_;
  ResponseParams params_;
  imgproc::Connectivity connectivity_;  // of the stack: 4/8 for one slice, 6/26 for more
  std::vector<std::int32_t> lasso_;     // pixel indices of I_s
  std::vector<std::int32_t> interior_;  // P_s
  imgproc::ComponentRuns runs_;
  std::vector<std::int32_t> labels_;  // of the lasso's slice
  std::vector<std::int64_t> votes_;
};

}  // namespace mvtf::guideme
