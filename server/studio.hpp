// The studio's state and operations, independent of HTTP: the open datasets, each with
// its working label volume (the user's groups, with undo/redo), live-wire trees in
// flight, a small cache of boundary-confidence images, and session folders. Every
// operation is a call into the library; http_server.cpp only parses and encodes.
//
// Concurrency: datasets' attributes are immutable once added; each dataset's labels are
// guarded by a shared mutex (slices and renders read concurrently, edits are exclusive).
// Several browser tabs therefore see one shared state per dataset.
#pragma once

#include <atomic>
#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <shared_mutex>
#include <string>
#include <vector>

#include "mvtf/core/dataset.hpp"
#include "mvtf/guideme/evaluate.hpp"
#include "mvtf/guideme/guideme.hpp"
#include "mvtf/guideme/prompts.hpp"
#include "mvtf/render/colormap.hpp"
#include "server/paths.hpp"

namespace mvtf::server {

using nlohmann::json;
using imgproc::Pixel;

// One undoable change of a label volume: the voxels that changed (offset, before, after)
// and the group table before and after.
struct LabelEdit {
  std::string what;
  std::vector<std::int64_t> offsets;
  std::vector<Label> before, after;
  std::vector<LabelInfo> infos_before, infos_after;
  std::vector<Label> hidden_before, hidden_after;
  // The TF features (features.hpp) the edit changed: {fid: entry, or null where absent}.
  json features_before, features_after;
  // A corrective prompt: the group whose session it added to, and the prompts applied
  // before and after it.
  Label prompted = 0;
  std::size_t prompts_before = 0, prompts_after = 0;
};

// A group GuideME extracted with the default method, kept so that corrective prompts
// (guideme/prompts.hpp) refine it: the session reads the attribute snapshot it was
// extracted from, which this holds alive. Undo and redo of a prompt move `applied`; the
// next prompt replays the session to it first (a session only adds).
struct PromptedFeature {
  std::shared_ptr<const MultiVolume> attributes;
  std::vector<std::string> boundary, tf_attributes;
  guideme::GuideMeParams params;
  std::unique_ptr<guideme::PromptSession> session;
  std::mutex mutex;                      // one prompt at a time
  std::atomic<std::size_t> applied = 1;  // the session's prompts the group shows
  std::uint64_t used = 0;                // the dataset's version at its last use: the oldest is dropped
};

struct DatasetState {
  std::string id;
  std::string source;  // the file it was opened from
  Dataset data;        // name, description, data.labels = ground truth (if any); its
                       // attributes live in the snapshot below, data.attributes is empty

  // The attributes: a snapshot stays valid and unchanged while its holder keeps it.
  // Derived attributes computed from the UI are added by publishing a new snapshot (a
  // copy of the MultiVolume, which shares the voxel arrays, plus the new attribute), so
  // readers never lock around a slice or a render.
  std::shared_ptr<const MultiVolume> attributes() const;
  // ArgumentError on a duplicate name or a grid other than the dataset's.
  void add_attribute(std::string name, Volume<float> volume);

  mutable std::shared_mutex mutex;  // guards everything below
  LabelVolume labels;               // the user's groups
  std::vector<Label> hidden;        // groups not drawn
  std::vector<LabelEdit> undo, redo;
  std::uint64_t version = 0;        // bumped by every label change (clients re-fetch overlays)
  json features = json::object();   // TF features (features.hpp): fid -> {"kind", "groups", "tf"}
  std::map<Label, std::shared_ptr<PromptedFeature>> prompted;  // groups that take prompts

 private:
  friend class Studio;
  mutable std::mutex attributes_mutex_;
  std::shared_ptr<const MultiVolume> attributes_;
};

// Which other groups' voxels a new or refined GuideME feature may take (3D Slicer's "modify
// other segments"): none (the default: other groups keep theirs), the visible ones, or all.
enum class Overwrite { none, visible, all };
// The body's "overwrite" ("none", "visible", "all"; default none); HttpError 400 otherwise.
Overwrite overwrite_of(const json& body);

struct StudioLimits {
  std::size_t max_undo = 64;
  std::size_t max_wires = 64;           // live-wire trees kept (oldest dropped)
  std::size_t max_confidence_cache = 16;
  std::size_t max_points = 100000;      // anchors, avoid lists, polygons
  std::size_t max_prompted = 8;         // GuideME sessions kept per dataset (~2 bytes a voxel each)
  int max_image_side = 4096;
  std::uint64_t store_memory = std::uint64_t{4} << 30;  // a store opens at the finest level that fits
};

class Studio {
 public:
  explicit Studio(Roots roots, std::string session_dir = {}, StudioLimits limits = {});

