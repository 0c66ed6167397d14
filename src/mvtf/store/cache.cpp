// Brick cache with per-level page tables, a multivariate brick pool and background
// loaders (§6.1.1 after Hadwiger et al. 2012; design in cache.hpp).
#include "mvtf/store/cache.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstring>
#include <new>
#include <string>

#include "mvtf/core/error.hpp"

namespace mvtf::store {

BrickCache::BrickCache(std::shared_ptr<const Store> store, CacheOptions options)
    : store_(std::move(store)), options_(options) {
  const StoreInfo& info = store_->info();
  brick_floats_ = info.brick_voxels();
  attributes_ = info.attributes.size();
  const std::uint64_t slot_bytes = static_cast<std::uint64_t>(brick_floats_) * attributes_ * sizeof(float);
  const std::uint64_t slots = options_.budget_bytes / slot_bytes;
  if (slots < 1)
    throw ArgumentError("cache budget " + human_bytes(options_.budget_bytes) + " holds no brick: one brick location (" +
                            std::to_string(attributes_) + " attributes) takes " + human_bytes(slot_bytes),
                        store_->root().string(), "budget");
  if (slots > std::uint64_t{1} << 30)
    throw ArgumentError("cache budget " + human_bytes(options_.budget_bytes) + " exceeds 2^30 bricks of " +
                            human_bytes(slot_bytes),
                        store_->root().string(), "budget");
  slot_count_ = static_cast<std::int32_t>(slots);
  // Touched once here: first-touch page faults are slow on these machines (a 4 GiB pool
  // took 19-37 s in 4 KiB pages at load 5), and a pool that is reused never faults again.
  // Transparent huge pages make that 512 times fewer faults; where the kernel has them
  // off, madvise fails harmlessly and the pool is faulted in 4 KiB pages as before.
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  const std::size_t bytes =
      (static_cast<std::size_t>(slots * brick_floats_ * attributes_) * sizeof(float) + kHuge - 1) / kHuge * kHuge;
  pool_.reset(static_cast<float*>(std::aligned_alloc(kHuge, bytes)));
  if (!pool_) throw std::bad_alloc();
  madvise(pool_.get(), bytes, MADV_HUGEPAGE);
  std::memset(pool_.get(), 0, bytes);
  slots_ = std::make_unique<Slot[]>(static_cast<std::size_t>(slot_count_));
  for (int l = 0; l < info.levels; ++l) {
    const std::int64_t n = info.brick_count(l);
    auto t = std::make_unique<std::atomic<std::int32_t>[]>(static_cast<std::size_t>(n));
    for (std::int64_t i = 0; i < n; ++i) t[static_cast<std::size_t>(i)].store(kAbsent, std::memory_order_relaxed);
    tables_.push_back(std::move(t));
    table_sizes_.push_back(n);
  }
  queues_.resize(static_cast<std::size_t>(info.levels));

  // Pin the coarsest levels that fit the pinned share (at least the coarsest one).
  std::int32_t next = 0;
  pinned_finest_ = info.levels;
  const auto pin_budget = std::max<std::int64_t>(1, static_cast<std::int64_t>(options_.pinned_share * slot_count_));
  for (int l = info.levels - 1; l >= 0; --l) {
    const std::int64_t n = info.brick_count(l);
    if (next + n > (l == info.levels - 1 ? slot_count_ : pin_budget)) break;
    for (std::int64_t i = 0; i < n; ++i, ++next) {
      load_into(l, i, next);
      slots_[static_cast<std::size_t>(next)].pinned = true;
      tables_[static_cast<std::size_t>(l)][static_cast<std::size_t>(i)].store(next, std::memory_order_release);
    }
    pinned_finest_ = l;
  }
  if (pinned_finest_ == info.levels)
    throw ArgumentError("cache budget too small for the coarsest level (" +
                            std::to_string(info.brick_count(info.levels - 1)) + " bricks)",
                        store_->root().string(), "budget");
  for (std::int32_t s = slot_count_ - 1; s >= next; --s) free_.push_back(s);
  for (int t = 0; t < options_.loader_threads; ++t) loaders_.emplace_back([this] { loader_loop(); });
}

BrickCache::~BrickCache() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  work_cv_.notify_all();
  for (auto& t : loaders_) t.join();
}

