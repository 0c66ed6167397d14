// The brick cache (§6.1.1, after Hadwiger et al., "Interactive volume exploration of
// petascale microscopy data streams using a visualization-driven virtual memory
// approach", TVCG 2012): a fixed memory budget split into equal slots (the brick pool),
// a page table per level mapping a brick location to its slot, and — the chapter's
// change for multivariate data — all attributes of one brick location in one slot, so
// one page-table entry answers for every attribute:
//
//   page table (level l)          brick pool (slots)
//   [b0][b1][b2]..  ──slot──►   slot s: attr 0 brick | attr 1 brick | ... | attr N-1 brick
//     -1 absent, -2 requested
//
// Requests go to background loader threads (coarser levels first), which read and decode
// a brick's attributes into a free slot and publish the page-table entry (release store;
// readers load with acquire). A lookup never blocks: it returns the slot or null.
//
// Frames. Slots are only evicted in begin_frame(), which the caller runs between frames,
// when no lookup is in flight: it evicts the least recently used bricks that the last
// frame did not touch (LRU by frame stamp) to make room for the waiting requests, and
// drops the requests that still find no slot, finest first (their bricks fall back to
// coarser data and the renderer asks again for what it still needs). Loaders write only into free slots, so loading overlaps rendering.
// The coarsest levels are loaded at construction and pinned, so some data is resident
// everywhere from the first frame on.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>
#include <set>
#include <string>
#include <vector>

#include "mvtf/store/store.hpp"

namespace mvtf::store {

struct CacheOptions {
  std::uint64_t budget_bytes = std::uint64_t{1} << 30;  // the brick pool
  // Background loaders; 0: none, requests wait for load_pending() (deterministic batch
  // rendering and tests).
  int loader_threads = 2;
  // Levels pinned from the coarsest down while they use at most this share of the slots.
  double pinned_share = 0.125;
};

struct CacheStats {
  std::uint64_t slots = 0, resident = 0, pinned = 0;
  std::uint64_t loads = 0, evictions = 0, requests = 0, dropped_requests = 0;
  int pinned_finest_level = 0;  // every level >= this one is resident
  // Bricks that could not be read (a missing or corrupt chunk): they stay absent, so the
  // frame shows a coarser level there; front ends must say so (progressive.hpp).
  std::uint64_t failed_bricks = 0;  // distinct bricks (each frame asks again)
  std::string first_failure;        // the first one's error
};

class BrickCache {
 public:
  BrickCache(std::shared_ptr<const Store> store, CacheOptions options = {});
  ~BrickCache();
  BrickCache(const BrickCache&) = delete;
  BrickCache& operator=(const BrickCache&) = delete;

  const Store& store() const { return *store_; }
  std::int64_t brick_floats() const { return brick_floats_; }  // per attribute

  // The slot of brick b at `level` (attribute a at + a * brick_floats()), or null; with
  // `request`, a missing brick is queued for loading. Thread-safe, lock-free on a hit;
  // inline, since the ray caster looks up once per sample.
  const float* lookup(int level, const Index3& b, bool request = true) const;
  const float* lookup(int level, std::int64_t brick_index, bool request = true) const {
    const std::int32_t e =
        tables_[static_cast<std::size_t>(level)][static_cast<std::size_t>(brick_index)].load(std::memory_order_acquire);
    if (e >= 0) {
      auto& used = slots_[static_cast<std::size_t>(e)].last_used;
      // Written only when it changes: a store on every sample would bounce the cache line
      // between the render threads.
      const std::uint64_t now = frame_.load(std::memory_order_relaxed);
      if (used.load(std::memory_order_relaxed) != now) used.store(now, std::memory_order_relaxed);
      return pool_.get() + static_cast<std::size_t>(e) * attributes_ * static_cast<std::size_t>(brick_floats_);
    }
    if (request && e == kAbsent) this->request(level, brick_index);
    return nullptr;
  }
  bool resident(int level, std::int64_t brick_index) const;
  void request(int level, std::int64_t brick_index) const;

  // Between frames only (no concurrent lookup): evict and drop as described above.
  void begin_frame();
  std::uint64_t frame() const { return frame_.load(); }
  // Waits until no request is waiting that a free slot could take and no load is running
  // (tests and prefetching); returns true when every request was served.
  bool wait_idle() const;

  // Serves waiting requests on the calling thread while free slots last. Safe during a
  // frame's lookups: like the loaders, it only fills free slots.
  // Returns the number of bricks loaded.
  std::size_t load_pending();

  CacheStats stats() const;

 private:
  // Takes the next request (coarsest level first) and a free slot; false when none.
  bool take_locked(int& level, std::int64_t& index, std::int32_t& slot);
  // Publishes a loaded brick, or frees its slot when `failure` (the read's error) is set.
  void publish(int level, std::int64_t index, std::int32_t slot, const std::string& failure);
  void loader_loop();
  std::size_t queued_locked() const;
  void load_into(int level, std::int64_t index, std::int32_t slot) const;

  static constexpr std::int32_t kAbsent = -1, kRequested = -2;  // page-table entries besides slots

  std::shared_ptr<const Store> store_;
  CacheOptions options_;
  std::int64_t brick_floats_ = 0;
  std::size_t attributes_ = 0;
  struct FreePool {
    void operator()(float* p) const { std::free(p); }
  };
  std::unique_ptr<float[], FreePool> pool_;  // written by the loaders into free slots only
  std::int32_t slot_count_ = 0;
  // Page tables: entry >= 0 slot, -1 absent, -2 requested.
  mutable std::vector<std::unique_ptr<std::atomic<std::int32_t>[]>> tables_;
  std::vector<std::int64_t> table_sizes_;
  struct Slot {
    std::atomic<std::uint64_t> last_used{0};
    int level = -1;
    std::int64_t index = -1;
    bool pinned = false;
  };
  mutable std::unique_ptr<Slot[]> slots_;
  std::atomic<std::uint64_t> frame_{1};
  int pinned_finest_ = 0;

  mutable std::mutex mutex_;  // queue, free list, counters below
  mutable std::condition_variable work_cv_, idle_cv_;
  mutable std::vector<std::deque<std::int64_t>> queues_;  // per level; coarsest served first
  mutable std::vector<std::int32_t> free_;
  mutable int loading_ = 0;
  mutable std::uint64_t loads_ = 0, evictions_ = 0, requests_ = 0, dropped_ = 0;
  mutable std::set<std::pair<int, std::int64_t>> failed_;  // (level, brick index)
  mutable std::string first_failure_;
  bool stop_ = false;
  std::vector<std::thread> loaders_;
};

}  // namespace mvtf::store
