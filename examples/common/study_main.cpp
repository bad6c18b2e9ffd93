// examples/common/study_main.cpp -- the CLI11 parse with the documented exit
// statuses (study_main.hpp).
#include "study_main.hpp"

#include <CLI/CLI.hpp>
#include <iostream>

namespace adastab_examples {

int parse_study_options(CLI::App& app, int argc, char** argv, const char* name) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << name << ": " << e.what() << "\n(run with --help for the options)\n";
    return 2;
  }
  return -1;
}

}  // namespace adastab_examples