void BrickCache::load_into(int level, std::int64_t index, std::int32_t slot) const {
  const Index3 nb = store_->info().bricks(level);
  const Index3 b = {index % nb[0], (index / nb[0]) % nb[1], index / (nb[0] * nb[1])};
  float* dst = pool_.get() + static_cast<std::size_t>(slot) * attributes_ * brick_floats_;
  for (std::size_t a = 0; a < attributes_; ++a) store_->read_brick(level, a, b, dst + a * brick_floats_);
  Slot& s = slots_[static_cast<std::size_t>(slot)];
  s.level = level;
  s.index = index;
}

const float* BrickCache::lookup(int level, const Index3& b, bool want) const {
  return lookup(level, brick_index(store_->info().bricks(level), b), want);
}

bool BrickCache::resident(int level, std::int64_t index) const {
  return tables_[static_cast<std::size_t>(level)][static_cast<std::size_t>(index)].load(std::memory_order_acquire) >= 0;
}

void BrickCache::request(int level, std::int64_t index) const {
  auto& entry = tables_[static_cast<std::size_t>(level)][static_cast<std::size_t>(index)];
  std::int32_t expected = kAbsent;
  // Only the thread that flips absent -> requested queues it: one request per brick.
  if (!entry.compare_exchange_strong(expected, kRequested, std::memory_order_acq_rel)) return;
  {
    std::lock_guard lock(mutex_);
    queues_[static_cast<std::size_t>(level)].push_back(index);
    ++requests_;
  }
  work_cv_.notify_one();
}

std::size_t BrickCache::queued_locked() const {
  std::size_t n = 0;
  for (const auto& q : queues_) n += q.size();
  return n;
}

bool BrickCache::take_locked(int& level, std::int64_t& index, std::int32_t& slot) {
  if (free_.empty()) return false;
  for (int l = static_cast<int>(queues_.size()) - 1; l >= 0; --l)
    if (!queues_[static_cast<std::size_t>(l)].empty()) {
      level = l;
      index = queues_[static_cast<std::size_t>(l)].front();
      queues_[static_cast<std::size_t>(l)].pop_front();
      slot = free_.back();
      free_.pop_back();
      ++loading_;
      return true;
    }
  return false;
}

void BrickCache::publish(int level, std::int64_t index, std::int32_t slot, const std::string& failure) {
  {
    std::lock_guard lock(mutex_);
    --loading_;
    auto& entry = tables_[static_cast<std::size_t>(level)][static_cast<std::size_t>(index)];
    if (failure.empty()) {
      slots_[static_cast<std::size_t>(slot)].last_used.store(frame_.load(std::memory_order_relaxed),
                                                             std::memory_order_relaxed);
      entry.store(slot, std::memory_order_release);
      ++loads_;
    } else {
      free_.push_back(slot);
      entry.store(kAbsent, std::memory_order_release);
      if (failed_.empty()) first_failure_ = failure;
      failed_.insert({level, index});
    }
  }
  idle_cv_.notify_all();
}

void BrickCache::loader_loop() {
  for (;;) {
    int level = -1;
    std::int64_t index = -1;
    std::int32_t slot = -1;
    {
      std::unique_lock lock(mutex_);
      work_cv_.wait(lock, [&] { return stop_ || take_locked(level, index, slot); });
      if (slot < 0) return;  // stopping
    }
    std::string failure;
    try {
      load_into(level, index, slot);
    } catch (const Error& e) {
      // A brick that cannot be read stays absent (the coarser level keeps answering) and is
      // counted; it is not retried until a frame asks for it again.
      failure = e.what();
    }
    publish(level, index, slot, failure);
  }
}

