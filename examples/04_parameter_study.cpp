// 04_parameter_study: how the directing gain eta (Eq. 32) trades parking time against joint
// angles in the paper's E2A. Writes the table as CSV and a small SVG plot of it.
// Usage: example_04_parameter_study [STEM] (default 04_parameter_study: STEM.csv, STEM.svg).
// Exits 1 if a gain that parks in E2A (eta <= 0.8) fails to.
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace {

struct Row {
  double eta;
  bool converged;
  double time, max_beta;
};

// A line chart of convergence time over eta, in plain SVG (no plotting library needed).
void write_svg(const std::string& path, const std::vector<Row>& rows, double duration) {
  constexpr double kW = 480, kH = 320, kM = 50;
  auto px = [&](double eta) { return kM + (kW - 2 * kM) * eta; };
  auto py = [&](double t) { return kH - kM - (kH - 2 * kM) * t / duration; };
  std::ofstream svg(path);
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kW << "' height='" << kH << "'>\n"
      << "<rect width='100%' height='100%' fill='white'/>\n"
      << "<line x1='" << kM << "' y1='" << kH - kM << "' x2='" << kW - kM << "' y2='" << kH - kM
      << "' stroke='black'/><line x1='" << kM << "' y1='" << kM << "' x2='" << kM << "' y2='"
      << kH - kM << "' stroke='black'/>\n"
      << "<text x='" << kW / 2 << "' y='" << kH - 12 << "' text-anchor='middle'>eta [1/s]</text>\n"
      << "<text x='14' y='" << kH / 2 << "' transform='rotate(-90 14 " << kH / 2
      << ")' text-anchor='middle'>convergence time [s]</text>\n<polyline fill='none' "
      << "stroke='steelblue' stroke-width='2' points='";
  for (const Row& r : rows)
    if (r.converged) svg << px(r.eta) << "," << py(r.time) << " ";
  svg << "'/>\n";
  for (const Row& r : rows)
    svg << "<circle cx='" << px(r.eta) << "' cy='" << py(r.converged ? r.time : duration)
        << "' r='4' fill='" << (r.converged ? "steelblue" : "crimson") << "'/>\n";
  svg << "</svg>\n";
}

}  // namespace

int main(int argc, char** argv) {
  const std::string stem = argc > 1 ? argv[1] : "04_parameter_study";
  ntrailer::Scenario scenario = ntrailer::load_scenario("e2a");
  std::vector<Row> rows;
  std::printf("  eta  parked at [s]  max |beta| [rad]\n");
  for (double eta : {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9}) {
    scenario.controller.vfo.eta = eta;  // checked again when the controller is built
    const ntrailer::RunSummary s = ntrailer::run_scenario(scenario).summary;
    const double max_beta = *std::max_element(s.max_abs_beta.begin(), s.max_abs_beta.end());
    rows.push_back({eta, s.converged, s.convergence_time.value_or(0), max_beta});
    if (s.converged)
      std::printf("  %.1f  %13.2f  %16.3f\n", eta, *s.convergence_time, max_beta);
    else
      std::printf("  %.1f  %13s  %16.3f\n", eta, "no", max_beta);
  }
  std::ofstream csv(stem + ".csv");
  csv << "eta,converged,convergence_time,max_abs_beta\n";
  for (const Row& r : rows)
    csv << r.eta << "," << r.converged << "," << r.time << "," << r.max_beta << "\n";
  write_svg(stem + ".svg", rows, scenario.simulation.duration);
  std::printf("wrote %s.csv, %s.svg\n", stem.c_str(), stem.c_str());
  constexpr double kParkingEta = 0.8;
  for (const Row& r : rows)
    if (r.eta <= kParkingEta && !r.converged) return 1;
  return 0;
}
