#include "navforge/report/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/base64.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/manifest.h"
#include "navforge/formats/r2r.h"
#include "navforge/corpus/triplet_set.h"

namespace navforge {

namespace fs = std::filesystem;

cv::Mat bar_chart(const std::string& title, const std::vector<std::string>& labels,
                  const std::vector<std::vector<double>>& series, const std::vector<std::string>& names,
                  const std::string& y_label, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar colours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214}};
  const int left = 70, right = 20, top = 40, bottom = 60;
  const int pw = width - left - right, ph = height - top - bottom;
  double vmax = 0;
  for (auto& s : series)
    for (double v : s) vmax = std::max(vmax, v);
  if (vmax <= 0) vmax = 1;
  // A round axis maximum: 1, 2 or 5 times a power of ten.
  const double mag = std::pow(10, std::floor(std::log10(vmax)));
  double axis = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= vmax) { axis = m * mag; break; }
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(img, title, {left, 25}, font, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  for (int t = 0; t <= 5; ++t) {
    const int y = top + ph - int(std::lround(ph * t / 5.0));
    cv::line(img, {left, y}, {left + pw, y}, {225, 225, 225}, 1);
    char tick[32];
    std::snprintf(tick, sizeof tick, axis * t / 5 >= 100 ? "%.0f" : "%.3g", axis * t / 5);
    cv::putText(img, tick, {5, y + 4}, font, 0.4, {60, 60, 60}, 1, cv::LINE_AA);
  }
  cv::putText(img, y_label, {5, top - 8}, font, 0.4, {60, 60, 60}, 1, cv::LINE_AA);
  const size_t groups = labels.size(), k = std::max<size_t>(1, series.size());
  const double gw = double(pw) / double(std::max<size_t>(1, groups));
  const size_t label_every = std::max<size_t>(1, groups / 16);
  for (size_t g = 0; g < groups; ++g) {
    for (size_t s = 0; s < series.size(); ++s) {
      const double v = g < series[s].size() ? series[s][g] : 0;
      const int x0 = left + int(gw * double(g) + gw * 0.1 + gw * 0.8 * double(s) / double(k));
      const int x1 = left + int(gw * double(g) + gw * 0.1 + gw * 0.8 * double(s + 1) / double(k)) - 1;
      const int h = int(std::lround(ph * v / axis));
      if (h > 0) cv::rectangle(img, {x0, top + ph - h}, {std::max(x0, x1), top + ph}, colours[s % 4], cv::FILLED);
    }
    if (g % label_every == 0)
      cv::putText(img, labels[g], {left + int(gw * double(g) + gw * 0.15), top + ph + 18}, font, 0.38, {0, 0, 0}, 1,
                  cv::LINE_AA);
  }
  cv::line(img, {left, top + ph}, {left + pw, top + ph}, {0, 0, 0}, 1);
  cv::line(img, {left, top}, {left, top + ph}, {0, 0, 0}, 1);
  for (size_t s = 0; s < names.size(); ++s) {
    const int y = height - 18, x = left + int(s) * 220;
    cv::rectangle(img, {x, y - 10}, {x + 14, y + 2}, colours[s % 4], cv::FILLED);
    cv::putText(img, names[s], {x + 20, y}, font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  }
  return img;
}

namespace {
std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

// The tab-separated fields of one line of a TSV.
std::vector<std::string> tab_fields(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string x; std::getline(ss, x, '\t');) f.push_back(x);
  return f;
}

// A pretrain run's validation curve (its train_log.tsv): the steps with a validation and the
// validation MLM and action accuracies at each.
struct ValidationCurve {
  std::vector<std::string> steps;
  std::vector<double> mlm, action;
};

ValidationCurve read_validation_curve(const fs::path& log) {
  const std::vector<std::string> lines = read_lines(log.string());
  const std::vector<std::string> header = lines.empty() ? std::vector<std::string>{} : tab_fields(lines[0]);
  auto column = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw InputError(log.string(), "line 1", std::string("has no column '") + name + "'");
    return size_t(it - header.begin());
  };
  const size_t step = column("step"), mlm = column("val_mlm_acc"), action = column("val_action_acc");
  ValidationCurve c;
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = tab_fields(lines[i]);
    if (f.size() != header.size()) throw InputError(log.string(), "line " + std::to_string(i + 1), "has the wrong number of fields");
    if (f[mlm].empty()) continue;  // a training line without a validation
    c.steps.push_back(f[step]);
    c.mlm.push_back(std::atof(f[mlm].c_str()));
    c.action.push_back(std::atof(f[action].c_str()));
  }
  return c;
}

