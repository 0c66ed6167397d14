#include "mvtf/io/abort_guard.hpp"

#include <csetjmp>
#include <csignal>
#include <exception>
#include <mutex>
#include <new>

#include "mvtf/core/error.hpp"

namespace mvtf::io {

namespace {

thread_local sigjmp_buf* innermost = nullptr;
struct sigaction previous {};

// SIGABRT goes to the thread that aborted (raise). Inside a contained call it jumps back
// to contain_abort; elsewhere the previous disposition is restored and the signal raised
// again, so the process ends (or a handler installed before ours runs) as it would have.
void on_abort(int signal) {
  if (innermost) siglongjmp(*innermost, 1);
  sigaction(SIGABRT, &previous, nullptr);
  raise(signal);
}

void install_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction action {};
    action.sa_handler = on_abort;
    sigemptyset(&action.sa_mask);
    sigaction(SIGABRT, &action, &previous);
  });
}

}  // namespace

void contain_abort(const std::function<void()>& fn, const std::string& what, const std::string& file,
                   const std::string& field) {
  install_once();
  sigjmp_buf jump;
  sigjmp_buf* const outer = innermost;
  if (sigsetjmp(jump, 1) != 0) {
    innermost = outer;
    throw FormatError(what + ": the file failed one of the library's internal checks (malformed or unsupported)",
                      file, field);
  }
  innermost = &jump;
  try {
    fn();
  } catch (const Error&) {
    innermost = outer;
    throw;
  } catch (const std::bad_alloc&) {
    innermost = outer;
    throw;
  } catch (const std::exception& e) {
    // The library's own exceptions say what it tripped on, in its words.
    innermost = outer;
    throw FormatError(what + ": " + e.what(), file, field);
  } catch (...) {
    innermost = outer;
    throw FormatError(what + ": the library failed with an unknown exception", file, field);
  }
  innermost = outer;
}

}  // namespace mvtf::io
