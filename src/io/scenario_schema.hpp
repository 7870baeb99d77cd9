// The scenario's one description: every section as a table of fields (key, member, unit, rule)
// and, for the few shapes a table cannot say (the reference kinds, lists of trailers and
// waypoints, a speed factor given as one number or two), one reader and one writer side by side.
// From it come the loader (parse_scenario), the writer (scenario_to_yaml, scenario_to_json,
// summary.json's echo, Python's to_dict) and the sweep's typed edits (edit_scenario).
#pragma once

#include "yaml_reader.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <variant>
#include <vector>

namespace ntrailer::detail {

/// The written form of a scenario: an ordered tree, in the order of the schema.
using Tree = nlohmann::ordered_json;

/// How a scenario tree is read.
struct ReadContext {
  /// false: a whole scenario onto the defaults (required keys must be there); true: an edit that
  /// changes only the keys it has (ScenarioEdit), lists addressed element by element.
  bool overlay{false};
  std::string base_dir;  ///< folder that relative file names resolve against
};

/// Reads the sections of `root` into `sc` (see ReadContext). Refuses unknown keys, values that
/// break their field's rule and sections that do not apply to the task; rules across sections
/// are resolve_scenario's.
void read_scenario_tree(const YAML::Node& root, Scenario& sc, const ReadContext& context);

/// Built path plans, keyed by everything a plan depends on, so that a sweep builds each distinct
/// plan once. Thread-safe.
class PlanCache {
 public:
  std::shared_ptr<const PathPlan<double>> find(const std::string& key) const;
  void insert(const std::string& key, std::shared_ptr<const PathPlan<double>> plan);

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const PathPlan<double>>> plans_;
};

/// Checks the rules that join sections (sizes per trailer, the task's reference, timing, limits,
/// the log's size) and builds what the run uses from what the scenario says: the reference
/// object, the path plan (through `cache` when given), the vision period in control periods,
/// the guard's period and the warnings.
void resolve_scenario(Scenario& sc, PlanCache* cache = nullptr);

/// What the scenario asks for that the paper advises against, without being wrong (see
/// Scenario::warnings).
std::vector<std::string> scenario_warnings(const Scenario& sc);

/// The complete tree of a scenario: every key of the schema that applies to its task, defaults
/// written out, data read from files inline; absent limits (infinite) and unset options left out.
Tree scenario_tree(const Scenario& sc);

/// The tree as YAML text (block style, numbers in their shortest round-trip form).
std::string tree_to_yaml(const Tree& tree);

/// A tagged mapping that an edit uses for list elements: {index: value} or {"*": value}.
inline constexpr const char* kElementsTag = "!ntrailer-elements";

}  // namespace ntrailer::detail
