// Checks of the files the user names (see input_file.h).
#include "worlds/input_file.h"

#include <filesystem>

#include "worlds/errors.h"

namespace aplnav {
namespace fs = std::filesystem;

void reject_non_regular_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) return;
  const std::string named = what + " '" + path + "'";
  if (fs::is_directory(status)) throw InputError(named + " is a folder; give the path of a file in it");
  if (!fs::is_regular_file(status)) {
    throw InputError(named + " is not a regular file (a device, a pipe or a socket); give the path of a file");
  }
}

void require_output_file(const std::string& path, const std::string& what) {
  const std::string named = what + " '" + path + "'";
  if (path.empty()) throw InputError(what + ": the file name is empty; give the path of a file to write");
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(named + " is a folder; give the path of a file to write");
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    throw InputError(named + ": its folder '" + parent.string() + "' does not exist; create it first");
  }
}

}  // namespace aplnav
