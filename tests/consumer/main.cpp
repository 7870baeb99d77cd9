#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/version.hpp>

#include <cstdio>

int main() {
  const ntrailer::RunResult r = ntrailer::run_scenario(ntrailer::load_scenario("e2a"));
  std::printf("ntrailer %s: e2a converged=%d\n", ntrailer::kVersion, int(r.summary.converged));
  return r.summary.converged ? 0 : 1;
}
