// Background derivation of attributes (§3.2) for the studio: attributes/derive.hpp's
// derive() run on a worker thread against the source attribute of the dataset's snapshot
// (shared, not copied), with progress and cancellation through core/progress.hpp; the
// results are published with DatasetState::add_attribute once the whole spec has been
// computed, so a cancelled or failed job adds nothing.
#include "server/derive_jobs.hpp"

#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>

#include "mvtf/attributes/derive.hpp"
#include "server/errors.hpp"

namespace mvtf::server {

namespace {

enum class State { queued, running, done, failed, cancelled };

const char* state_name(State s) {
  switch (s) {
    case State::queued: return "queued";
    case State::running: return "running";
    case State::done: return "done";
    case State::failed: return "failed";
    case State::cancelled: return "cancelled";
  }
  return "";
}

bool finished(State s) { return s == State::done || s == State::failed || s == State::cancelled; }

using Clock = std::chrono::steady_clock;

}  // namespace

struct DeriveJobs::Job {
  std::string id;
  std::shared_ptr<DatasetState> dataset;
  std::string source;
  attributes::AttributeSpec spec;
  std::vector<std::string> computed;  // what derive() adds
  std::vector<std::string> names;     // what they are published as
  CancelToken cancel{false};
  // Under DeriveJobs::mutex_:
  State state = State::queued;
  std::string stage;
  double fraction = 0;
  std::string error;
  Clock::time_point started{}, ended{};
};

DeriveJobs::DeriveJobs() : DeriveJobs(Limits{}) {}

DeriveJobs::DeriveJobs(Limits limits) : limits_(limits) {}

DeriveJobs::~DeriveJobs() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    for (auto& [id, j] : jobs_) j->cancel = true;
  }
  changed_.notify_all();
  if (worker_.joinable()) worker_.join();
}

json DeriveJobs::start(std::shared_ptr<DatasetState> d, const std::string& source, const std::string& spec_text,
                       const std::vector<std::string>& rename) {
  attributes::AttributeSpec spec;
  try {
    spec = attributes::parse_attribute_spec(spec_text);
  } catch (const ArgumentError& e) {  // the library names its CLI option; here it is the body's field
    throw HttpError(400, e.message(), "spec");
  }
  const auto mv = d->attributes();
  const std::string src = source.empty() ? mv->at(mv->context_index()).name : source;
  if (!mv->find(src)) throw ArgumentError("no attribute '" + src + "' to derive from", {}, "source");
  const std::vector<std::string> computed = attributes::derived_attribute_names(spec);
  if (!rename.empty() && rename.size() != computed.size())
    throw HttpError(400, "'" + spec.text + "' adds " + std::to_string(computed.size()) + " attribute(s), got " +
                             std::to_string(rename.size()) + " names",
                    "names");
  for (const auto& n : rename)
    if (n.empty() || n.size() > 64 || n.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                                          "0123456789_.-") != std::string::npos)
      throw HttpError(400, "an attribute name is 1-64 of A-Z a-z 0-9 _ . -, got '" + n + "'", "names");
  std::vector<std::string> names = rename.empty() ? computed : rename;

  std::lock_guard lock(mutex_);
  for (const auto& n : names) {
    if (mv->find(n)) throw HttpError(409, "the dataset has an attribute '" + n + "' already", "spec");
    for (const auto& q : queue_)
      if (q->dataset == d && std::find(q->names.begin(), q->names.end(), n) != q->names.end())
        throw HttpError(409, "job " + q->id + " will add '" + n + "'", "spec");
  }
  if (queue_.size() >= limits_.max_queued)
    throw HttpError(429, "too many derive jobs queued (" + std::to_string(queue_.size()) + ")", "spec");
  // The dataset's attributes with the ones the job adds (float32 each, as every attribute
  // is held) must fit the memory budget; a job that cannot finish is not started.
  try {
    (void)checked_byte_count(mv->grid().dims, mv->size() + names.size(), sizeof(float), {}, "spec");
  } catch (const FormatError& e) {
    throw HttpError(413, "with '" + spec.text + "' the dataset would not fit: " + e.message(), "spec");
  }

  auto job = std::make_shared<Job>();
  job->id = "d" + std::to_string(next_++);
  job->dataset = std::move(d);
  job->source = src;
  job->spec = std::move(spec);
  job->computed = computed;
  job->names = std::move(names);
  jobs_[job->id] = job;
  order_.push_back(job->id);
  queue_.push_back(job);
  trim();
  if (!worker_.joinable()) worker_ = std::thread([this] { work(); });
  changed_.notify_all();
  return job_json(*job);
}

