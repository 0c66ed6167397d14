// operator new for the mvtf program (CLI and `mvtf serve`): the standard one, except that
// a third-party reader's call that mvtf runs with an allocation limit cannot allocate past
// it (io/abort_guard.hpp): GDCM would allocate whatever value length a malformed DICOM file
// claims, up to 4 GiB an element, before reading it. Array, nothrow and sized forms
// follow; the aligned forms stay the library's (they allocate and free on their own).
#include <cstdlib>
#include <new>

#include "mvtf/io/abort_guard.hpp"

void* operator new(std::size_t bytes) { return mvtf::io::bounded_operator_new(bytes); }
void* operator new[](std::size_t bytes) { return mvtf::io::bounded_operator_new(bytes); }
void* operator new(std::size_t bytes, const std::nothrow_t&) noexcept {
  try {
    return mvtf::io::bounded_operator_new(bytes);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new[](std::size_t bytes, const std::nothrow_t& tag) noexcept { return operator new(bytes, tag); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
