// Root confinement for every file the server opens or writes: a path is accepted only when,
// with every symlink resolved, it lies inside one of the roots the server was started with.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace mvtf::server {

class Roots {
 public:
  Roots() = default;
  // Each root must be an existing folder; it is stored canonical (symlinks resolved).
  explicit Roots(const std::vector<std::string>& roots);

  const std::vector<std::filesystem::path>& all() const { return roots_; }
  bool empty() const { return roots_.empty(); }

  // An existing file or folder: relative paths are taken against the first root. Throws
  // server::HttpError 403 when the resolved path is outside every root, 404 when it does
  // not exist.
  std::filesystem::path existing(const std::string& path) const;
  // A file a reader is about to open, as the reader names it (a manifest's entries, a
  // detached header's data file, a DICOM folder's files): HttpError 403 unless it resolves,
  // symlinks and all, inside a root. A missing file is left to the reader's own message.
  void check_read(const std::string& path) const;
  // A file to write: its folder must exist inside a root (resolved), and the name itself
  // must not be a symlink (which could point anywhere).
  std::filesystem::path writable(const std::string& path) const;

  bool contains(const std::filesystem::path& canonical) const;

 private:
  std::filesystem::path absolute_of(const std::string& path) const;
  std::vector<std::filesystem::path> roots_;
};

}  // namespace mvtf::server
