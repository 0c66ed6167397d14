// The route files beyond http_server.cpp's own: each capability registers its endpoints
// (docs/http-api.md) from its own routes_<capability>.cpp. The list is explicit rather
// than self-registering because mvtf_server is a static library, whose unreferenced
// objects the linker would drop.
#pragma once

#include <vector>

#include "server/http_util.hpp"

namespace mvtf::server {

using AddRoutes = void (*)(const RouteContext&);

// Every route file's registration function, in the order they are added.
const std::vector<AddRoutes>& route_files();

}  // namespace mvtf::server