std::vector<double> fractions(const std::vector<double>& counts) {
  double total = 0;
  for (double c : counts) total += c;
  std::vector<double> out(counts.size(), 0);
  for (size_t i = 0; i < counts.size(); ++i) out[i] = total > 0 ? counts[i] / total : 0;
  return out;
}

struct PathStats {
  std::vector<double> edges = std::vector<double>(12, 0), metres = std::vector<double>(25, 0);
  size_t n = 0;
  void add(const R2RPath& p) {
    ++n;
    edges[std::min<size_t>(11, p.path.empty() ? 0 : p.path.size() - 1)] += 1;
    metres[std::min<size_t>(24, size_t(std::max(0.0, p.distance)))] += 1;
  }
};

std::vector<std::string> words_of(const std::string& text) {
  std::vector<std::string> out;
  std::string w;
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c))) w += char(std::tolower(static_cast<unsigned char>(c)));
    else if (!w.empty()) out.push_back(w), w.clear();
  }
  if (!w.empty()) out.push_back(w);
  return out;
}
}  // namespace

namespace {

// The corpus folder's top-level R2R files: paths (no instructions) and instructions, with the
// statistics the page plots.
struct R2RFiles {
  PathStats paths;
  std::vector<double> lengths = std::vector<double>(21, 0);  // words, bins of 5 (the last: 100 and more)
  std::map<std::string, size_t> vocab;
  std::vector<std::pair<std::string, std::string>> files;  // name, what
};

R2RFiles read_r2r_files(const std::string& dir, ReportSummary& sum) {
  R2RFiles r;
  std::vector<fs::path> entries;
  for (auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".json") entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  for (auto& f : entries) {
    std::vector<R2RPath> recs;
    try {
      recs = read_r2r(f.string());
    } catch (const InputError&) {
      continue;  // not an R2R file
    }
    size_t with_text = 0;
    for (auto& p : recs) with_text += !p.instructions.empty();
    if (with_text == 0) {
      ++sum.path_files;
      for (auto& p : recs) r.paths.add(p);
      r.files.emplace_back(f.filename().string(), std::to_string(recs.size()) + " paths");
    } else {
      ++sum.instruction_files;
      size_t n = 0;
      for (auto& p : recs)
        for (auto& t : p.instructions) {
          const auto w = words_of(t);
          r.lengths[std::min<size_t>(20, w.size() / 5)] += 1;
          for (auto& x : w) ++r.vocab[x];
          ++n;
        }
      sum.instructions += n;
      r.files.emplace_back(f.filename().string(), std::to_string(n) + " instructions on " + std::to_string(recs.size()) + " paths");
    }
  }
  sum.paths = r.paths.n;
  return r;
}

// Every sub-folder with a manifest.
struct Dataset {
  std::string name;
  Manifest m;
};

std::vector<Dataset> read_datasets(const std::string& dir) {
  std::vector<Dataset> datasets;
  std::vector<fs::path> subdirs;
  for (auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && fs::exists(e.path() / "manifest.json")) subdirs.push_back(e.path());
  std::sort(subdirs.begin(), subdirs.end());
  for (auto& d : subdirs) datasets.push_back({d.filename().string(), read_manifest(d.string())});
  return datasets;
}

// The files at the top of a folder whose names pass `keep`, sorted.
std::vector<fs::path> entries_where(const std::string& dir, const std::function<bool(const fs::directory_entry&)>& keep) {
  std::vector<fs::path> out;
  for (auto& e : fs::directory_iterator(dir))
    if (keep(e)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// The page being written: its body, and the plots that go both into plots/ and onto the page.
class ReportPage {
 public:
  ReportPage(const ReportOptions& o, ReportSummary& sum) : o(o), sum(sum) {}

  // A PNG into plots/<file> and onto the page, embedded (`style`: the img's own, or none).
  void figure(const std::string& file, std::string_view png, const std::string& caption, const std::string& style) {
    write_file_atomic((fs::path(o.output) / "plots" / file).string(), png);
    body += "<figure><img class=\"plot\"" + style + " alt=\"" + html_escape(caption) + "\" src=\"data:image/png;base64," +
            base64_encode(png.data(), png.size()) + "\"><figcaption>" +
            html_escape(caption) + "</figcaption></figure>\n";
    ++sum.plots;
  }
  void plot(const std::string& name, const cv::Mat& img, const std::string& caption) {
    std::vector<uint8_t> png;
    cv::imencode(".png", img, png);
    figure(name + ".png", std::string_view(reinterpret_cast<const char*>(png.data()), png.size()), caption, "");
  }

  void paths_and_instructions(const R2RFiles& r, const PathStats& ref) {
    std::vector<std::string> names = {"this corpus (" + std::to_string(r.paths.n) + " paths)"};
    if (ref.n) names.push_back(fs::path(o.reference).filename().string() + " (" + std::to_string(ref.n) + ")");
    auto with_ref = [&](const std::vector<double>& a, const std::vector<double>& b) {
      std::vector<std::vector<double>> s = {fractions(a)};
      if (ref.n) s.push_back(fractions(b));
      return s;
    };
    const PathStats& paths = r.paths;
    if (paths.n) {
      std::vector<std::string> e, m;
      for (int i = 0; i < 12; ++i) e.push_back(i == 11 ? "11+" : std::to_string(i));
      for (int i = 0; i < 25; ++i) m.push_back(i == 24 ? "24+" : std::to_string(i));
      body += "<h2>Paths</h2>\n";
      plot("path_edges", bar_chart("Edges per path", e, with_ref(paths.edges, ref.edges), names, "fraction"),
           "Edges per path, beside the reference");
      plot("path_distance", bar_chart("Geodesic distance (m, 1 m bins)", m, with_ref(paths.metres, ref.metres), names, "fraction"),
           "Path length in metres, beside the reference");
    }
    if (sum.instructions) {
      std::vector<std::string> l;
      for (int i = 0; i < 21; ++i) l.push_back(i == 20 ? "100+" : std::to_string(i * 5));
      body += "<h2>Instructions</h2>\n<p>" + std::to_string(sum.instructions) + " instructions, vocabulary of " +
              std::to_string(r.vocab.size()) + " words. Most frequent: ";
      std::vector<std::pair<size_t, std::string>> top;
      for (auto& [w, c] : r.vocab) top.emplace_back(c, w);
      std::sort(top.begin(), top.end(), [](auto& a, auto& b) { return a.first != b.first ? a.first > b.first : a.second < b.second; });
      for (size_t i = 0; i < std::min<size_t>(25, top.size()); ++i)
        body += (i ? ", " : "") + html_escape(top[i].second) + " (" + std::to_string(top[i].first) + ")";
      body += ".</p>\n";
      plot("instruction_words", bar_chart("Words per instruction (bins of 5)", l, {r.lengths}, {"instructions"}, "count"),
           "Instruction length in words");
    }
  }

  // Teacher actions of the first triplet set.
  void teacher_actions(const std::vector<Dataset>& datasets) {
    std::vector<double> actions;
    std::string actions_of;
    for (auto& d : datasets)
      if (d.m.schema == kTripletSchema) {
        const TripletSet t((fs::path(o.dir) / d.name).string());
        actions.assign(size_t(t.max_candidates()) + 1, 0);
        for (int64_t i = 0; i < t.size(); ++i) actions[size_t(std::clamp<int>(t.get(i).teacher_action, 0, t.max_candidates()))] += 1;
        actions_of = d.name;
        break;
      }
    if (!actions.empty()) {
      std::vector<std::string> a = {"STOP"};
      for (size_t i = 1; i < actions.size(); ++i) a.push_back(std::to_string(i));
      body += "<h2>Actions</h2>\n";
      plot("teacher_actions", bar_chart("Teacher action (candidate index, by |relative heading|) in " + actions_of, a,
                                        {fractions(actions)}, {"triplets"}, "fraction"),
           "Teacher actions of the triplets");
    }
  }

  // Pre-training curves: every prevalent_*/train_log.tsv of pretrain runs at the top of the folder.
  void pretrain_curves() {
    const std::vector<fs::path> runs = entries_where(o.dir, [](const fs::directory_entry& e) {
      return e.is_directory() && e.path().filename().string().rfind("prevalent_", 0) == 0 &&
             fs::exists(e.path() / "train_log.tsv");
    });
    if (!runs.empty()) body += "<h2>Pre-training</h2>\n";
    for (auto& run : runs) {
      const ValidationCurve c = read_validation_curve(run / "train_log.tsv");
      if (c.steps.empty()) continue;
      const std::string name = run.filename().string();
      plot("pretrain_" + name.substr(10),
           bar_chart("Validation accuracy by step (" + name + ")", c.steps, {c.mlm, c.action}, {"MLM", "action"}, "accuracy"),
           "The encoder's validation MLM and action accuracies (" + name + "/train_log.tsv)");
    }
  }

  // Contact sheets of views (featurize --dump-views writes them: views_<name>.png at the top of the
  // folder), embedded as they are, so the page shows what the backbone was shown.
  void view_sheets() {
    const std::vector<fs::path> sheets = entries_where(o.dir, [](const fs::directory_entry& e) {
      const std::string n = e.path().filename().string();
      return e.is_regular_file() && n.rfind("views_", 0) == 0 && e.path().extension() == ".png";
    });
    if (!sheets.empty()) body += "<h2>Views</h2>\n";
    for (auto& f : sheets) {
      const std::string png = read_file(f.string());
      if (cv::imdecode(std::vector<uint8_t>(png.begin(), png.end()), cv::IMREAD_UNCHANGED).empty())
        throw InputError(f.string(), "", "is not a PNG image");
      std::string name = f.stem().string().substr(6);
      std::replace(name.begin(), name.end(), '_', ' ');
      const std::string caption = "The 36 views of " + name +
          ": 12 columns of headings (0 to 330 degrees) by 3 rows of elevations (+30 degrees on top), each labelled with its view index";
      figure(f.filename().string(), png, caption, " style=\"max-width:100%\"");
    }
  }

  // Stage timings (a log the pipelines write: "stage<TAB>seconds" lines).
  void stage_timings() {
    const fs::path timings = fs::path(o.dir) / "timings.txt";
    if (fs::exists(timings)) {
      std::vector<std::string> stage;
      std::vector<double> secs;
      for (auto& line : read_lines(timings.string())) {
        const size_t tab = line.find('\t');
        if (tab == std::string::npos) continue;
        stage.push_back(line.substr(0, tab));
        secs.push_back(std::atof(line.c_str() + tab + 1));
      }
      if (!stage.empty()) {
        body += "<h2>Stage timings</h2>\n";
        std::vector<std::string> short_names;
        for (size_t i = 0; i < stage.size(); ++i) short_names.push_back(std::to_string(i + 1));
        plot("stage_seconds", bar_chart("Seconds per stage (numbered as in the table)", short_names, {secs}, {"seconds"}, "s"),
             "Stage timings");
        body += "<table><tr><th>#</th><th>stage</th><th>seconds</th></tr>\n";
        for (size_t i = 0; i < stage.size(); ++i) {
          char s[32];
          std::snprintf(s, sizeof s, "%.1f", secs[i]);
          body += "<tr><td>" + std::to_string(i + 1) + "</td><td>" + html_escape(stage[i]) + "</td><td>" + s + "</td></tr>\n";
        }
        body += "</table>\n";
      }
    }
  }

  // Navigation experiments (examples/finetune_table.py's TSV: a '# title' line, a header, rows of
  // configuration, seeds, episodes, then mean and sd of SR, SPL, nDTW).
  void navigation_tables() {
    for (const char* rel : {"navigation/experiment.tsv", "finetune/experiment.tsv", "finetune/experiment_seen.tsv"}) {
      const fs::path table = fs::path(o.dir) / rel;
      if (!fs::exists(table)) continue;
      const std::vector<std::string> lines = read_lines(table.string());
      if (lines.size() < 3 || lines[0].rfind("# ", 0) != 0) throw InputError(table.string(), "", "is not an experiment table");
      std::vector<std::string> labels;
      std::vector<std::vector<double>> means(2);
      std::string rows;
      for (size_t i = 2; i < lines.size(); ++i) {
        const std::vector<std::string> c = tab_fields(lines[i]);
        if (c.size() != 9) throw InputError(table.string(), "line " + std::to_string(i + 1), "needs 9 tab-separated fields");
        labels.push_back(std::to_string(labels.size() + 1));
        means[0].push_back(std::atof(c[3].c_str()));
        means[1].push_back(std::atof(c[5].c_str()));
        rows += "<tr><td>" + labels.back() + "</td><td>" + html_escape(c[0]) + "</td><td>" + c[1] + "</td><td>" + c[2] + "</td>";
        for (int k = 0; k < 3; ++k) rows += "<td>" + c[size_t(3 + 2 * k)] + " ± " + c[size_t(4 + 2 * k)] + "</td>";
        rows += "</tr>\n";
      }
      body += "<h2>" + html_escape(lines[0].substr(2)) + "</h2>\n";
      plot(fs::path(rel).parent_path().string() + "_" + fs::path(rel).stem().string(),
           bar_chart("SR and SPL by configuration (numbered as in the table)", labels, means, {"SR", "SPL"}, "mean"),
           "Navigation: mean SR and SPL over the seeds");
      body += "<table><tr><th>#</th><th>configuration</th><th>seeds</th><th>episodes</th><th>SR</th><th>SPL</th>"
              "<th>nDTW</th></tr>\n" + rows + "</table>\n<p>mean ± standard deviation over the seeds (" +
              html_escape(rel) + ").</p>\n";
    }
  }

  void files_and_provenance(const R2RFiles& r, const std::vector<Dataset>& datasets) {
    body += "<h2>Files</h2>\n<table><tr><th>file</th><th>holds</th></tr>\n";
    for (auto& [f, what] : r.files) body += "<tr><td>" + html_escape(f) + "</td><td>" + html_escape(what) + "</td></tr>\n";
    body += "</table>\n<h2>Datasets and provenance</h2>\n";
    for (auto& d : datasets) {
      int64_t records = 0;
      for (auto& s : d.m.shards) records += s.records;
      body += "<h3>" + html_escape(d.name) + "</h3>\n<p>schema " + html_escape(d.m.schema) + " v" +
              std::to_string(d.m.schema_version) + ", " + std::to_string(d.m.shards.size()) + " shards, " +
              std::to_string(records) + " records; made by " + html_escape(d.m.provenance.tool) + " " +
              html_escape(d.m.provenance.version) + ", seed " + std::to_string(d.m.provenance.seed) + "</p>\n";
      body += "<pre>" + html_escape(d.m.provenance.arguments.dump(1)) + "</pre>\n<table><tr><th>input</th><th>sha256</th></tr>\n";
      for (auto& in : d.m.provenance.inputs)
        body += "<tr><td>" + html_escape(in.path) + "</td><td><code>" + html_escape(in.sha256.substr(0, 16)) + "…</code></td></tr>\n";
      body += "</table>\n";
    }
  }

  void write() const {
    std::string page = R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>navforge report</title>
<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}figure{margin:1em 0}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:2px 8px;font-size:90%;text-align:left}
pre{background:#f6f6f6;padding:.5em;font-size:80%;overflow:auto}</style>
<script>
// For a person and for the headless test: every plot must load and the page must raise no error.
var navforgeErrors = [];
window.addEventListener('error', function (e) { navforgeErrors.push(String(e.message || e.type)); }, true);
window.addEventListener('load', function () {
  var imgs = document.querySelectorAll('img.plot'), loaded = 0;
  for (var i = 0; i < imgs.length; ++i) if (imgs[i].complete && imgs[i].naturalWidth > 0) ++loaded;
  var s = document.getElementById('status');
  s.textContent = 'plots ' + loaded + '/' + imgs.length + ', errors ' + navforgeErrors.length;
  s.setAttribute('data-ok', loaded === imgs.length && navforgeErrors.length === 0 ? 'yes' : 'no');
});
</script></head><body>
<h1>navforge report</h1>
<p>Corpus folder: <code>)" + html_escape(o.dir) + R"(</code></p>
<p id="status" data-ok="pending">loading</p>
)" + body + "</body></html>\n";
    write_file_atomic((fs::path(o.output) / "index.html").string(), page);
  }

 private:
  const ReportOptions& o;
  ReportSummary& sum;
  std::string body;
};

}  // namespace

ReportSummary write_report(const ReportOptions& o) {
  if (!fs::is_directory(o.dir)) throw InputError(o.dir, "", "no such corpus folder");
  ReportSummary sum;
  const R2RFiles r2r = read_r2r_files(o.dir, sum);
  PathStats ref;
  if (!o.reference.empty())
    for (auto& p : read_r2r(o.reference)) ref.add(p);
  const std::vector<Dataset> datasets = read_datasets(o.dir);
  sum.datasets = datasets.size();
  if (sum.path_files + sum.instruction_files + sum.datasets == 0)
    throw InputError(o.dir, "", "holds no R2R files and no datasets (manifest.json) to report on");

  fs::create_directories(fs::path(o.output) / "plots");
  ReportPage page(o, sum);
  page.paths_and_instructions(r2r, ref);
  page.teacher_actions(datasets);
  page.pretrain_curves();
  page.view_sheets();
  page.stage_timings();
  page.navigation_tables();
  page.files_and_provenance(r2r, datasets);
  page.write();
  return sum;
}

}  // namespace navforge
