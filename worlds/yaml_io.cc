// Implementation of the YAML readers with file:line errors.
#include "worlds/yaml_io.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "worlds/errors.h"
#include "worlds/geometry.h"

namespace aplnav {
namespace {

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null: return "nothing";
    case YAML::NodeType::Scalar: return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    default: return "an undefined value";
  }
}

// Throws InputError if any mapping of `doc` gives a key twice. yaml-cpp keeps both entries and a lookup
// finds the first, so `resolution: 0.1` followed by `resolution: 0.05` would silently mean 0.1.
void reject_duplicate_keys(const YamlDoc& doc) {
  // iteratively (no recursion on user input); a node reached again through an alias (`*a`) is checked
  // once, so that nested aliases cannot make the walk exponential
  std::vector<YAML::Node> stack{doc.root};
  std::set<std::pair<int, int>> seen;
  while (!stack.empty()) {
    const YAML::Node node = stack.back();
    stack.pop_back();
    if (!node.IsMap() && !node.IsSequence()) continue;
    const YAML::Mark mark = node.Mark();
    if (mark.line >= 0 && !seen.insert({mark.line, mark.column}).second) continue;
    if (node.IsSequence()) {
      for (const YAML::Node& child : node) stack.push_back(child);
      continue;
    }
    std::map<std::string, YAML::Node> first;
    for (const auto& entry : node) {
      stack.push_back(entry.second);
      if (!entry.first.IsScalar()) continue;  // named by reject_unknown_keys where a field is read
      const auto [it, inserted] = first.emplace(entry.first.Scalar(), entry.first);
      if (!inserted) {
        throw InputError(where(doc, entry.first) + ": field '" + entry.first.Scalar() + "' is given twice (first at line " +
                         std::to_string(it->second.Mark().line + 1) +
                         "); YAML would keep only the first, so remove one of them");
      }
    }
  }
}

}  // namespace

