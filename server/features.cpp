// TF features (features.hpp): the studio's link from the TF model (tf/, docs/tf-json.md)
// to its groups. A PUT compiles the TF against the dataset (compile_tf), classifies the
// whole volume with the multi-threaded classifier (tf/classify.hpp) into a scratch label
// buffer reused across edits, then merges it into the working labels in one pass that
// also records the undo diff: only voxels that are unlabelled or belong to the feature's
// previous groups change, so the undo record holds the changed voxels and the feature
// table before and after (memory in proportion to the change, no whole-volume copy).
#include "server/features.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <mutex>
#include <utility>

#include "mvtf/tf/classify.hpp"
#include "mvtf/tf/tf_json.hpp"
#include "server/errors.hpp"

namespace mvtf::server {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// One classification buffer per dataset, reused by every PUT (a drag sends many), and the
// bins of the attributes the TFs read (each quantized on the first PUT that reads it; one
// byte per voxel and attribute for up to 256 bins); its mutex also serialises PUTs of one
// dataset, so a later drag step is never overtaken.
struct Scratch {
  std::mutex mutex;
  std::vector<Label> labels;
  BinCache bins;
};

std::shared_ptr<Scratch> scratch_for(const std::string& dataset) {
  static std::mutex m;
  static std::map<std::string, std::shared_ptr<Scratch>> all;
  std::lock_guard lock(m);
  auto& s = all[dataset];
  if (!s) s = std::make_shared<Scratch>();
  return s;
}

std::vector<Label> ids_of(const json& feature) {
  std::vector<Label> out;
  for (const auto& g : feature.at("groups")) out.push_back(g.get<Label>());
  return out;
}

// Writes `next` into `labels` where the current label is writable, in parallel chunks
// whose diffs are appended to `e` in voxel order. Returns the voxels per label id of the
// whole volume afterwards (what Groups reports). Counts go by runs of equal labels
// (labels are spatially coherent: a handful of runs per row), so the loop carries no
// increment of one table entry from voxel to voxel.
std::vector<std::int64_t> merge(std::vector<Label>& labels, const std::vector<Label>& next,
                                const std::vector<std::uint8_t>& writable, LabelEdit& e) {
  struct Part {
    std::vector<std::int64_t> offsets;
    std::vector<Label> before, after;
    std::vector<std::pair<Label, std::int64_t>> counts;
  };
  constexpr std::size_t kChunk = 1 << 20;
  const std::size_t n = labels.size(), chunks = (n + kChunk - 1) / kChunk;
  std::vector<Part> parts(chunks);
  tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
    Part& p = parts[c];
    // Per thread, all zeros between chunks (only the ids a chunk touched are reset).
    thread_local std::vector<std::int64_t> count(65536, 0);
    std::vector<Label> touched;
    const std::size_t begin = c * kChunk, end = std::min(n, (c + 1) * kChunk);
    Label run_id = 0;
    std::int64_t run = 0;
    auto flush = [&] {
      if (run == 0) return;
      if (count[run_id] == 0) touched.push_back(run_id);
      count[run_id] += run;
    };
    constexpr std::size_t kSpan = 64;
    for (std::size_t s = begin; s < end; s += kSpan) {
      const std::size_t s_end = std::min(end, s + kSpan);
      // Most spans hold the run's label both now and in the classification: then every
      // voxel stays (it becomes either of the two) and the run grows, one vectorised test.
      unsigned other = 0;
      for (std::size_t i = s; i < s_end; ++i) other |= static_cast<unsigned>((labels[i] ^ run_id) | (next[i] ^ run_id));
      if (other == 0) {
        run += static_cast<std::int64_t>(s_end - s);
        continue;
      }
      for (std::size_t i = s; i < s_end; ++i) {
        const Label cur = labels[i];
        const Label now = writable[cur] ? next[i] : cur;
        if (now != cur) {
          p.offsets.push_back(static_cast<std::int64_t>(i));
          p.before.push_back(cur);
          p.after.push_back(now);
          labels[i] = now;
        }
        if (now != run_id) {
          flush();
          run_id = now;
          run = 0;
        }
        ++run;
      }
    }
    flush();
    for (Label id : touched) {
      p.counts.emplace_back(id, count[id]);
      count[id] = 0;
    }
  });
  std::size_t changed = e.offsets.size();
  for (const auto& p : parts) changed += p.offsets.size();
  e.offsets.reserve(changed);  // one allocation each, not a doubling per part
  e.before.reserve(changed);
  e.after.reserve(changed);
  std::vector<std::int64_t> counts(65536, 0);
  for (auto& p : parts) {
    e.offsets.insert(e.offsets.end(), p.offsets.begin(), p.offsets.end());
    e.before.insert(e.before.end(), p.before.begin(), p.before.end());
    e.after.insert(e.after.end(), p.after.begin(), p.after.end());
    for (const auto& [id, k] : p.counts) counts[id] += k;
  }
  return counts;
}

}  // namespace

