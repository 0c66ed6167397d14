// TF features (docs/http-api.md, "TF features"): a feature is one TransferFunction of the
// TF model (any kind, sent as TF JSON) whose groups are studio groups — the TF's group ids
// are label ids of the dataset's working label volume. Putting a feature classifies the
// whole volume and writes the classified voxels into the labels, replacing the voxels of
// the feature's previous groups only; voxels of other features' groups and of segment
// groups (refined or extracted) are left alone.
#pragma once

#include <string>

#include "server/studio.hpp"

namespace mvtf::server {

// fid: 1-32 of [A-Za-z0-9_-]; HttpError 400 otherwise.
void check_feature_id(const std::string& fid);

// Validates `tf` (TF JSON) against the dataset (400 naming the field), classifies, writes
// the groups (409 when a group id belongs to another feature or a segment group) as one
// undo step. Returns Groups + {"feature", "voxels": {"<id>": n}, "times_ms"}.
json put_feature(Studio& studio, DatasetState& d, const std::string& fid, const json& tf);
// {"features": [{"id", "kind", "groups", "tf"}]}
json features_json(const DatasetState& d);
// Removes the feature and its groups' voxels (one undo step; 404 when absent). Returns Groups.
json delete_feature(Studio& studio, DatasetState& d, const std::string& fid);

// Pushes a finished edit on the undo stack (caller holds d.mutex exclusively): clears the
// redo stack, drops the oldest beyond `max_undo`, bumps the version.
void record_edit(DatasetState& d, LabelEdit e, std::size_t max_undo);

// The group ids of feature `fid` (empty fid: of every feature); the caller holds d.mutex.
std::vector<Label> feature_groups(const DatasetState& d, const std::string& fid = {});

}  // namespace mvtf::server
