#include "mvtf/io/read_guard.hpp"

namespace mvtf::io {

namespace {
thread_local ReadGuard* innermost = nullptr;
}  // namespace

ReadGuard::ReadGuard(Check check) : check_(std::move(check)), outer_(innermost) { innermost = this; }

ReadGuard::~ReadGuard() { innermost = outer_; }

void ReadGuard::check(const std::string& path) {
  if (innermost && innermost->check_) innermost->check_(path);
}

}  // namespace mvtf::io
