// Depth-limited JSON for everything a user hands mvtf: HTTP bodies, manifests, raw
// sidecars, TF files, sessions, prompts, store metadata. nlohmann's parser itself is
// iterative, but copying, comparing and dumping a json recurse once per level: 100 000
// nested brackets (200 KB) overflowed the studio server's stack. mvtf's own documents nest
// fewer than ten levels.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace mvtf {

constexpr int kMaxJsonDepth = 64;

// A callback for nlohmann::json::parse that throws FormatError("nests deeper than 64",
// file, field) as soon as arrays and objects nest deeper than kMaxJsonDepth, before the
// deep part is built.
nlohmann::json::parser_callback_t json_depth_limit(const std::string& file, const std::string& field);

}  // namespace mvtf
