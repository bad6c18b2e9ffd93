// examples/common/study_main.hpp -- the command-line frame every study binary
// shares: CLI11 parsing and the documented exit statuses (0 success, 2 bad
// input, 1 any other failure). Only the binaries' main() files include it;
// parse_study_options is compiled once in study_main.cpp (adastab_studies).
#pragma once

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "adastab/core/error.hpp"
#include "study_output.hpp"

namespace adastab_examples {

/// Parses the options. Returns -1 when the study should run, otherwise the
/// exit status: 0 after --help, 2 after a parse error (with a hint on stderr).
int parse_study_options(CLI::App& app, int argc, char** argv, const char* name);

/// Runs body() (which returns the exit status) and maps what escapes it:
/// UsageError and adastab::InvalidArgument (bad settings, bad data) -> 2,
/// any other exception -> 1, each with a message naming the binary.
template <typename Body>
int run_study(const char* name, Body&& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 2;
  } catch (const adastab::InvalidArgument& e) {
    std::cerr << name << ": invalid input: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace adastab_examples
