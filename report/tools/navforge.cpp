// navforge: the umbrella command. Today one subcommand:
//   navforge report DIR [-o REPORT_DIR] [--reference R2R_train.json]
// writes a self-contained HTML report of a corpus folder (navforge/report/report.h).
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "navforge/common/tool.h"
#include "navforge/report/report.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"navforge: corpus tools.", "navforge"};
  app.require_subcommand(1);
  ReportOptions o;
  auto* report = app.add_subcommand("report", "an HTML page (PNG plots) of a corpus folder");
  report->add_option("dir", o.dir, "the corpus folder (make demo's output, a pipeline's OUT)")->required();
  report->add_option("-o,--output", o.output, "report folder (default DIR/report)");
  report->add_option("--reference", o.reference,
                     "R2R file to compare the paths with (default: $NAVFORGE_SHARED/data/r2r/R2R_train.json if present)");
  bool no_reference = false;
  report->add_flag("--no-reference", no_reference, "no reference histograms");
  return tool_main(app, argc, argv, [&] {
    if (o.output.empty()) o.output = o.dir + "/report";
    if (o.reference.empty() && !no_reference) {
      const char* shared = std::getenv("NAVFORGE_SHARED");
      const std::string guess = std::string(shared ? shared : "../shared") + "/data/r2r/R2R_train.json";
      if (std::filesystem::exists(guess)) o.reference = guess;
    }
    const ReportSummary s = write_report(o);
    std::fprintf(stderr,
                 "navforge report: %zu path files (%zu paths), %zu instruction files (%zu instructions), %zu datasets, "
                 "%zu plots -> %s/index.html\n",
                 s.path_files, s.paths, s.instruction_files, s.instructions, s.datasets, s.plots, o.output.c_str());
  });
}
