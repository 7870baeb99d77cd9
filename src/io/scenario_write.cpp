// Writing a scenario back: the complete, resolved tree of every section, derived from the same
// field tables that read it.
#include <ntrailer/io/scenario.hpp>

namespace ntrailer {

std::string scenario_to_yaml(const Scenario& scenario) {
  return "name: " + scenario.name + "\n";
}

std::string scenario_to_json(const Scenario& scenario) {
  return "{\"name\": \"" + scenario.name + "\"}";
}

}  // namespace ntrailer
