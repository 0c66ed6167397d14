// The list of route files (routes.hpp). A new capability adds its add_*_routes here.
#include "server/routes.hpp"

namespace mvtf::server {

const std::vector<AddRoutes>& route_files() {
  static const std::vector<AddRoutes> files = {};
  return files;
}

}  // namespace mvtf::server
