// Failed assertions of a third-party reader, contained. Debian builds GDCM with its
// assert()s on, and a malformed DICOM file can fail one (pydicom's own test corpus has
// four): assert() aborts the process, which would end the CLI with SIGABRT and the studio
// server for every user. A call run through contain_abort that aborts on this thread
// comes back as a FormatError instead. The library's objects alive at the abort are
// leaked (a few KB and a file descriptor per refused file), not destroyed: the abort left
// them in no state to be destroyed in.
//
// Only the thread that runs `fn` is covered; an abort anywhere else, or outside such a
// call, ends the process as before.
//
// Allocations, bounded: GDCM allocates (and zeroes) any value length a file claims before
// reading the value (its CVE-2026-3650, open in Debian 12's libgdcm 3.0.21): 4.4 KB of
// pydicom's SC_rgb_jpeg.dcm asked for 1.3 GB. A contained call may name the largest
// single allocation it allows; a program that replaces operator new with
// bounded_operator_new (the mvtf CLI and `mvtf serve` do, apps/mvtf/bounded_new.cpp)
// refuses larger ones there, and the call comes back as a FormatError saying so.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace mvtf::io {

// Runs `fn`; if it aborts, asks for one allocation over `allocation_limit` bytes (0: no
// limit), or throws an exception that is not mvtf's own (nor bad_alloc), throws
// FormatError(`what` + why, `file`, `field`).
void contain_abort(const std::function<void()>& fn, const std::string& what, const std::string& file,
                   const std::string& field, std::size_t allocation_limit = 0);

// operator new for programs that replace it: malloc, the new-handler, bad_alloc, as the
// standard's, except that inside a contained call with a limit an allocation over it is
// refused (bad_alloc) and recorded for contain_abort's message.
void* bounded_operator_new(std::size_t bytes);

}  // namespace mvtf::io
