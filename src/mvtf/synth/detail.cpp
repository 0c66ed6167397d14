// Shared building blocks of the synthetic generators: smooth random fields on the sphere
// and on the grid, and size validation (see detail.hpp for the methods).
#include "mvtf/synth/detail.hpp"

#include <array>

#include "mvtf/core/error.hpp"
#include "mvtf/core/grid.hpp"

namespace mvtf::synth::detail {

namespace {
// A uniformly distributed unit vector (Marsaglia's normal-vector method).
std::array<double, 3> random_direction(Sequence& rng) {
  for (;;) {
    const double x = rng.normal(), y = rng.normal(), z = rng.normal();
    const double n = std::sqrt(x * x + y * y + z * z);
    if (n > 1e-9) return {x / n, y / n, z / n};
  }
}
}  // namespace

SphereField::SphereField(Sequence& rng, int terms, double w_lo, double w_hi) {
  double total = 0;
  for (int t = 0; t < terms; ++t) {
    const auto u = random_direction(rng);
    Term term{u[0], u[1], u[2], rng.uniform(w_lo, w_hi), rng.uniform(0, 2 * std::numbers::pi),
              rng.uniform(0.5, 1.0)};
    total += term.a;
    terms_.push_back(term);
  }
  for (auto& t : terms_) t.a /= total;
}

double SphereField::operator()(double dx, double dy, double dz) const {
  const double n = std::sqrt(dx * dx + dy * dy + dz * dz);
  const double s = n > 0 ? 1.0 / n : 0.0;
  double v = 0;
  for (const auto& t : terms_) v += t.a * std::cos(t.w * s * (dx * t.ux + dy * t.uy + dz * t.uz) + t.phi);
  return v;
}

GridField::GridField(Sequence& rng, const Index3& dims, int terms, double lambda_lo,
                     double lambda_hi) {
  std::vector<double> amp;
  double total = 0;
  for (int t = 0; t < terms; ++t) {
    const auto u = random_direction(rng);
    const double lambda = rng.uniform(lambda_lo, lambda_hi);
    const double k = 2 * std::numbers::pi / lambda;
    const double phi = rng.uniform(0, 2 * std::numbers::pi);
    const double a = rng.uniform(0.5, 1.0);
    total += a;
    amp.push_back(a);
    const std::array<double, 3> kv = {k * u[0], k * u[1], k * u[2]};
    auto table = [](double kk, std::int64_t n, std::complex<double> scale) {
      std::vector<std::complex<double>> e(static_cast<std::size_t>(n));
      for (std::int64_t i = 0; i < n; ++i) e[i] = scale * std::polar(1.0, kk * static_cast<double>(i));
      return e;
    };
    ex_.push_back(table(kv[0], dims[0], 1.0));
    ey_.push_back(table(kv[1], dims[1], 1.0));
    ez_.push_back(table(kv[2], dims[2], std::polar(a, phi)));
  }
  for (auto& e : ez_)
    for (auto& c : e) c /= total;
}

GridField::Slice GridField::slice(std::int64_t k) const {
  Slice s;
  s.f_ = this;
  for (const auto& e : ez_) s.c_.push_back(e[k]);
  return s;
}

GridField::Row GridField::Slice::row(std::int64_t j) const {
  Row r;
  r.f_ = f_;
  for (std::size_t t = 0; t < c_.size(); ++t) r.c_.push_back(c_[t] * f_->ey_[t][j]);
  return r;
}

Index3 resolve_size(const std::string& dataset, const Index3& requested, const Index3& fallback,
                    int values_per_voxel) {
  Index3 size = requested;
  for (int a = 0; a < 3; ++a) {
    if (size[a] == 0) size[a] = fallback[a];
    if (size[a] < kMinSize)
      throw ArgumentError(dataset + " needs at least " + std::to_string(kMinSize) +
                              " voxels in every dimension, got " + std::to_string(requested[0]) +
                              "x" + std::to_string(requested[1]) + "x" + std::to_string(requested[2]),
                          {}, "size");
  }
  // Each dimension is capped first so that the product cannot overflow.
  const std::uint64_t limit = memory_budget();
  const std::uint64_t bytes_per_voxel = 4ULL * static_cast<std::uint64_t>(values_per_voxel) + 2;
  std::uint64_t bytes = bytes_per_voxel;
  for (int a = 0; a < 3; ++a) {
    const auto n = static_cast<std::uint64_t>(size[a]);
    if (bytes > limit / n)
      throw ArgumentError(dataset + " of size " + std::to_string(size[0]) + "x" +
                              std::to_string(size[1]) + "x" + std::to_string(size[2]) +
                              " exceeds the allocation limit of " + std::to_string(limit) +
                              " bytes (the memory budget: --max-memory, MVTF_MAX_MEMORY)",
                          {}, "size");
    bytes *= n;
  }
  return size;
}

}  // namespace mvtf::synth::detail
