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
#pragma once

#include <functional>
#include <string>

namespace mvtf::io {

// Runs `fn`; if it aborts, or throws an exception that is not mvtf's own (nor bad_alloc),
// throws FormatError(`what` + why, `file`, `field`).
void contain_abort(const std::function<void()>& fn, const std::string& what, const std::string& file,
                   const std::string& field);

}  // namespace mvtf::io
