#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "sim/sim.h"

namespace rowtrace::sim {
namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) {
    while (!field.empty() && (field.back() == ' ' || field.back() == '\r')) field.pop_back();
    while (!field.empty() && field.front() == ' ') field.erase(0, 1);
    fields.push_back(field);
  }
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

double ParseNumber(const std::string& text, const FileLoc& loc, const std::string& what) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno != 0 || !std::isfinite(v))
    throw InputError(loc, what + ": expected a number, not '" + text + "'");
  return v;
}

constexpr int kMaxImageSide = 32768;  // as rowtrace render --size

int Width(const std::string& text, const FileLoc& loc) {
  const double w = ParseNumber(text, loc, "width");
  if (w < 1 || w > kMaxImageSide || w != std::floor(w))
    throw InputError(loc, "width: expected a whole number from 1 to " +
                              std::to_string(kMaxImageSide) + ", not '" + text + "'");
  return static_cast<int>(w);
}

}  // namespace

double Profile::Total() const {
  double s = 0;
  for (double v : seconds) s += v;
  return s;
}

int Profile::Rows() const {
  int n = 0;
  for (int r : rows) n += r;
  return n;
}

Profile ParseProfile(const std::string& text, const std::string& file) {
  Profile p;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  int col_band = -1, col_rows = -1, col_seconds = -1, col_width = -1, col_bytes = -1,
      col_first = -1;
  size_t columns = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const FileLoc loc{file, line_no, 0};
    if (line.empty()) continue;
    if (line[0] == '#') {
      const size_t at = line.find("width=");
      if (at != std::string::npos)
        p.width = Width(line.substr(at + 6, line.find(' ', at) - at - 6), loc);
      const size_t wire_at = line.find("wire=");
      if (wire_at != std::string::npos) {
        p.wire = line.substr(wire_at + 5, line.find(' ', wire_at) - wire_at - 5);
        if (p.wire != "png" && p.wire != "rgb8" && p.wire != "float" && p.wire != "raw")
          throw InputError(loc, "wire: expected png, rgb8, float or raw, not '" + p.wire + "'");
      }
      continue;
    }
    const std::vector<std::string> fields = SplitCsv(line);
    if (!header) {
      for (size_t i = 0; i < fields.size(); ++i) {
        const int c = static_cast<int>(i);
        if (fields[i] == "band")
          col_band = c;
        else if (fields[i] == "rows")
          col_rows = c;
        else if (fields[i] == "seconds")
          col_seconds = c;
        else if (fields[i] == "width")
          col_width = c;
        else if (fields[i] == "bytes")
          col_bytes = c;
        else if (fields[i] == "first_row")
          col_first = c;
      }
      if (col_band < 0 || col_rows < 0 || col_seconds < 0)
        throw InputError(loc,
                         "expected a header naming the columns band, rows and seconds (rowtrace "
                         "render --profile)");
      columns = fields.size();
      header = true;
      continue;
    }
    if (fields.size() != columns)
      throw InputError(loc, "expected " + std::to_string(columns) + " fields, found " +
                                std::to_string(fields.size()));
    const double band = ParseNumber(fields[col_band], loc, "band");
    if (band != static_cast<double>(p.seconds.size()))
      throw InputError(loc, "band " + fields[col_band] + " out of order: expected band " +
                                std::to_string(p.seconds.size()));
    const double rows = ParseNumber(fields[col_rows], loc, "rows");
    if (rows < 1 || rows != std::floor(rows))
      throw InputError(loc,
                       "rows: expected a positive whole number, not '" + fields[col_rows] + "'");
    // The bands tile the image from its top row: each starts where the last ended.
    const int first_row = p.Rows();
    if (first_row + rows > kMaxImageSide)
      throw InputError(loc, "rows: the bands reach past row " + std::to_string(kMaxImageSide) +
                                ", the tallest image rowtrace renders");
    if (col_first >= 0 && ParseNumber(fields[col_first], loc, "first_row") != first_row)
      throw InputError(
          loc, "first_row " + fields[col_first] + ": expected " + std::to_string(first_row) +
                   ", where the band before ends (bands may not overlap or leave gaps)");
    const double seconds = ParseNumber(fields[col_seconds], loc, "seconds");
    if (seconds < 0)
      throw InputError(loc, "seconds: must not be negative, not '" + fields[col_seconds] + "'");
    if (col_width >= 0) p.width = Width(fields[col_width], loc);
    if (col_bytes >= 0) {
      const double bytes = ParseNumber(fields[col_bytes], loc, "bytes");
      if (bytes < 0)
        throw InputError(loc, "bytes: must not be negative, not '" + fields[col_bytes] + "'");
      // The widest wire sends a pixel's colours as floats and its origin: 13 bytes.
      const double most = rows * (p.width > 0 ? p.width : kMaxImageSide) * 13.0 + 4096;
      if (bytes > most)
        throw InputError(loc, "bytes: " + fields[col_bytes] + " is more than a band of " +
                                  fields[col_rows] + " rows can take on any wire");
      p.bytes.push_back(bytes);
    }
    p.seconds.push_back(seconds);
    p.rows.push_back(static_cast<int>(rows));
  }
  if (!header)
    throw InputError(FileLoc{file, 0, 0}, "empty profile: expected a header and one line per band");
  if (p.seconds.empty()) throw InputError(FileLoc{file, line_no, 0}, "the profile has no bands");
  return p;
}

Profile ReadProfile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(FileLoc{path, 0, 0}, "cannot open the profile");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseProfile(text.str(), path);
}

}  // namespace rowtrace::sim