std::size_t BrickCache::load_pending() {
  std::size_t n = 0;
  for (;;) {
    int level = -1;
    std::int64_t index = -1;
    std::int32_t slot = -1;
    {
      std::lock_guard lock(mutex_);
      if (!take_locked(level, index, slot)) return n;
    }
    std::string failure;
    try {
      load_into(level, index, slot);
    } catch (const Error& e) {
      failure = e.what();
    }
    publish(level, index, slot, failure);
    n += failure.empty();
  }
}

void BrickCache::begin_frame() {
  std::unique_lock lock(mutex_);
  const std::uint64_t last = frame_.load();
  const std::size_t waiting = queued_locked();
  if (waiting > free_.size()) {
    // Evict least recently used, unpinned bricks the last frame did not touch.
    std::vector<std::pair<std::uint64_t, std::int32_t>> candidates;
    for (std::int32_t s = 0; s < slot_count_; ++s) {
      const Slot& sl = slots_[static_cast<std::size_t>(s)];
      if (sl.pinned || sl.level < 0) continue;
      const std::int32_t e =
          tables_[static_cast<std::size_t>(sl.level)][static_cast<std::size_t>(sl.index)].load(std::memory_order_relaxed);
      if (e != s) continue;  // free, or being loaded
      const std::uint64_t used = sl.last_used.load(std::memory_order_relaxed);
      if (used < last) candidates.emplace_back(used, s);
    }
    const std::size_t need = std::min(candidates.size(), waiting - free_.size());
    std::partial_sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(need), candidates.end());
    for (std::size_t i = 0; i < need; ++i) {
      const std::int32_t s = candidates[i].second;
      Slot& sl = slots_[static_cast<std::size_t>(s)];
      tables_[static_cast<std::size_t>(sl.level)][static_cast<std::size_t>(sl.index)].store(kAbsent,
                                                                                              std::memory_order_relaxed);
      sl.level = -1;
      sl.index = -1;
      free_.push_back(s);
      ++evictions_;
    }
    // What still cannot be served is dropped, finest first: those bricks fall back to
    // coarser data and are asked for again by a later frame.
    std::size_t excess = queued_locked() > free_.size() ? queued_locked() - free_.size() : 0;
    for (std::size_t l = 0; l < queues_.size() && excess > 0; ++l)
      while (!queues_[l].empty() && excess > 0) {
        tables_[l][static_cast<std::size_t>(queues_[l].back())].store(kAbsent, std::memory_order_relaxed);
        queues_[l].pop_back();
        --excess;
        ++dropped_;
      }
  }
  ++frame_;
  lock.unlock();
  work_cv_.notify_all();
}

bool BrickCache::wait_idle() const {
  std::unique_lock lock(mutex_);
  // Without loaders nothing would serve the queue: report instead of waiting.
  idle_cv_.wait(lock, [&] { return loading_ == 0 && (loaders_.empty() || queued_locked() == 0 || free_.empty()); });
  return queued_locked() == 0;
}

CacheStats BrickCache::stats() const {
  std::lock_guard lock(mutex_);
  CacheStats s;
  s.slots = static_cast<std::uint64_t>(slot_count_);
  for (std::int32_t i = 0; i < slot_count_; ++i) {
    const Slot& sl = slots_[static_cast<std::size_t>(i)];
    if (sl.level >= 0 &&
        tables_[static_cast<std::size_t>(sl.level)][static_cast<std::size_t>(sl.index)].load(std::memory_order_relaxed) == i) {
      ++s.resident;
      if (sl.pinned) ++s.pinned;
    }
  }
  s.loads = loads_;
  s.evictions = evictions_;
  s.requests = requests_;
  s.dropped_requests = dropped_;
  s.pinned_finest_level = pinned_finest_;
  s.failed_bricks = failed_.size();
  s.first_failure = first_failure_;
  return s;
}

}  // namespace mvtf::store
