// A worst-case search and a geometry check from C++ (the library behind `shoal worst-case` and
// `shoal geometry`): on S1's leader, Ipopt looks for the estimate error of d, |d~| <= 0.02 m/s
// over a 30 s window, that maximises |e'|; on S3's formation, the minimum inter-vehicle
// separation is checked in continuous time (CGAL).
#include <cstdio>
#include <memory>

#include "checks/geometry/analysis.h"
#include "checks/worst_case/search.h"
#include "checks/worst_case/vehicle_problem.h"
#include "core/sim/scenario.h"
#include "core/sim/simulation.h"

int main() {
  using namespace shoal;
  // 1. Worst case.
  const Scenario s1 = MakeBuiltinScenario("S1");
  checks::WorstCaseConfig config;
  config.start = 60.0;
  config.horizon = 30.0;
  config.intervals = 10;
  config.bound = 0.02;
  const std::unique_ptr<checks::WindowProblem> problem = checks::MakeWindowProblem(s1, config);
  checks::SearchOptions search;
  search.starts = 2;
  search.budget_s = 2.0;
  search.max_iterations = 30;
  const checks::SearchResult worst = checks::SearchWithIpopt(*problem, search);
  std::printf(
      "worst case (S1 leader, |d~| <= 0.02 m/s over 60-90 s): peak |e'| %.4f m, %d evaluations\n",
      worst.objective, worst.evaluations);

  // 2. Geometry.
  const Scenario s3 = MakeBuiltinScenario("S3");
  const SimulationResult run = Simulate(s3);
  geometry::GeometryOptions options;
  options.min_separation = 1.0;
  const geometry::GeometryReport report = geometry::AnalyseGeometry(s3, run, options);
  if (report.separation.minimum >= 0) {
    const geometry::ClosestApproach& c =
        report.separation.pairs[static_cast<std::size_t>(report.separation.minimum)];
    std::printf("geometry (S3): closest pair %s-%s at %.3f m, t = %.1f s; safety radius 1 m %s\n",
                report.names[static_cast<std::size_t>(c.i)].c_str(),
                report.names[static_cast<std::size_t>(c.j)].c_str(), c.distance, c.t,
                report.separation_violated() ? "VIOLATED" : "held");
  }
  return worst.objective > 0.0 && !report.separation_violated() ? 0 : 1;
}