  const Roots& roots() const { return roots_; }
  const StudioLimits& limits() const { return limits_; }

  // Opens `path` (confined to the roots when `confine`) and adds it under a unique id
  // derived from the dataset's name. Returns the id.
  std::string open_dataset(const std::string& path, bool confine = true);
  std::string add_dataset(Dataset d, std::string source = {});
  std::shared_ptr<DatasetState> dataset(const std::string& id) const;  // HttpError 404
  json datasets_json() const;
  json dataset_json(const DatasetState& d) const;

  // Slices: the float values, a colour-mapped PNG (window: the attribute's range when
  // absent) and the label overlay (RGBA, hidden groups transparent) as PNG.
  Image<float> slice(const DatasetState& d, const std::string& attribute, Axis axis, std::int64_t index) const;
  std::vector<std::uint8_t> slice_png(const DatasetState& d, const std::string& attribute, Axis axis,
                                      std::int64_t index, const std::string& colormap,
                                      std::optional<Range> window) const;
  std::vector<std::uint8_t> labels_png(const DatasetState& d, Axis axis, std::int64_t index, bool truth) const;

  // I_b of one slice for `attributes` (§5.2.2), cached by (dataset, axis, index, attributes).
  std::shared_ptr<const Image<float>> confidence(const DatasetState& d, Axis axis, std::int64_t index,
                                                 const std::vector<std::string>& attributes) const;
  // RGBA: transparent below `lo`, colour map over [lo, hi] above.
  std::vector<std::uint8_t> confidence_png(const Image<float>& c, float lo, float hi,
                                           const std::string& colormap) const;

  // Live-wire (§5.2.3): grows the shortest-path tree from `anchor` once; path() then walks
  // it per cursor move. Returns the wire id.
  std::string start_wire(const DatasetState& d, Axis axis, std::int64_t index,
                         const std::vector<std::string>& boundary, Pixel anchor, const std::vector<Pixel>& avoid);
  std::vector<Pixel> wire_path(const std::string& wire, Pixel target, double* cost = nullptr) const;
  void drop_wire(const std::string& wire);
  // One segment between two points (an edited anchor's neighbours).
  std::vector<Pixel> segment(const DatasetState& d, Axis axis, std::int64_t index,
                             const std::vector<std::string>& boundary, Pixel from, Pixel to) const;

  // GuideME (§5.3): runs the whole pipeline from the anchors and adds the feature as a
  // new group named `name`. Returns the group, the times and the tuning summary.
  // With the default method the group keeps its prompt session (the last max_prompted). The
  // feature's voxels of other groups go to it as `overwrite` says; "kept_by_others" counts
  // those it left.
  json extract(DatasetState& d, const guideme::GuideMeInput& input, const std::string& name,
               const guideme::GuideMeParams& params = {}, Overwrite overwrite = Overwrite::none);
  // A group's voxels as a mask (a parent feature); HttpError 404 naming `field` for no
  // such group, ArgumentError for an empty one.
  std::shared_ptr<const Volume<std::uint8_t>> group_mask(const DatasetState& d, Label id, const char* field) const;
  // One corrective prompt (guideme::prompt_from_json's object) on a group extracted by
  // GuideME's default method: the group becomes the refined feature, in one undoable edit,
  // taking other groups' voxels as its "overwrite" says (overwrite_of). HttpError 404 for
  // no such group, 409 for a group without a session; ArgumentError for a bad prompt.
  json prompt(DatasetState& d, Label id, const json& prompt);

