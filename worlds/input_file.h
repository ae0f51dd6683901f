// Checking a file the user names before it is opened, so that a folder or a device is reported as such
// (a folder opens as a stream that reads nothing on Linux, and would be reported as an empty file).
#pragma once

#include <string>

namespace aplnav {

// Checks that `path`, if it exists, is a regular file (symbolic links followed); a missing file is left to
// the reader, which names it in its own words. `what` says what the file is for in the message, e.g.
// "command script" or "weights file".
// @throws InputError "<what> '<path>' is a folder; ..." or "... is not a regular file ...".
void reject_non_regular_file(const std::string& path, const std::string& what);

// Checks that `path` can be created or written as a file: it is not a folder and its folder exists.
// @throws InputError "<what> '<path>': ..." naming what is wrong.
void require_output_file(const std::string& path, const std::string& what);

}  // namespace aplnav
