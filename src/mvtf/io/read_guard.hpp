// Reads and writes confined to allowed places.
//
// While a ReadGuard lives on a thread, every file an io reader opens on that thread (a
// manifest, the files it names, a detached header's data file, a MetaImage LIST, a DICOM
// folder's files, an ITK-SNAP label description, a bricked store's metadata and chunks) is
// first passed to the guard's check, which throws to refuse it. The studio server runs each
// request's reads under one, so a file inside its roots cannot pull in a file outside
// them (a symlink, "data file: /etc/...", an absolute path in a manifest).
//
// A WriteGuard does the same for every file an io writer creates: the main file and its
// side files (a NIfTI's or MetaImage's .label.txt, a .mhd's .zraw, a .nhdr's data file, a
// raw file's .json sidecar, a manifest's attribute files), so a symlink planted where a
// side file will go cannot redirect the write out of the studio's roots.
#pragma once

#include <functional>
#include <string>

namespace mvtf::io {

template <class Kind>
class PathGuard {
 public:
  using Check = std::function<void(const std::string& path)>;
  explicit PathGuard(Check check) : check_(std::move(check)), outer_(innermost_) { innermost_ = this; }
  ~PathGuard() { innermost_ = outer_; }
  PathGuard(const PathGuard&) = delete;
  PathGuard& operator=(const PathGuard&) = delete;

  // Runs the innermost guard of this thread on `path` (nothing without a guard).
  static void check(const std::string& path) {
    if (innermost_ && innermost_->check_) innermost_->check_(path);
  }

 private:
  Check check_;
  PathGuard* outer_;
  static inline thread_local PathGuard* innermost_ = nullptr;
};

using ReadGuard = PathGuard<struct ReadKind>;
using WriteGuard = PathGuard<struct WriteKind>;

}  // namespace mvtf::io
