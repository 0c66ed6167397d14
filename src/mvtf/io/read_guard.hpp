// Reads confined to allowed places. While a ReadGuard lives on a thread, every file an io
// reader opens on that thread (a manifest, the files it names, a detached header's data
// file, a MetaImage LIST, a DICOM folder's files, an ITK-SNAP label description, a bricked
// store's metadata and chunks) is first
// passed to the guard's check, which throws to refuse it. The studio server runs each
// request's reads under one, so a file inside its roots cannot pull in a file outside
// them (a symlink, "data file: /etc/...", an absolute path in a manifest).
#pragma once

#include <functional>
#include <string>

namespace mvtf::io {

class ReadGuard {
 public:
  using Check = std::function<void(const std::string& path)>;
  explicit ReadGuard(Check check);
  ~ReadGuard();
  ReadGuard(const ReadGuard&) = delete;
  ReadGuard& operator=(const ReadGuard&) = delete;

  // Runs the innermost guard of this thread on `path` (nothing without a guard).
  static void check(const std::string& path);

 private:
  Check check_;
  ReadGuard* outer_;
};

}  // namespace mvtf::io
