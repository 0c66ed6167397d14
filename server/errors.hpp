// The server's one error type beyond the library's: an HTTP status with a message and
// the request field it concerns. Library errors map to statuses in http_server.cpp.
#pragma once

#include <string>

#include "mvtf/core/error.hpp"

namespace mvtf::server {

class HttpError : public Error {
 public:
  HttpError(int status, const std::string& message, std::string field = {})
      : Error(message, {}, std::move(field)), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

}  // namespace mvtf::server
