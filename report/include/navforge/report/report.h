#pragma once
// `navforge report DIR`: a self-contained HTML page (PNG plots embedded as data URIs, and also
// written beside it) describing a corpus folder: the paths' edges and distance beside R2R
// train's, instruction lengths and vocabulary, the teacher actions of the triplets, stage
// timings, and every dataset's provenance (docs/pipelines.md).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace navforge {

struct ReportOptions {
  std::string dir;        // the corpus folder (a `make demo` output, a pipeline OUT)
  std::string output;     // report folder: index.html and plots/*.png
  std::string reference;  // R2R file shown beside the paths (R2R train), "" for none
};

struct ReportSummary {
  size_t path_files = 0, paths = 0, instruction_files = 0, instructions = 0, datasets = 0, plots = 0;
};

// InputError when dir holds nothing to report.
ReportSummary write_report(const ReportOptions& o);

// A bar chart: one group of bars per label, one bar per series (values as given), with axes,
// ticks, a legend and a title. White background, BGR.
cv::Mat bar_chart(const std::string& title, const std::vector<std::string>& labels,
                  const std::vector<std::vector<double>>& series, const std::vector<std::string>& series_names,
                  const std::string& y_label, int width = 720, int height = 360);

}  // namespace navforge
