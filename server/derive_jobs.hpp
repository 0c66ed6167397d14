// Derived attributes computed for an open dataset in the background (§3.2; the specs of
// attributes/derive.hpp: "gradmag", "occlusion:R=..", "stats:conf=..", "size:.."): a
// request is checked at once (spec, source attribute, names not taken), queued, and run
// by one worker thread (started by the first job, all signals blocked), one job at a
// time — the kernels are multi-threaded themselves, so a second concurrent job would only
// slow both. The client polls a job's state and progress and may cancel it; a finished
// job publishes its attributes through DatasetState::add_attribute, so slices,
// histograms and TFs see them at once while readers of the previous snapshot carry on
// undisturbed.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "server/studio.hpp"

namespace mvtf::server {

class DeriveJobs {
 public:
  struct Limits {
    std::size_t max_queued = 16;    // queued or running jobs; more is HttpError 429
    std::size_t max_finished = 64;  // finished jobs kept for polling (oldest dropped)
  };
  DeriveJobs();
  explicit DeriveJobs(Limits limits);
  ~DeriveJobs();  // cancels every job and waits for the running one
  DeriveJobs(const DeriveJobs&) = delete;
  DeriveJobs& operator=(const DeriveJobs&) = delete;

  // Queues `spec` computed from attribute `source` (the context attribute when empty).
  // `names` renames what the spec adds (one name each, in derived_attribute_names order;
  // 1-64 of [A-Za-z0-9_.-]), so e.g. two size attributes over different intensity ranges
  // can live side by side; empty keeps the spec's own names. HttpError 400 for a bad spec,
  // source or name; 409 when an attribute it would add exists or another job of this
  // dataset will add it. Returns the job's JSON (see status).
  json start(std::shared_ptr<DatasetState> d, const std::string& source, const std::string& spec,
             const std::vector<std::string>& names = {});
  // {"id", "dataset", "spec", "source", "attributes" (the names it adds), "state"
  // (queued | running | done | failed | cancelled), "stage", "progress" (0..1),
  // "elapsed_ms", "error" (failed only)}. HttpError 404 for an unknown id.
  json status(const std::string& id) const;
  // Every job kept, oldest first; only `dataset`'s unless empty.
  json list(const std::string& dataset = {}) const;
  // Cancels a queued or running job (a running one stops at its next progress step);
  // a finished job is left as it is. Returns its state afterwards.
  json cancel(const std::string& id);
  // Blocks until the job has finished (tests and scripts). Returns its state.
  json wait(const std::string& id) const;

 private:
  struct Job;
  json job_json(const Job& j) const;
  const std::shared_ptr<Job>& find(const std::string& id) const;  // under mutex_
  void work();
  void run(Job& j);
  void trim();

  Limits limits_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::vector<std::string> order_;  // ids, oldest first
  std::deque<std::shared_ptr<Job>> queue_;
  std::uint64_t next_ = 1;
  bool stop_ = false;
  std::thread worker_;  // started by the first job
};

}  // namespace mvtf::server
