// Whole-volume classification with a compiled TF (§3.1, §4.3.2, §5.3.1, §6.1.2): the
// volume is walked in slabs of whole z-slices (progress and cancellation between slabs),
// each slab split over the threads in contiguous runs that the compiled TF evaluates
// block by block.
#include "mvtf/tf/classify.hpp"

#include <algorithm>
#include <cstring>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace mvtf {

void classify(const CompiledTF& tf, const MultiVolume& mv, VolumeView<Label> labels, VolumeView<Rgba8> rgba,
              const Progress& progress) {
  const Grid& g = mv.grid();
  if (labels.data() && labels.dims() != g.dims)
    throw ArgumentError("label output " + labels.grid().describe() + " differs from the dataset grid " + g.describe());
  if (rgba.data() && rgba.dims() != g.dims)
    throw ArgumentError("RGBA output " + rgba.grid().describe() + " differs from the dataset grid " + g.describe());
  const std::vector<std::size_t> idx = tf.input_indices(mv);
  std::vector<const float*> columns;
  for (std::size_t i : idx) columns.push_back(mv.at(i).volume->data());

  const std::int64_t total = g.voxel_count();
  const std::int64_t slice = std::max<std::int64_t>(1, g.dims[0] * g.dims[1]);
  // About 4 M voxels per slab: a few progress steps on large volumes, little overhead.
  const std::int64_t slab = std::max<std::int64_t>(1, (std::int64_t{1} << 22) / slice) * slice;
  constexpr std::int64_t kGrain = 1 << 14;
  progress.step("classify", 0.0);
  for (std::int64_t begin = 0; begin < total; begin += slab) {
    const std::int64_t end = std::min(total, begin + slab);
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(begin, end, kGrain), [&](const auto& r) {
      const float* v[kMaxTfInputs];
      for (std::size_t k = 0; k < columns.size(); ++k) v[k] = columns[k] + r.begin();
      tf.evaluate(v, static_cast<std::size_t>(r.end() - r.begin()), labels.data() ? labels.data() + r.begin() : nullptr,
                  rgba.data() ? rgba.data() + r.begin() : nullptr, nullptr);
    });
    progress.step("classify", static_cast<double>(end) / static_cast<double>(total));
  }
}

BinCache::Bins BinCache::bins(const std::shared_ptr<Volume<float>>& volume, Range range, int bins) {
  if (!volume) throw ArgumentError("no attribute volume to quantize", {}, "volume");
  if (bins < 1 || bins > 65536) throw ArgumentError("bins must be in [1, 65536]", {}, "bins");
  auto result = [](const Entry& e) {
    return e.u8 ? Bins{e.u8, e.u8->data(), nullptr} : Bins{e.u16, nullptr, e.u16->data()};
  };
  // Entries of freed attributes go first (their memory, and their address may be reused).
  std::erase_if(entries_, [](const Entry& e) { return e.volume.expired(); });
  for (Entry& e : entries_)
    if (e.data == volume->data() && e.range.min == range.min && e.range.max == range.max && e.bins == bins) {
      e.used = ++clock_;
      return result(e);
    }
  if (entries_.size() >= max_entries_ && !entries_.empty())
    entries_.erase(std::min_element(entries_.begin(), entries_.end(),
                                    [](const Entry& a, const Entry& b) { return a.used < b.used; }));
  Entry e;
  e.volume = volume;
  e.data = volume->data();
  e.range = range;
  e.bins = bins;
  e.used = ++clock_;
  const auto n = static_cast<std::size_t>(volume->size());
  const float* src = volume->data();
  constexpr std::size_t kChunk = 1 << 16;
  std::vector<std::uint8_t> u8(bins <= 256 ? n : 0);
  std::vector<std::uint16_t> u16(bins <= 256 ? 0 : n);
  tbb::parallel_for(std::size_t{0}, (n + kChunk - 1) / kChunk, [&](std::size_t c) {
    const std::size_t begin = c * kChunk, m = std::min(n, begin + kChunk) - begin;
    if (bins > 256) {
      quantize_values(src + begin, m, range, bins, u16.data() + begin);
      return;
    }
    std::vector<std::uint16_t> q(m);
    quantize_values(src + begin, m, range, bins, q.data());
    std::copy(q.begin(), q.end(), u8.data() + begin);
  });
  if (bins <= 256)
    e.u8 = std::make_shared<const std::vector<std::uint8_t>>(std::move(u8));
  else
    e.u16 = std::make_shared<const std::vector<std::uint16_t>>(std::move(u16));
  entries_.push_back(std::move(e));
  return result(entries_.back());
}

