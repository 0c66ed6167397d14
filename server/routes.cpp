// The list of route files (routes.hpp). A new capability adds its add_*_routes here.
#include "server/routes.hpp"

namespace mvtf::server {

void add_combined_routes(const RouteContext&);  // routes_combined.cpp
void add_hdtf_routes(const RouteContext&);      // routes_hdtf.cpp

const std::vector<AddRoutes>& route_files() {
  static const std::vector<AddRoutes> files = {add_combined_routes, add_hdtf_routes};
  return files;
}

}  // namespace mvtf::server
