// Checking a file the user names before it is opened, so that a folder, a device or a missing file is
// reported as such (a folder opens as an empty stream on Linux and would read as an empty file).
#pragma once

#include <string>

namespace aplnav {

// Checks that `path` names an existing regular file (symbolic links followed) that can be opened.
// `what` says what the file is for in the message, e.g. "command script" or "--weights file".
// @throws InputError "<what> '<path>': ..." naming what is wrong: missing, a folder, not a regular file,
// or unreadable.
void require_input_file(const std::string& path, const std::string& what);

// Checks that `path` can be created or written as a file: it is not a folder and its folder exists.
// @throws InputError "<what> '<path>': ..." naming what is wrong.
void require_output_file(const std::string& path, const std::string& what);

}  // namespace aplnav