void classify(const CompiledTF& tf, const MultiVolume& mv, VolumeView<Label> labels, BinCache& cache,
              const Progress& progress) {
  const Grid& g = mv.grid();
  if (!labels.data() || labels.dims() != g.dims)
    throw ArgumentError("label output " + labels.grid().describe() + " differs from the dataset grid " + g.describe());
  const std::vector<std::size_t> idx = tf.input_indices(mv);
  const auto& in = tf.inputs();
  std::vector<const float*> columns;
  std::vector<BinCache::Bins> cached;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    columns.push_back(mv.at(idx[k]).volume->data());
    // Raw inputs (projections) read the values themselves; inputs the labels do not
    // depend on are not read at all.
    cached.push_back(in[k].quantized && tf.label_input(k) ? cache.bins(mv.at(idx[k]).volume, in[k].range, in[k].bins)
                                                          : BinCache::Bins{});
  }
  const std::int64_t total = g.voxel_count();
  const std::int64_t slice = std::max<std::int64_t>(1, g.dims[0] * g.dims[1]);
  const std::int64_t slab = std::max<std::int64_t>(1, (std::int64_t{1} << 22) / slice) * slice;
  constexpr std::int64_t kGrain = CompiledTF::kBlock;
  progress.step("classify", 0.0);
  for (std::int64_t begin = 0; begin < total; begin += slab) {
    const std::int64_t end = std::min(total, begin + slab);
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(begin, end, 16 * kGrain), [&](const auto& r) {
      // One-byte bins widened per block into the two-byte form evaluate() takes.
      std::vector<std::uint16_t> wide(columns.size() * CompiledTF::kBlock);
      for (std::int64_t b = r.begin(); b < r.end(); b += kGrain) {
        const auto n = static_cast<std::size_t>(std::min(r.end(), b + kGrain) - b);
        const float* v[kMaxTfInputs];
        const std::uint16_t* q[kMaxTfInputs];
        for (std::size_t k = 0; k < columns.size(); ++k) {
          v[k] = columns[k] + b;
          q[k] = nullptr;
          if (cached[k].u16) {
            q[k] = cached[k].u16 + b;
          } else if (cached[k].u8) {
            std::uint16_t* w = wide.data() + k * CompiledTF::kBlock;
            std::copy(cached[k].u8 + b, cached[k].u8 + b + static_cast<std::int64_t>(n), w);
            q[k] = w;
          }
        }
        tf.evaluate(v, q, n, labels.data() + b, nullptr, nullptr);
      }
    });
    progress.step("classify", static_cast<double>(end) / static_cast<double>(total));
  }
}

Classification classify(const TransferFunction& tf, const MultiVolume& mv, const ClassifyOptions& options) {
  const CompiledTF c = compile_tf(tf, mv);
  Classification out;
  out.labels = LabelVolume(mv.grid());
  for (const auto& grp : c.groups()) out.labels.set_info(to_label_info(grp));
  if (options.rgba) out.rgba.emplace(mv.grid());
  classify(c, mv, out.labels.voxels().view(), out.rgba ? out.rgba->view() : VolumeView<Rgba8>{}, options.progress);
  return out;
}

AnyVolume rgba_volume_to_any(const Volume<Rgba8>& rgba) {
  AnyVolume a;
  a.grid = rgba.grid();
  a.dtype = DType::u8;
  a.components = 4;
  a.component_names = {"R", "G", "B", "A"};
  a.bytes.resize(static_cast<std::size_t>(rgba.size()) * 4);
  static_assert(sizeof(Rgba8) == 4);
  std::memcpy(a.bytes.data(), rgba.data(), a.bytes.size());
  return a;
}

}  // namespace mvtf