void check_feature_id(const std::string& fid) {
  const bool ok = !fid.empty() && fid.size() <= 32 && std::all_of(fid.begin(), fid.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
  if (!ok) throw HttpError(400, "a feature id is 1-32 letters, digits, '_' or '-'", "feature");
}

void record_edit(DatasetState& d, LabelEdit e, std::size_t max_undo) {
  d.undo.push_back(std::move(e));
  if (d.undo.size() > max_undo) d.undo.erase(d.undo.begin());
  d.redo.clear();
  ++d.version;
}

std::vector<Label> feature_groups(const DatasetState& d, const std::string& fid) {
  std::vector<Label> out;
  for (const auto& [id, f] : d.features.items())
    if (fid.empty() || id == fid)
      for (Label g : ids_of(f)) out.push_back(g);
  return out;
}

json put_feature(Studio& studio, DatasetState& d, const std::string& fid, const json& tf_json) {
  check_feature_id(fid);
  const auto t0 = std::chrono::steady_clock::now();
  const TransferFunction tf = tf_from_json(tf_json, "tf");
  const auto mv = d.attributes();
  const CompiledTF compiled = compile_tf(tf, *mv);
  const std::vector<TfGroup> groups = tf_groups(tf);

  const auto scratch = scratch_for(d.id);
  std::lock_guard serial(scratch->mutex);
  const Grid& grid = mv->grid();
  scratch->labels.resize(static_cast<std::size_t>(grid.voxel_count()));
  const auto tc = std::chrono::steady_clock::now();
  // Outside the labels' lock: slices and frames keep reading while this classifies.
  classify(compiled, *mv, VolumeView<Label>(scratch->labels.data(), grid), scratch->bins);
  const double classify_ms = ms_since(tc);

  const auto tm = std::chrono::steady_clock::now();
  std::map<Label, std::int64_t> voxels;
  std::vector<std::int64_t> counts;
  std::uint64_t counted_at = 0;
  {
    std::unique_lock lock(d.mutex);
    std::vector<Label> old;
    if (d.features.contains(fid)) old = ids_of(d.features[fid]);
    for (const auto& g : groups) {
      const bool mine = std::find(old.begin(), old.end(), g.id) != old.end();
      if (!mine && d.labels.info(g.id))
        throw HttpError(409, "group " + std::to_string(g.id) + " already belongs to another feature or segment group",
                        "tf.groups");
    }
    std::vector<std::uint8_t> writable(65536, 0);
    writable[0] = 1;
    for (Label g : old) writable[g] = 1;

    LabelEdit e;
    e.what = "feature " + fid;
    e.infos_before = d.labels.infos();
    e.hidden_before = d.hidden;
    e.features_before = {{fid, d.features.contains(fid) ? std::move(d.features[fid]) : json(nullptr)}};
    counts = merge(d.labels.voxels().values(), scratch->labels, writable, e);
    // The group table: the feature's old groups out, its current groups in (named and
    // coloured by the TF).
    std::vector<LabelInfo> infos = d.labels.infos();
    std::erase_if(infos, [&](const LabelInfo& i) { return writable[i.id] != 0; });
    replace_infos(d.labels, infos);
    json ids = json::array();
    for (const auto& g : groups) {
      d.labels.set_info(to_label_info(g));
      ids.push_back(g.id);
      voxels[g.id] = counts[g.id];
    }
    std::erase_if(d.hidden, [&](Label h) {
      return writable[h] && std::none_of(groups.begin(), groups.end(), [&](const TfGroup& g) { return g.id == h; });
    });
    json entry = {{"kind", kind_name(tf.kind)}, {"groups", ids}, {"tf", tf_to_json(tf)}};
    e.features_after = {{fid, entry}};
    d.features[fid] = std::move(entry);
    e.infos_after = d.labels.infos();
    e.hidden_after = d.hidden;
    record_edit(d, std::move(e), studio.limits().max_undo);
    counted_at = d.version;
  }
  const double merge_ms = ms_since(tm);
  json out = studio.groups_json(d, &counts, counted_at);
  out["feature"] = fid;
  json vj = json::object();
  for (const auto& [id, n] : voxels) vj[std::to_string(id)] = n;
  out["voxels"] = vj;
  out["times_ms"] = {{"classify", classify_ms}, {"merge", merge_ms}, {"total", ms_since(t0)}};
  return out;
}

json features_json(const DatasetState& d) {
  std::shared_lock lock(d.mutex);
  json out = json::array();
  for (const auto& [id, f] : d.features.items())
    out.push_back({{"id", id}, {"kind", f["kind"]}, {"groups", f["groups"]}, {"tf", f["tf"]}});
  return {{"features", out}};
}

json delete_feature(Studio& studio, DatasetState& d, const std::string& fid) {
  check_feature_id(fid);
  {
    std::unique_lock lock(d.mutex);
    if (!d.features.contains(fid)) throw HttpError(404, "no feature '" + fid + "'", "feature");
    std::vector<std::uint8_t> mine(65536, 0);
    for (Label g : ids_of(d.features[fid])) mine[g] = 1;
    LabelEdit e;
    e.what = "delete feature " + fid;
    e.infos_before = d.labels.infos();
    e.hidden_before = d.hidden;
    e.features_before = {{fid, d.features[fid]}};
    e.features_after = {{fid, nullptr}};
    auto& v = d.labels.voxels().values();
    for (std::size_t i = 0; i < v.size(); ++i)
      if (v[i] && mine[v[i]]) {
        e.offsets.push_back(static_cast<std::int64_t>(i));
        e.before.push_back(v[i]);
        e.after.push_back(0);
        v[i] = 0;
      }
    std::vector<LabelInfo> infos = d.labels.infos();
    std::erase_if(infos, [&](const LabelInfo& i) { return mine[i.id] != 0; });
    replace_infos(d.labels, infos);
    std::erase_if(d.hidden, [&](Label h) { return mine[h] != 0; });
    d.features.erase(fid);
    e.infos_after = d.labels.infos();
    e.hidden_after = d.hidden;
    record_edit(d, std::move(e), studio.limits().max_undo);
  }
  return studio.groups_json(d);
}

}  // namespace mvtf::server
