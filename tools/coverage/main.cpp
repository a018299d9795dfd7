// coverage_table: the coverage and accuracy tables of docs/estimation.md ("Coverage on the
// realistic world") from many seeds × catalog objects of the in-process realistic world
// (coverage_runs.hpp).
//
//   build/release/tools/coverage/coverage_table [--catalog FILE] [--seeds N] [--first-seed S]
//                                               [--object NAME]... [--model-world]
//                                               [--outside]
#include <CLI/CLI.hpp>

#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include "palpa/program_main.hpp"
#include "tools/coverage/coverage_runs.hpp"

namespace {

int run_main(int argc, char** argv) {
  CLI::App app{"Coverage of palpa's reported spreads on the realistic simulated world"};
  std::string catalog_path = std::string(PALPA_SOURCE_DIR) + "/config/catalog.yaml";
  palpa::coverage::CoverageOptions options;
  bool model_world = false;
  app.add_option("--catalog", catalog_path, "object catalog (its realism block is used)");
  app.add_option("--seeds", options.seeds, "seeds per object")->check(CLI::Range(1, 100000));
  app.add_option("--first-seed", options.first_seed, "first seed");
  app.add_option("--object", options.objects, "only these objects (repeatable)");
  app.add_flag("--outside", options.list_outside,
               "list every run outside the interval, with its error/std");
  app.add_flag("--model-world", model_world,
               "switch the catalog's realism off: physics.md's model world, for comparison");
  CLI11_PARSE(app, argc, argv);

  auto catalog = palpa::sim::load_catalog(catalog_path);
  if (!catalog) {
    std::cerr << "coverage_table: " << catalog.error().message << std::endl;
    return 1;
  }
  if (model_world) {
    catalog->realism.enabled = false;
  }
  std::cout << "world: " << (catalog->realism.enabled ? "realistic" : "physics.md's model") << " ("
            << catalog_path << ")\n";
  auto report = palpa::coverage::run_coverage(*catalog, options);
  if (!report) {
    std::cerr << "coverage_table: " << report.error().message << std::endl;
    return 1;
  }
  std::cout << palpa::coverage::format_report(*report, options);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return palpa::run_program("coverage_table", [&] { return run_main(argc, argv); });
}