const std::shared_ptr<DeriveJobs::Job>& DeriveJobs::find(const std::string& id) const {
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) throw HttpError(404, "no derive job '" + id + "'", "job");
  return it->second;
}

json DeriveJobs::status(const std::string& id) const {
  std::lock_guard lock(mutex_);
  return job_json(*find(id));
}

json DeriveJobs::list(const std::string& dataset) const {
  std::lock_guard lock(mutex_);
  json out = json::array();
  for (const auto& id : order_) {
    const Job& j = *jobs_.at(id);
    if (dataset.empty() || j.dataset->id == dataset) out.push_back(job_json(j));
  }
  return out;
}

json DeriveJobs::cancel(const std::string& id) {
  std::lock_guard lock(mutex_);
  const auto job = find(id);
  job->cancel = true;
  if (job->state == State::queued) {
    job->state = State::cancelled;
    job->ended = Clock::now();
    queue_.erase(std::find(queue_.begin(), queue_.end(), job));
    changed_.notify_all();
  }
  return job_json(*job);
}

json DeriveJobs::wait(const std::string& id) const {
  std::unique_lock lock(mutex_);
  const auto job = find(id);
  changed_.wait(lock, [&] { return finished(job->state); });
  return job_json(*job);
}

json DeriveJobs::job_json(const Job& j) const {
  const auto end = finished(j.state) ? j.ended : Clock::now();
  const double ms =
      j.state == State::queued || j.started == Clock::time_point{}
          ? 0.0
          : std::chrono::duration<double, std::milli>(end - j.started).count();
  json out = {{"id", j.id},
              {"dataset", j.dataset->id},
              {"spec", j.spec.text},
              {"source", j.source},
              {"attributes", j.names},
              {"state", state_name(j.state)},
              {"stage", j.stage},
              {"progress", j.state == State::done ? 1.0 : j.fraction},
              {"elapsed_ms", ms}};
  if (j.state == State::failed) out["error"] = j.error;
  return out;
}

// Finished jobs beyond the limit go, oldest first; queued and running ones stay.
void DeriveJobs::trim() {
  std::size_t done = 0;
  for (const auto& id : order_) done += finished(jobs_.at(id)->state) ? 1 : 0;
  for (auto it = order_.begin(); it != order_.end() && done > limits_.max_finished;) {
    if (finished(jobs_.at(*it)->state)) {
      jobs_.erase(*it);
      it = order_.erase(it);
      --done;
    } else {
      ++it;
    }
  }
}

void DeriveJobs::work() {
  // Process signals are for the server's own waiter (mvtf serve stops on SIGTERM through
  // sigwait); a worker that took one would end the process instead.
  sigset_t all;
  sigfillset(&all);
  pthread_sigmask(SIG_BLOCK, &all, nullptr);
  for (;;) {
    std::shared_ptr<Job> job;
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      job = queue_.front();
      job->state = State::running;
      job->started = Clock::now();
    }
    run(*job);
    {
      std::lock_guard lock(mutex_);
      queue_.erase(std::find(queue_.begin(), queue_.end(), job));
      job->ended = Clock::now();
      trim();
    }
    changed_.notify_all();
  }
}

void DeriveJobs::run(Job& j) {
  State state = State::done;
  std::string error;
  try {
    // Only the source: the spec's own output names may be taken in the dataset when the
    // job publishes under other names.
    const auto snapshot = j.dataset->attributes();
    MultiVolume mv(snapshot->grid());
    mv.add(j.source, (*snapshot)[j.source].volume);
    const Progress progress(
        [this, &j](const std::string& stage, double fraction) {
          std::lock_guard lock(mutex_);
          j.stage = stage;
          j.fraction = std::clamp(fraction, 0.0, 1.0);
        },
        &j.cancel);
    attributes::derive(mv, j.source, j.spec, progress);
    if (j.cancel) throw Cancelled();
    // Published only now, all or nothing. The volumes are this copy's alone (derive made
    // them), so they are moved rather than copied.
    for (std::size_t k = 0; k < j.names.size(); ++k)
      j.dataset->add_attribute(j.names[k], std::move(*mv[j.computed[k]].volume));
  } catch (const Cancelled&) {
    state = State::cancelled;
  } catch (const std::exception& e) {
    state = State::failed;
    error = e.what();
  }
  std::lock_guard lock(mutex_);
  j.state = state;
  j.error = std::move(error);
}

}  // namespace mvtf::server
