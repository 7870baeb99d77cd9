#include "csv_input.hpp"

#include "yaml_reader.hpp"

#include <ntrailer/io/input.hpp>

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <locale>
#include <sstream>

namespace ntrailer::detail {

std::map<std::string, std::vector<double>> read_csv_columns(
    const std::string& file, const std::string& key_path, const std::vector<std::string>& required,
    const std::vector<std::string>& optional) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0)
    fail(key_path, "names a file that cannot be opened", "'" + file + "'");
  // Regular files only (no directory, FIFO or device), read up to the cap.
  std::istringstream in(read_bounded_file(file, kMaxDataFileBytes, key_path));
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::string> header;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) {
      const auto b = c.find_first_not_of(" \t\r"), e = c.find_last_not_of(" \t\r");
      cells.push_back(b == std::string::npos ? "" : c.substr(b, e - b + 1));
    }
    return cells;
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    header = split(line);
    break;
  }
  std::vector<int> index;
  std::string names;
  for (const std::string& r : required) names += (names.empty() ? "" : ", ") + r;
  for (const std::string& r : required) {
    const auto it = std::find(header.begin(), header.end(), r);
    if (it == header.end())
      fail(key_path, "names a CSV file whose header must have the columns " + names,
           "'" + file + "' without '" + r + "'");
    index.push_back(int(it - header.begin()));
  }
  std::vector<std::string> present = required;
  for (const std::string& o : optional) {
    const auto it = std::find(header.begin(), header.end(), o);
    if (it == header.end()) continue;
    index.push_back(int(it - header.begin()));
    present.push_back(o);
  }
  std::map<std::string, std::vector<double>> out;
  for (const std::string& c : present) out[c];
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != header.size())
      fail(file + ":" + std::to_string(line_no),
           "must have one value per column of the header (" + std::to_string(header.size()) + ")",
           std::to_string(cells.size()) + " values");
    for (std::size_t c = 0; c < present.size(); ++c) {
      const std::string& cell = cells[index[c]];
      double v = 0;
      std::istringstream is(cell);
      is.imbue(std::locale::classic());
      is >> v;
      if (is.fail() || !is.eof() || !std::isfinite(v))
        fail(file + ":" + std::to_string(line_no) + "." + present[c], "must be a finite number",
             "'" + cell + "'");
      out[present[c]].push_back(v);
    }
  }
  if (out[required.front()].size() < 2)
    fail(key_path, "names a CSV file that must hold at least 2 rows of samples",
         std::to_string(out[required.front()].size()) + " in '" + file + "'");
  return out;
}

std::string resolve_file(const std::string& base_dir, const std::string& file) {
  if (file.empty() || file[0] == '/' || base_dir.empty()) return file;
  return base_dir + "/" + file;
}

}  // namespace ntrailer::detail
