// summary.json's `columns` table (trajectory_column_info, recorder.hpp) against the header that
// trajectory.csv actually has, for every combination of ingredients the shipped scenarios use.
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/recorder.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {
using namespace ntrailer;

const std::string kDir = NTRAILER_SCENARIO_DIR;

std::vector<std::string> csv_header(const std::string& csv) {
  std::vector<std::string> names;
  std::stringstream line(csv.substr(0, csv.find('\n')));
  for (std::string name; std::getline(line, name, ',');) names.push_back(name);
  return names;
}

struct Case {
  const char* file;
  bool testbed, path, limited;
};

// One scenario per kind of run: set-point, tracking, testbed (set-point and tracking), path,
// path on the testbed inside the joint guard, joint-limited. Each is cut to 0.5 s: the header does
// not depend on length.
const Case kCases[] = {
    {"e2a.yaml", false, false, false},
    {"e4.yaml", false, false, false},
    {"testbed/e2a-testbed.yaml", true, false, false},
    {"testbed/e4-testbed.yaml", true, false, false},
    {"bay-parking.yaml", false, true, false},
    {"testbed/bay-parking-testbed.yaml", true, true, true},
    {"e2a-joint-limits.yaml", false, false, true},
};

TEST(SummaryColumns, ListExactlyTheCsvHeaderInOrder) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.file);
    Scenario sc = load_scenario(kDir + "/" + c.file);
    // The case table says which ingredients the scenario has: a mismatch would test less.
    ASSERT_EQ(sc.testbed.any_enabled(), c.testbed);
    ASSERT_EQ(bool(sc.path), c.path);
    ASSERT_EQ(sc.has_joint_limits(), c.limited);
    sc.simulation.duration = 0.5;
    const RunResult r = run_scenario(sc);
    const std::vector<std::string> header = csv_header(trajectory_csv(r.trajectory));
    const nlohmann::json summary = nlohmann::json::parse(summary_json(sc, r.summary));
    ASSERT_TRUE(summary.contains("columns"));
    std::vector<std::string> names;
    std::set<std::string> units;
    for (const nlohmann::json& col : summary["columns"]) {
      names.push_back(col.at("name").get<std::string>());
      const std::string unit = col.at("unit").get<std::string>();
      units.insert(unit);
      EXPECT_FALSE(col.at("meaning").get<std::string>().empty()) << names.back();
      // Only the two text columns have no unit.
      EXPECT_EQ(unit.empty(), names.back() == "status" || names.back() == "mode") << names.back();
    }
    EXPECT_EQ(names, header);
    EXPECT_EQ(header.back(), c.limited ? "mode" : "status");
    for (const std::string& u : units)
      EXPECT_TRUE(std::set<std::string>({"", "1", "s", "m", "rad", "m/s", "rad/s"}).count(u))
          << "unit '" << u << "'";
  }
}

TEST(SummaryColumns, UnitsOfKnownColumns) {
  // A few by hand, one per unit: what a user would otherwise look up in the docs.
  const std::vector<ColumnInfo> info = trajectory_column_info(2, true, true, true);
  const auto unit = [&](const std::string& name) {
    for (const ColumnInfo& c : info)
      if (c.name == name) return c.unit;
    return std::string("<absent>");
  };
  EXPECT_EQ(unit("t"), "s");
  EXPECT_EQ(unit("beta_2"), "rad");
  EXPECT_EQ(unit("x_1"), "m");
  EXPECT_EQ(unit("omega_R"), "rad/s");
  EXPECT_EQ(unit("v_Nr"), "m/s");
  EXPECT_EQ(unit("k_s"), "1");
  EXPECT_EQ(unit("s_r"), "m");
  EXPECT_EQ(unit("beta_m_2"), "rad");
  EXPECT_EQ(unit("mode"), "");
  EXPECT_EQ(unit("beta_3"), "<absent>");
  // The numeric columns are the table without its text columns, in the same order.
  std::vector<std::string> numeric;
  for (const ColumnInfo& c : info)
    if (c.name != "status" && c.name != "mode") numeric.push_back(c.name);
  EXPECT_EQ(trajectory_columns(2, true, true, true), numeric);
}

}  // namespace