YamlDoc parse_yaml_text(const std::string& text, const std::string& name) {
  // an image or another binary file given where a YAML file belongs (`--world map.pgm`) would otherwise
  // be reported as whatever syntax error its bytes happen to make
  if (const auto nul = text.find('\0'); nul != std::string::npos) {
    const auto line = std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(nul), '\n') + 1;
    throw InputError(name + ":" + std::to_string(line) + ": holds binary data (a NUL byte), not YAML text; is this "
                     "an image or another binary file given where a YAML file belongs?");
  }
  // yaml-cpp parses nesting by recursion and gives up on deep files with a bare "bad file": no file of
  // ours nests more than a few levels, so more than kMaxDepth flow or block openings is refused first
  constexpr int kMaxDepth = 64;
  int depth = 0, line = 1, column = 0;
  bool quoted = false, comment = false;
  char quote = 0;
  char prev = '\n';  // the last character on the line that is not a space
  for (const char c : text) {
    ++column;
    if (c == '\n') {
      ++line;
      column = 0;
      comment = false;
      prev = '\n';
      continue;
    }
    if (comment) continue;
    if (quoted) {
      if (c == quote) quoted = false;
      continue;
    }
    const char before = prev;
    if (c != ' ' && c != '\t') prev = c;
    // a quote opens a quoted scalar only where a scalar starts (an apostrophe inside a word does not)
    if ((c == '"' || c == '\'') && std::strchr("\n[{,:-", before) != nullptr) {
      quoted = true;
      quote = c;
    } else if (c == '#') {
      comment = true;
    } else if ((c == '[' || c == '{') && (depth > 0 || std::strchr("\n:-", before) != nullptr)) {
      // a flow collection opens where a value starts, or anywhere inside another (a plain scalar in block
      // context may hold brackets as text)
      if (++depth > kMaxDepth) {
        throw InputError(name + ":" + std::to_string(line) + ":" + std::to_string(column) + ": YAML nested deeper than " +
                         std::to_string(kMaxDepth) + " levels of [ ] or { }; no aplnav file needs more than a few");
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  // a second document (after a `---` line) would be ignored without a word: two files pasted into one.
  // Found in the text, not with YAML::LoadAll, which yaml-cpp 0.7 can loop in without end (and without
  // bound on memory) on a stray closing bracket, as fuzzing found
  {
    bool content = false, marker = false;
    int line_no = 0;
    for (std::size_t pos = 0; pos < text.size();) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = text.size();
      std::string l = text.substr(pos, end - pos);
      pos = end + 1;
      ++line_no;
      if (!l.empty() && l.back() == '\r') l.pop_back();
      const bool is_marker = l.compare(0, 3, "---") == 0 && (l.size() == 3 || l[3] == ' ' || l[3] == '\t');
      std::string rest = is_marker ? l.substr(3) : l;
      const auto first = rest.find_first_not_of(" \t");
      // comments, document end markers and directives (`%YAML 1.2`, before a `---`) are not content
      const bool has_content = first != std::string::npos && rest[first] != '#' && !(l.compare(0, 3, "...") == 0) &&
                               !(!is_marker && l[0] == '%');
      if (is_marker && content) marker = true;
      if (has_content && marker) {
        throw InputError(name + ":" + std::to_string(line_no) + ":1: a second YAML document (after '---'); an aplnav "
                         "YAML file holds one document: remove the '---' line and what follows, or merge the two");
      }
      if (has_content) content = true;
    }
  }
  YamlDoc doc{name, YAML::Node()};
  try {
    doc.root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(name + ":" + std::to_string(e.mark.line + 1) + ":" +
                     std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  reject_duplicate_keys(doc);
  return doc;
}

YamlDoc load_yaml_file(const std::string& path) {
  // a device or a pipe (`map: /dev/zero`) would be read until memory runs out, and no YAML file of ours
  // comes near 64 MiB
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    throw InputError(path + ": is not a regular file (a folder, a device or a pipe); give a YAML file");
  }
  constexpr std::uintmax_t kMaxYamlBytes = 64u << 20;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxYamlBytes) {
    throw InputError(path + ": a YAML file of " + std::to_string(size) + " bytes; aplnav's YAML files are at most " +
                     std::to_string(kMaxYamlBytes) + " bytes");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file (missing or unreadable)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_yaml_text(buffer.str(), path);
}

std::string shortest_number(double v) {
  char buf[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string where(const YamlDoc& doc, const YAML::Node& node) {
  if (!node.IsDefined()) return doc.path;
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return doc.path;
  return doc.path + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

const YAML::Node& require_map(const YamlDoc& doc, const YAML::Node& node, const std::string& context) {
  if (!node.IsMap()) {
    throw InputError(where(doc, node) + ": " + context + " must be a mapping of fields, found " +
                     describe(node));
  }
  return node;
}

YAML::Node require_field(const YamlDoc& doc, const YAML::Node& parent, const std::string& key,
                         const std::string& context) {
  YAML::Node node = parent[key];
  if (!node.IsDefined() || node.IsNull()) {
    throw InputError(where(doc, parent) + ": " + context + " has no field '" + key +
                     "', which is required");
  }
  return node;
}

double read_double(const YamlDoc& doc, const YAML::Node& node, const std::string& what) {
  double value = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
    throw InputError(where(doc, node) + ": " + what + " must be a finite number, found " +
                     describe(node));
  }
  return value;
}

int read_int(const YamlDoc& doc, const YAML::Node& node, const std::string& what) {
  int value = 0;
  if (!node.IsScalar() || !YAML::convert<int>::decode(node, value)) {
    throw InputError(where(doc, node) + ": " + what + " must be a whole number, found " +
                     describe(node));
  }
  return value;
}

bool read_bool(const YamlDoc& doc, const YAML::Node& node, const std::string& what) {
  bool value = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
    throw InputError(where(doc, node) + ": " + what + " must be true or false, found " +
                     describe(node));
  }
  return value;
}

std::string read_string(const YamlDoc& doc, const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar() || node.Scalar().empty()) {
    throw InputError(where(doc, node) + ": " + what + " must be a non-empty string, found " +
                     describe(node));
  }
  return node.Scalar();
}

Eigen::Vector2d read_point(const YamlDoc& doc, const YAML::Node& node, const std::string& what) {
  if (!node.IsSequence() || node.size() != 2) {
    throw InputError(where(doc, node) + ": " + what + " must be a point [x, y] in metres, found " +
                     describe(node));
  }
  return {read_double(doc, node[0], what + " x"), read_double(doc, node[1], what + " y")};
}

std::vector<Eigen::Vector2d> read_points(const YamlDoc& doc, const YAML::Node& node,
                                         const std::string& what) {
  if (!node.IsSequence()) {
    throw InputError(where(doc, node) + ": " + what + " must be a list of points [[x, y], ...], found " +
                     describe(node));
  }
  if (node.size() > kMaxPolygonPoints) {
    throw InputError(where(doc, node) + ": " + what + " has " + std::to_string(node.size()) + " points, more than the " +
                     std::to_string(kMaxPolygonPoints) + " aplnav takes; simplify the outline");
  }
  std::vector<Eigen::Vector2d> points;
  points.reserve(node.size());
  for (std::size_t i = 0; i < node.size(); ++i) {
    points.push_back(read_point(doc, node[i], what + " point " + std::to_string(i + 1)));
  }
  return points;
}

void reject_unknown_keys(const YamlDoc& doc, const YAML::Node& node,
                         const std::vector<std::string>& allowed, const std::string& context) {
  for (const auto& entry : node) {
    // a list or mapping as a key (`{polygon:, [[0, 0], ...]}`) names no field
    if (!entry.first.IsScalar()) {
      throw InputError(where(doc, entry.first) + ": " + context + " has " + describe(entry.first) +
                       " as a field name; fields are written `name: value` (a comma too many after a name?)");
    }
    const std::string key = entry.first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(where(doc, entry.first) + ": " + context + " has unknown field '" + key +
                       "'; known fields: " + list);
    }
  }
}

}  // namespace aplnav
