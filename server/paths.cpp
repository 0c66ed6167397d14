// Root confinement (OWASP path traversal guidance: canonicalise, then compare prefixes).
// std::filesystem::canonical resolves "..", "." and every symlink, so "root/link/../x"
// and a link pointing out of the root are judged by where they really lead.
#include "server/paths.hpp"

#include <system_error>

#include "server/errors.hpp"

namespace fs = std::filesystem;

namespace mvtf::server {

Roots::Roots(const std::vector<std::string>& roots) {
  for (const auto& r : roots) {
    std::error_code ec;
    fs::path c = fs::canonical(r, ec);
    if (ec || !fs::is_directory(c)) throw ArgumentError("root is not an existing folder", r, "--root");
    roots_.push_back(std::move(c));
  }
}

bool Roots::contains(const fs::path& canonical) const {
  for (const auto& root : roots_) {
    auto r = root.begin();
    auto p = canonical.begin();
    for (; r != root.end() && p != canonical.end(); ++r, ++p)
      if (*r != *p) break;
    if (r == root.end()) return true;
  }
  return false;
}

fs::path Roots::absolute_of(const std::string& path) const {
  if (path.empty()) throw HttpError(400, "empty path", "path");
  if (path.size() > 4096) throw HttpError(400, "path too long", "path");
  if (path.find('\0') != std::string::npos) throw HttpError(400, "path contains a NUL byte", "path");
  if (roots_.empty()) throw HttpError(403, "the server was started without a root for files", "path");
  const fs::path p(path);
  return p.is_absolute() ? p : roots_.front() / p;
}

fs::path Roots::existing(const std::string& path) const {
  std::error_code ec;
  const fs::path a = absolute_of(path);
  // Outside the roots even before symlinks: 403 without telling whether the file exists.
  if (const fs::path w = fs::weakly_canonical(a, ec); ec || !contains(w))
    throw HttpError(403, "path is outside the server's roots: " + path, "path");
  const fs::path c = fs::canonical(a, ec);
  if (ec) throw HttpError(404, "no such file under the roots: " + path, "path");
  if (!contains(c)) throw HttpError(403, "path is outside the server's roots: " + path, "path");
  return c;
}

void Roots::check_read(const std::string& path) const {
  std::error_code ec;
  const fs::path a = fs::absolute(path, ec);
  const fs::path c = !ec && fs::exists(a, ec) ? fs::canonical(a, ec) : fs::weakly_canonical(a, ec);
  if (ec || !contains(c)) throw HttpError(403, "a file it names is outside the server's roots: " + path, "path");
}

fs::path Roots::writable(const std::string& path) const {
  const fs::path a = absolute_of(path);
  if (!a.has_filename() || a.filename() == "." || a.filename() == "..")
    throw HttpError(400, "path names no file: " + path, "path");
  std::error_code ec;
  const fs::path dir = fs::canonical(a.parent_path(), ec);
  if (ec || !fs::is_directory(dir)) throw HttpError(404, "no such folder under the roots: " + path, "path");
  if (!contains(dir)) throw HttpError(403, "path is outside the server's roots: " + path, "path");
  const fs::path out = dir / a.filename();
  if (fs::is_symlink(fs::symlink_status(out, ec)))
    throw HttpError(403, "refusing to write through a symlink: " + path, "path");
  if (fs::is_directory(out, ec)) throw HttpError(400, "path is a folder: " + path, "path");
  return out;
}

}  // namespace mvtf::server
