// What a planned scenario writes: plan.csv (the planned motion, every sample) beside a run's
// files, and `ntrailer plan`'s directory (plan.csv, summary.json, scenario.yaml) without a run.
#pragma once

#include <ntrailer/io/scenario.hpp>
#include <ntrailer/plan/planner.hpp>

#include <string>

namespace ntrailer {

/// plan.csv: one row per planned sample, columns s (the driving segment's travel [m]),
/// direction (+1 forward, -1 backward), segment (0-based, +1 at each cusp), beta_1..beta_N,
/// theta_N, x_N, y_N, then the posture theta_i, x_i, y_i of every other body, i = 0 (tractor)
/// .. N-1 (the footprints' frames).
std::string plan_csv(const Vehicle<double>& model, const PlanResult& plan);

/// The planner's figures as one JSON object: planning_time [s of CPU], expansions, cusps,
/// length [m], samples, waypoints, shot.
std::string plan_figures_json(const PlanResult& plan);

/// Writes plan.csv beside a run's files in `dir` (which write_run made) when the scenario has a
/// planned path; nothing otherwise.
void write_plan_csv(const std::string& dir, const Scenario& scenario);

/// `ntrailer plan`: plan.csv, scenario.yaml and summary.json (the scenario's name, the plan's
/// figures, the path's segments) into `dir`, created if missing. Refuses (ErrorKind::refused)
/// to replace an earlier plan's files unless `overwrite`, and a scenario without
/// reference.plan (invalid_input).
void write_plan(const std::string& dir, const Scenario& scenario, bool overwrite);

}  // namespace ntrailer
