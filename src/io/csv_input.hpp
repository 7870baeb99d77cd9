// Data files a scenario names (trajectory inputs and samples, waypoints): CSV text with a header
// line naming the columns, '#' comment lines, numbers only.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace ntrailer::detail {

/// `file` relative to `base_dir` (the folder of the file that names it), unless absolute.
std::string resolve_file(const std::string& base_dir, const std::string& file);

/// The columns asked for from a CSV file (optional ones may be missing: empty vectors). Errors
/// name `key_path` (the key that names the file) or "<file>:<line>.<column>".
std::map<std::string, std::vector<double>> read_csv_columns(
    const std::string& file, const std::string& key_path, const std::vector<std::string>& required,
    const std::vector<std::string>& optional);

}  // namespace ntrailer::detail
