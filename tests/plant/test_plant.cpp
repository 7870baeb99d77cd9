// The physics plant (plant/plant.hpp, plant.model: mujoco): the generated model, the scenario
// keys and their refusals, the refusal without MuJoCo, agreement with the kinematic plant where
// physics should agree, determinism, and composition with the testbed, the guard and a path.
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/recorder.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/plant/plant.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {
using namespace ntrailer;
namespace fs = std::filesystem;

const std::string kDir = NTRAILER_SCENARIO_DIR;

std::string file_text(const std::string& rel) {
  std::ifstream in(kDir + "/" + rel);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// A shipped scenario with a plant section appended.
Scenario with_plant(const std::string& rel, const std::string& plant) {
  return parse_scenario(file_text(rel) + "plant:\n" + plant, rel);
}

std::string refusal_of(const std::string& yaml) {
  try {
    parse_scenario(yaml, "test");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(accepted)";
}

#define REQUIRE_MUJOCO() \
  if (!mujoco_available()) GTEST_SKIP() << "this build has no MuJoCo"

// ---- the generated model ------------------------------------------------------------------

TEST(PhysicsModel, TheMjcfNamesEveryBodyJointAndMotorOfTheChain) {
  const Scenario sc = with_plant("e4.yaml", "  model: mujoco\n");
  const std::string xml = mujoco_model_xml(sc.vehicle(), sc.plant);
  for (const char* name :
       {"body name=\"tractor\"", "freejoint name=\"tractor\"", "joint name=\"hitch_1\"",
        "joint name=\"hitch_3\"", "body name=\"trailer_3\"", "velocity name=\"motor_right\"",
        "velocity name=\"motor_left\"", "integrator=\"implicit\"", "timestep=\"0.001\""})
    EXPECT_NE(xml.find(name), std::string::npos) << name;
  EXPECT_EQ(xml.find("hitch_4"), std::string::npos);
  // The same parameters give the same bytes.
  EXPECT_EQ(xml, mujoco_model_xml(sc.vehicle(), sc.plant));
}

TEST(PhysicsModel, BodiesMassesAndHitchesMatchTheVehicle) {
  REQUIRE_MUJOCO();
  Scenario sc = with_plant("e4.yaml", "  model: mujoco\n  trailer_masses: [0.3, 0.4, 2.0]\n");
  const Vehicle<double> v = sc.vehicle();
  MujocoPlant plant(v, sc.plant, plant_model_xml(v, sc.plant), sc.initial_state());
  const PhysicsModelInfo info = plant.info();
  // world + tractor + its 2 wheels + 3 trailers with 2 wheels each.
  EXPECT_EQ(info.bodies, 1 + 1 + 2 + 3 * 3);
  // the free joint, 2 driven wheels, 3 hitches, 6 passive wheels.
  EXPECT_EQ(info.joints, 1 + 2 + 3 + 6);
  EXPECT_EQ(info.actuators, 2);
  EXPECT_DOUBLE_EQ(info.timestep, 0.001);
  ASSERT_EQ(info.masses.size(), 4u);
  EXPECT_DOUBLE_EQ(info.masses[0], 1.2);
  EXPECT_DOUBLE_EQ(info.masses[1], 0.3);
  EXPECT_DOUBLE_EQ(info.masses[2], 0.4);
  EXPECT_DOUBLE_EQ(info.masses[3], 2.0);
  EXPECT_NEAR(info.total_mass, 1.2 + 0.3 + 0.4 + 2.0 + 8 * 0.03, 1e-12);
  // The hitches where the kinematic model has them (Fig. 1), the tractor at the origin facing +x
  // and beta = 0: H_i from segment_poses of the configuration with that tractor posture.
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(3);
  const Posture<double> qN = last_trailer_posture(v, Posture<double>{0, 0, 0}, zero);
  Eigen::VectorXd q(6);
  q << 0, 0, 0, qN.theta, qN.x, qN.y;
  std::vector<SegmentPose<double>> poses(4);
  segment_poses(v, q, poses);
  ASSERT_EQ(info.hitches.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(info.hitches[i].x(), poses[i + 1].hitch.x(), 1e-12) << i;
    EXPECT_NEAR(info.hitches[i].y(), poses[i + 1].hitch.y(), 1e-12) << i;
  }
  EXPECT_NEAR(info.hitches[0].x(), -0.048, 1e-12);  // L_h1 behind the axle
  EXPECT_NEAR(info.hitches[2].x(), -(0.048 + 0.229 + 0.048 + 0.229 + 0.032), 1e-12);
}

TEST(PhysicsModel, ThePlantStartsAtTheScenariosConfiguration) {
  REQUIRE_MUJOCO();
  const Scenario sc = with_plant("e2a.yaml", "  model: mujoco\n");
  const Vehicle<double> v = sc.vehicle();
  Eigen::VectorXd q0 = sc.initial_state();
  q0.head(3) << 0.2, -0.1, 0.3;
  MujocoPlant plant(v, sc.plant, plant_model_xml(v, sc.plant), q0);
  Eigen::VectorXd q = q0;
  plant.advance(q, Velocity<double>::Zero(), 0.001);  // one step at rest
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(q[i], q0[i], 1e-5) << i;
}

TEST(PhysicsModel, AUserFileMustHaveTheChainsNames) {
  REQUIRE_MUJOCO();
  const Scenario sc = with_plant("e2a.yaml", "  model: mujoco\n");
  const Vehicle<double> v = sc.vehicle();
  const std::string xml = replaced(mujoco_model_xml(v, sc.plant), "\"hitch_2\"", "\"joint_2\"");
  try {
    MujocoPlant plant(v, sc.plant, xml, sc.initial_state());
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "plant: the model has no joint 'hitch_2'");
  }
}

// ---- the scenario's keys ------------------------------------------------------------------

TEST(PhysicsSchema, KeysAreReadWrittenBackAndRefusedInOneLine) {
  const Scenario sc = with_plant("e4.yaml",
                                 "  model: mujoco\n  friction: 0.3\n  motor_torque: 0.05\n"
                                 "  trailer_masses: [0.35, 0.35, 1.5]\n  motor_speed: 12\n");
  EXPECT_EQ(sc.plant.model, PlantModel::mujoco);
  EXPECT_DOUBLE_EQ(sc.plant.friction, 0.3);
  EXPECT_DOUBLE_EQ(sc.plant.motor_speed, 12);
  EXPECT_EQ(sc.plant.trailer_masses, (std::vector<double>{0.35, 0.35, 1.5}));
  // Written back and read again: the same text.
  const std::string yaml = scenario_to_yaml(sc);
  EXPECT_NE(
      yaml.find("plant:\n  model: \"mujoco\"\n  integrator: \"implicit\"\n  timestep: 0.001\n"),
      std::string::npos)
      << yaml;
  EXPECT_EQ(scenario_to_yaml(parse_scenario(yaml, "again")), yaml);
  // The kinematic plant is written as its name only.
  const std::string kin = scenario_to_yaml(load_scenario("e4"));
  EXPECT_NE(kin.find("plant:\n  model: \"kinematic\"\n"), std::string::npos);
  EXPECT_EQ(kin.find("friction"), std::string::npos);

  const std::string e4 = file_text("e4.yaml");
  EXPECT_EQ(refusal_of(e4 + "plant: {model: mujoko}\n"),
            "plant.model: must be kinematic or mujoco; did you mean 'mujoco'? (got 'mujoko')");
  EXPECT_EQ(refusal_of(e4 + "plant: {model: mujoco, integrator: rk4}\n"),
            "plant.integrator: must be implicit or euler (got 'rk4')");
  EXPECT_EQ(refusal_of(e4 + "plant: {model: mujoco, friction: -1}\n"),
            "plant.friction: must be > 0 (got -1)");
  EXPECT_EQ(refusal_of(e4 + "plant: {friction: 0.5}\n"),
            "plant.friction: applies to plant.model: mujoco only (got 0.5)");
  EXPECT_EQ(refusal_of(e4 + "plant: {model: mujoco, trailer_masses: [1, 2]}\n"),
            "plant.trailer_masses: must list one mass per trailer (3) (got 2 values)");
  EXPECT_EQ(refusal_of(e4 + "plant: {model: mujoco, trailer_masses: [1, 0, 2]}\n"),
            "plant.trailer_masses[1]: must be > 0 (got 0)");
  EXPECT_EQ(refusal_of(e4 + "plant: {model: mujoco, timestep: 0.0003}\n"),
            "plant.timestep: must divide simulation.control_period / simulation.substeps (0.001 "
            "s) into whole steps (got 3e-04)");
  EXPECT_EQ(refusal_of(e4 + "plant: {model: mujoco, mass: 1}\n").substr(0, 45),
            "plant.mass: is not a known key here; known ke");
}

// ---- without MuJoCo ---------------------------------------------------------------------

TEST(PhysicsRefusal, ABuildWithoutMujocoRefusesThePhysicsPlantInOneLine) {
  PlantParams p;
  EXPECT_FALSE(plant_refusal(p, false));  // the kinematic plant needs nothing
  p.model = PlantModel::mujoco;
  EXPECT_FALSE(plant_refusal(p, true));
  const std::optional<std::string> why = plant_refusal(p, false);
  ASSERT_TRUE(why);
  EXPECT_EQ(*why,
            "plant.model: mujoco needs MuJoCo, which this build of ntrailer lacks: install "
            "libmujoco-dev (scripts/install-deps.sh) and rebuild with -DNTRAILER_WITH_MUJOCO=ON");
  EXPECT_EQ(why->find('\n'), std::string::npos);
  // This build: the run either works or is refused with exactly that line.
  Scenario sc = with_plant("e2a.yaml", "  model: mujoco\n");
  sc.simulation.duration = 0.1;
  if (mujoco_available()) {
    EXPECT_NO_THROW(run_scenario(sc));
  } else {
    try {
      run_scenario(sc);
      FAIL() << "ran without MuJoCo";
    } catch (const Error& e) {
      EXPECT_EQ(e.what(), *why);
      EXPECT_EQ(e.kind(), ErrorKind::invalid_input);
    }
  }
}

// ---- agreement where physics should agree --------------------------------------------------

struct Difference {
  double max_position{0};  ///< max over the run of |P_N(physics) - P_N(kinematic)| [m]
  double max_joint{0};     ///< max over the run and the joints of |beta_i difference| [rad]
};

Difference compare_plants(const std::string& rel, RunResult* physics_out = nullptr,
                          RunResult* kinematic_out = nullptr) {
  const Scenario kin = load_scenario_file(kDir + "/" + rel);
  const Scenario phys = with_plant(rel, "  model: mujoco\n");
  const RunResult a = run_scenario(kin), b = run_scenario(phys);
  const TrajectoryTable &k = a.trajectory, &p = b.trajectory;
  EXPECT_EQ(k.rows(), p.rows());
  Difference d;
  for (std::size_t r = 0; r < std::min(k.rows(), p.rows()); ++r) {
    d.max_position =
        std::max(d.max_position, std::hypot(p.at(r, p.column("x_N")) - k.at(r, k.column("x_N")),
                                            p.at(r, p.column("y_N")) - k.at(r, k.column("y_N"))));
    for (int i = 1; i <= kin.trailer_count(); ++i) {
      const std::string c = "beta_" + std::to_string(i);
      d.max_joint = std::max(d.max_joint, std::abs(p.at(r, p.column(c)) - k.at(r, k.column(c))));
    }
  }
  if (physics_out) *physics_out = b;
  if (kinematic_out) *kinematic_out = a;
  return d;
}

// At low speed (|v_0| <= 0.18 m/s on E2A, 0.29 m/s on E4) with high friction (mu = 1, rubber on
// a floor) the wheels hardly slide: the lateral force a turn needs, m v omega ~ 2.4 kg x 0.3 m/s
// x 3 rad/s ~ 2 N, is under mu m g ~ 23 N. What remains is the drives' lag: a wheel reaches its
// commanded speed with the time constant tau = J / k of its velocity loop, J ~ m r^2 / 2 ~ 1e-3
// kg m^2 of the vehicle it carries and k = 0.05 N m s/rad, tau ~ 20 ms, so the physics plant
// trails the command by about v tau ~ 6 mm, and the contact's compliance lets it creep a little
// more in the turns. The feedback loop corrects both: measured on this code, the last trailer
// stayed within 10 mm (E2A) and 7 mm (E4) of its kinematic twin at every instant, the joints
// within 0.1 and 0.16 rad (the folding turns of E2A and E4 amplify the lag of the tractor
// through the chain); both runs end converged as the kinematic ones do. The bounds below leave
// twice that room.
TEST(PhysicsAgreement, E2aAtLowSpeedAndHighFrictionFollowsTheKinematicPlant) {
  REQUIRE_MUJOCO();
  RunResult phys, kin;
  const Difference d = compare_plants("e2a.yaml", &phys, &kin);
  EXPECT_LT(d.max_position, 0.02);
  EXPECT_LT(d.max_joint, 0.2);
  EXPECT_TRUE(phys.summary.converged);
  EXPECT_TRUE(kin.summary.converged);
  EXPECT_NEAR(phys.summary.final_error_norm, kin.summary.final_error_norm, 0.005);
}

TEST(PhysicsAgreement, E4AtLowSpeedAndHighFrictionFollowsTheKinematicPlant) {
  REQUIRE_MUJOCO();
  RunResult phys, kin;
  const Difference d = compare_plants("e4.yaml", &phys, &kin);
  EXPECT_LT(d.max_position, 0.015);
  EXPECT_LT(d.max_joint, 0.32);
  ASSERT_TRUE(phys.summary.rms_position_error);
  // Tracking after settling within a few millimetres, as on the kinematic plant (0.14 mm).
  EXPECT_LT(*phys.summary.rms_position_error, 0.005);
}

// The Euler integrator with the drive law split (its gain as the wheels' implicit damping)
// integrates the same model: on E2A the two stay within a millimetre of each other, far inside
// the drives' lag that separates either from the kinematic plant, and the torque limit holds.
TEST(PhysicsAgreement, EulerAndImplicitIntegrateTheSameVehicle) {
  REQUIRE_MUJOCO();
  const RunResult a = run_scenario(with_plant("e2a.yaml", "  model: mujoco\n"));
  const RunResult b =
      run_scenario(with_plant("e2a.yaml", "  model: mujoco\n  integrator: euler\n"));
  const TrajectoryTable &p = a.trajectory, &e = b.trajectory;
  ASSERT_EQ(p.rows(), e.rows());
  double max_position = 0, max_torque = 0;
  for (std::size_t r = 0; r < p.rows(); ++r) {
    max_position =
        std::max(max_position, std::hypot(p.at(r, p.column("x_N")) - e.at(r, e.column("x_N")),
                                          p.at(r, p.column("y_N")) - e.at(r, e.column("y_N"))));
    max_torque = std::max(
        {max_torque, std::abs(e.at(r, e.column("tau_R"))), std::abs(e.at(r, e.column("tau_L")))});
  }
  EXPECT_LT(max_position, 0.003);
  EXPECT_LE(max_torque, 0.2);
  EXPECT_TRUE(b.summary.converged);
}

// ---- determinism, columns, outputs --------------------------------------------------------

TEST(PhysicsRun, TheSameScenarioAndSeedGiveTheSameBytes) {
  REQUIRE_MUJOCO();
  Scenario sc = load_scenario("e4-physics");
  sc.simulation.duration = 5;
  sc.testbed.seed = 7;
  sc.testbed.vision.enabled = true;
  sc.testbed.vision.position_noise = 0.002;
  const std::string a = trajectory_csv(run_scenario(sc).trajectory);
  const std::string b = trajectory_csv(run_scenario(sc).trajectory);
  EXPECT_EQ(a, b);
  sc.testbed.seed = 8;
  EXPECT_NE(trajectory_csv(run_scenario(sc).trajectory), a);
}

TEST(PhysicsRun, ColumnsAreDescribedOnceAndTheRunDirectoryHoldsTheModel) {
  REQUIRE_MUJOCO();
  Scenario sc = load_scenario("e4-physics");
  sc.simulation.duration = 1;
  const std::vector<ColumnInfo> info = trajectory_column_info(sc);
  const RunResult r = run_scenario(sc);
  EXPECT_EQ(r.trajectory.columns, trajectory_columns(sc));
  for (const char* c : {"omega_R_plant", "tau_L", "slip_R", "skid_0", "skid_3"})
    EXPECT_GE(r.trajectory.column(c), 0) << c;
  // The plant's columns after every other numeric column, before status.
  EXPECT_EQ(r.trajectory.columns.back(), "skid_3");
  EXPECT_EQ(info.back().name, "status");
  const fs::path dir = fs::path(::testing::TempDir()) / "ntrailer_physics_run";
  fs::remove_all(dir);
  write_run(dir.string(), sc, r, false);
  std::ifstream in(dir / "model.xml");
  std::stringstream xml;
  xml << in.rdbuf();
  EXPECT_EQ(xml.str(), plant_model_xml(sc.vehicle(), sc.plant));
  std::ifstream js(dir / "summary.json");
  std::stringstream summary;
  summary << js.rdbuf();
  EXPECT_NE(summary.str().find("\"plant\": {"), std::string::npos);
  EXPECT_NE(summary.str().find("\"model\": \"mujoco\""), std::string::npos);
  // A kinematic run over it with --force takes the model away.
  const Scenario kin = load_scenario("e4");
  Scenario short_kin = kin;
  short_kin.simulation.duration = 1;
  write_run(dir.string(), short_kin, run_scenario(short_kin), true);
  EXPECT_FALSE(fs::exists(dir / "model.xml"));
  fs::remove_all(dir);
}

// ---- composition ---------------------------------------------------------------------------

// A path with a cusp, on the testbed (camera, encoders, the estimator), inside the joint guard,
// on the physics plant: the loop is the same one, each ingredient in its place.
TEST(PhysicsComposition, APathOnTheTestbedInsideTheGuardRunsOnThePhysicsPlant) {
  REQUIRE_MUJOCO();
  std::string text = file_text("bay-parking.yaml");
  for (int i = 0; i < 3; ++i)
    text = replaced(text, "{length: 0.229, hitch_offset: 0.048}\n",
                    "{length: 0.229, hitch_offset: 0.048, joint_limit: 1.2}\n");
  text = replaced(text, "  settle_timeout: 20\n", "  settle_timeout: 20\n");
  text = replaced(text, "  delta: 0.02\n",
                  "  delta: 0.02\n  joint_guard: {guard: true, recovery: false}\n");
  text +=
      "seed: 3\n"
      "sensors:\n  vision: {position_noise: 0.001, orientation_noise: 0.005}\n"
      "  joint_encoders: {bits: 12}\n"
      "estimation: {vision_weight: 0.2}\n"
      "plant: {model: mujoco, friction: 0.8}\n";
  const Scenario sc = parse_scenario(text, "composed");
  ASSERT_TRUE(sc.path);
  ASSERT_TRUE(sc.has_joint_guard());
  ASSERT_TRUE(sc.testbed.any_enabled());
  const RunResult r = run_scenario(sc);
  const TrajectoryTable& t = r.trajectory;
  for (const char* c : {"x_N_hat", "beta_m_1", "segment", "k_g", "slip_L", "skid_2"})
    EXPECT_GE(t.column(c), 0) << c;
  EXPECT_EQ(t.columns, trajectory_columns(sc));
  ASSERT_TRUE(r.summary.path);
  EXPECT_TRUE(r.summary.path->goal_reached);
  EXPECT_EQ(r.summary.path->cusps_passed, 1);
  // The guard holds the limits on the physics plant too, to the drives' lag.
  EXPECT_LT(r.summary.max_joint_limit_ratio, 1.02);
}

}  // namespace
