// Writing results for people and plotting programs: numbers as the tables and CSVs print them, files
// written or refused with their name, violin outlines and point lists for gnuplot, and gnuplot itself
// when it is installed. Shared by the synthetic study (study.h) and the comparison of methods
// (compare.h).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace aplnav::learning {

// printf-formatted, "n/a" for NaN or infinity.
std::string fmt(const char* format, double v);
// A CSV number (%.6f): empty when undefined (e.g. the global time ratio when it was not computed).
std::string csv_num(double v);
// "< 0.001", "0.042", or "n/a".
std::string p_value(double p);
// `s` padded with spaces to `width`.
std::string pad(std::string s, std::size_t width);

// Writes a whole file (binary, truncating).
// @throws InputError naming the file if it cannot be written.
void write_file(const std::filesystem::path& path, const std::string& text);

// The same, through a temporary file renamed into place, so that readers (and other threads writing
// the same content) never see a partial file.
// @throws InputError naming the file if it cannot be written.
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

// "x y" lines of points for gnuplot.
std::string dat_rows(const std::vector<std::pair<double, double>>& pts);
// The outline of a violin at x = centre for values v (half width 0.35 at the densest point), as
// dat_rows.
std::string violin(const std::vector<double>& v, double centre);

// True if `program` is an executable file on the PATH.
bool on_path(const std::string& program);
// Runs gnuplot on `scripts` in `dir` (output in dir/gnuplot.log); true if it drew them, else false with
// `note` saying why (gnuplot missing, or failed).
bool run_gnuplot(const std::string& dir, const std::vector<std::string>& scripts, std::string& note);

}  // namespace aplnav::learning
