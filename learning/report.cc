// Writing results for people and plotting programs (see report.h).
#include "learning/report.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "learning/stats.h"
#include "worlds/errors.h"

namespace aplnav::learning {
namespace fs = std::filesystem;

std::string fmt(const char* format, double v) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string csv_num(double v) { return std::isfinite(v) ? fmt("%.6f", v) : std::string(); }

std::string p_value(double p) {
  if (!std::isfinite(p)) return "n/a";
  if (p < 0.001) return "< 0.001";
  return fmt("%.3f", p);
}

std::string pad(std::string s, std::size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError("cannot write " + path.string() + " (does its folder exist and is it writable?)");
  out << text;
  if (!out) throw InputError("writing " + path.string() + " failed (disk full?)");
}

void write_file_atomic(const fs::path& path, const std::string& text) {
  static std::atomic<unsigned long> counter{0};
  const fs::path tmp = path.string() + ".tmp" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  write_file(tmp, text);
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError("cannot write " + path.string() + ": " + ec.message());
  }
}

std::string dat_rows(const std::vector<std::pair<double, double>>& pts) {
  std::string s;
  for (const auto& [x, y] : pts) s += fmt("%.6f", x) + " " + fmt("%.6f", y) + "\n";
  return s;
}

std::string violin(const std::vector<double>& v, double centre) {
  const auto k = kernel_density(v, 80);
  if (k.empty()) return fmt("%.6f", centre - 0.3) + " " + fmt("%.6f", v.empty() ? 0.0 : v[0]) + "\n" +
                        fmt("%.6f", centre + 0.3) + " " + fmt("%.6f", v.empty() ? 0.0 : v[0]) + "\n";
  double peak = 0.0;
  for (const auto& p : k) peak = std::max(peak, p.second);
  std::vector<std::pair<double, double>> outline;
  for (const auto& [y, d] : k) outline.emplace_back(centre + 0.35 * d / peak, y);
  for (auto it = k.rbegin(); it != k.rend(); ++it) outline.emplace_back(centre - 0.35 * it->second / peak, it->first);
  outline.push_back(outline.front());
  return dat_rows(outline);
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    std::error_code ec;
    if (!dir.empty() && fs::exists(fs::path(dir) / program, ec)) return true;
  }
  return false;
}

bool run_gnuplot(const std::string& dir, const std::vector<std::string>& scripts, std::string& note) {
  if (!on_path("gnuplot")) {
    note = "gnuplot is not installed (Debian package gnuplot-nox); the scripts are in " + dir;
    return false;
  }
  std::string cmd = "cd '" + dir + "' && gnuplot";
  for (const std::string& s : scripts) cmd += " " + s;
  cmd += " > gnuplot.log 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    note = "gnuplot failed; see " + (fs::path(dir) / "gnuplot.log").string();
    return false;
  }
  return true;
}

}  // namespace aplnav::learning
