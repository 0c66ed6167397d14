#include "mvtf/io/abort_guard.hpp"

#include <algorithm>
#include <atomic>
#include <csetjmp>
#include <csignal>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <new>

#include "mvtf/core/error.hpp"

namespace mvtf::io {

namespace {

// Initial-exec TLS: read in the signal handler, it must not be allocated there (the general
// dynamic model may call malloc on a thread's first access, and an abort from inside
// malloc, a detected double free, would then hang instead of ending the process).
thread_local __attribute__((tls_model("initial-exec"))) sigjmp_buf* innermost = nullptr;
// The innermost contained call's allocation limit (0: none) and the largest allocation
// refused under it (0: none), read by bounded_operator_new on every allocation.
thread_local __attribute__((tls_model("initial-exec"))) std::size_t allocation_limit = 0;
thread_local __attribute__((tls_model("initial-exec"))) std::size_t refused = 0;
// Contained calls running on any thread: when none is, the handler touches nothing.
std::atomic<int> active{0};
struct sigaction previous {};

// SIGABRT goes to the thread that aborted (raise). Inside a contained call it jumps back
// to contain_abort; elsewhere the previous disposition is restored and the signal raised
// again, so the process ends (or a handler installed before ours runs) as it would have.
void on_abort(int signal) {
  if (active.load(std::memory_order_acquire) > 0 && innermost) siglongjmp(*innermost, 1);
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

// Marks this thread inside a contained call for its lifetime: `jump` is where an abort
// returns to. It lives in contain_abort's frame, which the jump does not leave, so its
// destructor runs on every way out.
class Contained {
 public:
  Contained(sigjmp_buf* jump, std::size_t limit)
      : outer_(innermost), outer_limit_(allocation_limit), outer_refused_(refused) {
    innermost = jump;
    allocation_limit = limit;
    refused = 0;
    active.fetch_add(1, std::memory_order_release);
  }
  ~Contained() {
    active.fetch_sub(1, std::memory_order_release);
    innermost = outer_;
    allocation_limit = outer_limit_;
    refused = outer_refused_;
  }
  Contained(const Contained&) = delete;
  Contained& operator=(const Contained&) = delete;

 private:
  sigjmp_buf* outer_;
  std::size_t outer_limit_, outer_refused_;
};

// Why a contained call failed, when it asked for more than it may.
std::string refusal(const std::string& what) {
  return what + ": the file claims a value of " + std::to_string(refused) +
         " bytes, more than it can hold (the library would allocate it before reading)";
}

}  // namespace

void contain_abort(const std::function<void()>& fn, const std::string& what, const std::string& file,
                   const std::string& field, std::size_t limit) {
  install_once();
  sigjmp_buf jump;
  const Contained contained(&jump, limit);
  if (sigsetjmp(jump, 1) != 0)
    throw FormatError(what + ": the file failed one of the library's internal checks (malformed or unsupported)",
                      file, field);
  try {
    fn();
  } catch (const Error& e) {
    // The library may have caught the refusal itself and reported a plain failure.
    if (refused)
      throw FormatError(e.message() + " (it claims a value of " + std::to_string(refused) +
                            " bytes, more than the file can hold)",
                        e.file(), e.field());
    throw;
  } catch (const std::bad_alloc&) {
    if (refused) throw FormatError(refusal(what), file, field);
    throw;
  } catch (const std::exception& e) {
    // The library's own exceptions say what it tripped on, in its words.
    throw FormatError(what + ": " + e.what(), file, field);
  } catch (...) {
    throw FormatError(what + ": the library failed with an unknown exception", file, field);
  }
}

void* bounded_operator_new(std::size_t bytes) {
  if (allocation_limit != 0 && bytes > allocation_limit) {
    refused = std::max(refused, bytes);
    throw std::bad_alloc();
  }
  for (;;) {
    if (void* p = std::malloc(bytes == 0 ? 1 : bytes)) return p;
    const std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

}  // namespace mvtf::io
