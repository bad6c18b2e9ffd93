// adastab-examples -- runs every study binary of examples/ with its defaults
// (or --quick), each writing into <out>/<study>/ and <out>/<study>.json.
// The study binaries are looked up next to this executable, so the runner
// works from the build tree and from an install alike.
//
//   adastab-examples                      # all studies, default settings
//   adastab-examples --only beam_moving_load,damaged_oscillators --quick
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "common/study_output.hpp"

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kStudies = {"drill_string", "building20", "beam_moving_load", "damaged_oscillators"};

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

fs::path self_dir(const char* argv0) {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) return p.parent_path();
  return fs::absolute(argv0).parent_path();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Runs the thesis' studies (Chapter 5) one after the other; see each binary's --help."};
  std::string only = "all", out = "out";
  bool quick = false, keep_going = false;
  app.add_option("--only", only, "comma list of studies to run, or 'all' (" +
                                     std::string("drill_string, building20, beam_moving_load, damaged_oscillators)"))
      ->capture_default_str();
  app.add_option("--out", out, "output folder; study s writes <out>/s/ and <out>/s.json")->capture_default_str();
  app.add_flag("--quick", quick, "pass --quick to every study (short runs, as in ctest)");
  app.add_flag("--keep-going", keep_going, "run the remaining studies after one fails");
  CLI11_PARSE(app, argc, argv);

  try {
    const auto studies = adastab_examples::select_names(only, kStudies, "study");
    adastab_examples::prepare_output_dir(out);
    const fs::path dir = self_dir(argv[0]);
    int failures = 0;
    for (const auto& s : studies) {
      const fs::path exe = dir / s;
      if (!fs::exists(exe)) {
        std::cerr << "adastab-examples: " << s << " is not built (no " << exe << "); skipped\n";
        continue;
      }
      const std::string cmd = shell_quote(exe.string()) + " --out " + shell_quote((fs::path(out) / s).string()) +
                              " --json " + shell_quote((fs::path(out) / (s + ".json")).string()) +
                              (quick ? " --quick" : "");
      std::cout << "\n===== " << s << " =====\n" << std::flush;
      const auto t0 = std::chrono::steady_clock::now();
      const int rc = std::system(cmd.c_str());
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::cout << "===== " << s << ": " << (rc == 0 ? "ok" : "FAILED") << " in " << adastab_examples::fmt(secs, 3)
                << " s =====\n";
      if (rc != 0) {
        ++failures;
        if (!keep_going) return 1;
      }
    }
    return failures == 0 ? 0 : 1;
  } catch (const adastab_examples::UsageError& e) {
    std::cerr << "adastab-examples: " << e.what() << "\n";
    return 2;
  }
}
