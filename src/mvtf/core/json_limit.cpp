#include "mvtf/core/json_limit.hpp"

#include "mvtf/core/error.hpp"

namespace mvtf {

nlohmann::json::parser_callback_t json_depth_limit(const std::string& file, const std::string& field) {
  return [file, field](int depth, nlohmann::json::parse_event_t event, nlohmann::json&) {
    // `depth` counts the containers open around the event's value; a start event's own
    // container is not yet among them.
    const bool opens =
        event == nlohmann::json::parse_event_t::object_start || event == nlohmann::json::parse_event_t::array_start;
    if (opens && depth + 1 > kMaxJsonDepth)
      throw FormatError("JSON nests deeper than " + std::to_string(kMaxJsonDepth) + " levels", file, field);
    return true;
  };
}

}  // namespace mvtf