  // Groups.
  // `counts`: the voxels per label id as an edit's own pass counted them at version
  // `counted_at`; used when no other change came since, else they are counted here.
  json groups_json(const DatasetState& d, const std::vector<std::int64_t>* counts = nullptr,
                   std::uint64_t counted_at = 0) const;
  json update_group(DatasetState& d, Label id, const json& changes);  // name, color, visible
  void delete_group(DatasetState& d, Label id);
  // Image-space lasso (§5.4) on one group through `camera`; returns voxels removed.
  std::int64_t refine(DatasetState& d, Label id, const guideme::ScreenProjection& camera,
                      const std::vector<imgproc::Point2>& polygon, guideme::RefineMode mode);
  json undo(DatasetState& d);
  json redo(DatasetState& d);

  // Agreement of a group with ground-truth ids (the dataset's own labels).
  json dice(const DatasetState& d, Label id, const std::vector<Label>& truth_ids) const;
  // One voxel: its world position (mm, in the grid's frame), every attribute's value there,
  // the group and the truth label it is in. HttpError 400 naming `voxel` off the grid.
  json probe(const DatasetState& d, const Index3& voxel) const;
  // {"lo", "hi"}: the attribute's lo and hi percentiles of its finite voxels (core/quantize.hpp).
  json auto_window(const DatasetState& d, const std::string& attribute, double lo_percent, double hi_percent) const;
  // A group's voxels, volume (ml on a grid in mm) and per attribute its mean, sd, min, max.
  json group_stats(const DatasetState& d, Label id) const;
  // The evaluation harness's anchor placement (guideme/evaluate.hpp) on ground truth: the
  // clicks a careful user would place, for tests and demos.
  json truth_anchors(const DatasetState& d, Axis axis, std::optional<std::int64_t> index,
                     const std::vector<Label>& ids, const std::vector<std::string>& boundary,
                     const guideme::AnchorPlacement& placement) const;

  // Sessions: DIR/<name>/session.json + labels.nrrd, written to a temporary folder and
  // renamed into place. `view` is the client's own state (opaque JSON, bounded).
  json save_session(const DatasetState& d, const std::string& name, const json& view) const;
  json load_session(const std::string& name);
  json list_sessions() const;

  // Writes the groups as a label map (.nrrd/.seg.nrrd/.nii/.nii.gz/.mha/.mhd) under the roots.
  // HttpError 409 when a group is empty (a tool reading the file would show a segment with
  // nothing in it, without a word) or there is no group.
  json export_labels(const DatasetState& d, const std::string& path) const;
  // Reads a label map made elsewhere (ITK-SNAP, 3D Slicer, an earlier export; under the
  // roots) into the groups: it replaces them in one undoable step, with the file's names
  // and colours (defaults for ids it does not name). Its grid must have the dataset's dims.
  json import_labels(DatasetState& d, const std::string& path);

 private:
  // Applies `change` under the exclusive lock, records the voxel diff for undo when
  // `voxels` is true. Returns the dataset's groups afterwards.
  // `prompt`: the edit's prompt fields (LabelEdit::prompted and after).
  template <class F>
  void edit(DatasetState& d, const std::string& what, bool voxels, F&& change, const LabelEdit* prompt = nullptr);
  std::filesystem::path session_path(const std::string& name) const;

  Roots roots_;
  std::string session_dir_;
  StudioLimits limits_;

  mutable std::mutex datasets_mutex_;
  std::map<std::string, std::shared_ptr<DatasetState>> datasets_;

  struct Wire;
  mutable std::mutex wires_mutex_;
  std::map<std::string, std::shared_ptr<const Wire>> wires_;
  std::list<std::string> wire_order_;
  std::uint64_t next_wire_ = 1;

  struct CachedConfidence {
    std::string key;
    std::shared_ptr<const Image<float>> image;
  };
  mutable std::mutex confidence_mutex_;
  mutable std::list<CachedConfidence> confidence_cache_;
};

// "[[x,y],...]" -> pixels / points, at most `max` of them; HttpError 400 naming `field`.
std::vector<Pixel> pixels_from_json(const json& j, const char* field, std::size_t max);
std::vector<imgproc::Point2> points_from_json(const json& j, const char* field, std::size_t max);
json pixels_to_json(const std::vector<Pixel>& p);

// Replaces the label table of `labels` by `infos` (its voxels stay).
void replace_infos(LabelVolume& labels, const std::vector<LabelInfo>& infos);

// Session and group names: 1-64 of [A-Za-z0-9._ -], not starting with '.'.
void check_name(const std::string& name, const char* field);

}  // namespace mvtf::server
