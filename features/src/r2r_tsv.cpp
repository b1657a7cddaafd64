#include "navforge/features/r2r_tsv.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/base64.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"

namespace navforge {
namespace {
std::vector<std::string_view> split_tabs(std::string_view line) {
  std::vector<std::string_view> out;
  for (size_t start = 0;;) {
    size_t tab = line.find('\t', start);
    out.push_back(line.substr(start, tab == std::string_view::npos ? std::string_view::npos : tab - start));
    if (tab == std::string_view::npos) return out;
    start = tab + 1;
  }
}

bool parse_number(std::string_view s, double* out) {
  std::string t(s);
  char* end = nullptr;
  *out = std::strtod(t.c_str(), &end);
  return !t.empty() && end && *end == 0 && std::isfinite(*out);
}
}  // namespace

void import_r2r_tsv(const std::string& tsv, const std::string& store_dir, DType dtype, const std::string& model,
                    int views, int64_t records_per_shard) {
  std::FILE* f = std::fopen(tsv.c_str(), "rb");
  if (!f) throw InputError(tsv, "", std::string("cannot open: ") + std::strerror(errno));
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> closer(f, std::fclose);
  std::unique_ptr<FeatureStoreWriter> writer;
  FeatureStoreInfo info;
  info.views = views;
  info.dtype = dtype;
  info.model = model;
  struct LineBuffer {
    char* p = nullptr;
    size_t cap = 0;
    ~LineBuffer() { std::free(p); }
  } buf;
  ssize_t len;
  int64_t line_no = 0;
  std::vector<unsigned char> blob;
  std::vector<float> values;
  while ((len = ::getline(&buf.p, &buf.cap, f)) > 0) {
    ++line_no;
    std::string_view line(buf.p, size_t(len));
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
    if (line.empty()) continue;
    const std::string where = "line " + std::to_string(line_no);
    auto bad = [&](const std::string& what) { throw InputError(tsv, where, what); };
    auto fields = split_tabs(line);
    if (fields.size() != 6) bad("expected 6 tab-separated fields (scanId, viewpointId, image_w, image_h, vfov, features), found " + std::to_string(fields.size()));
    double w = 0, h = 0, vfov = 0;  // (bad() throws; clang cannot see that and warns)
    if (!parse_number(fields[2], &w) || !parse_number(fields[3], &h) || !parse_number(fields[4], &vfov))
      bad("image_w, image_h and vfov must be numbers");
    // Checked before any conversion (found by fuzz_tsv: an image_w of 6e40 was narrowed to int, UB).
    if (!(w >= 1 && w <= 65536 && w == std::floor(w)) || !(h >= 1 && h <= 65536 && h == std::floor(h)))
      bad("image_w and image_h must be whole numbers in 1..65536");
    if (!(vfov >= 1e-3 && vfov <= 179.9)) bad("vfov must be a field of view in degrees, in (0, 180)");
    if (!base64_decode(fields[5], &blob)) bad("features are not valid base64");
    if (blob.empty() || blob.size() % (4 * size_t(views))) bad("features hold " + std::to_string(blob.size()) + " bytes, not float32 [" + std::to_string(views) + ", D]");
    const int dim = int(blob.size() / 4 / size_t(views));
    if (!writer) {
      info.dim = dim;
      info.image_w = int(w);
      info.image_h = int(h);
      info.vfov = vfov;
      writer = std::make_unique<FeatureStoreWriter>(store_dir, info, records_per_shard);
    } else if (dim != info.dim || int(w) != info.image_w || int(h) != info.image_h || vfov != info.vfov) {
      bad("dim, image size or vfov differ from the first row's");
    }
    values.resize(blob.size() / 4);
    std::memcpy(values.data(), blob.data(), blob.size());  // little-endian float32, as numpy writes it
    try {
      writer->add(std::string(fields[0]), std::string(fields[1]), values.data());
    } catch (const InputError& e) {
      bad(e.record() + ": " + e.message());  // the writer's file is its temporary folder: name the TSV's line
    }
  }
  if (std::ferror(f)) throw InputError(tsv, "", "read failed");
  if (!writer) throw InputError(tsv, "", "no feature rows");
  Provenance p;
  p.tool = "feature-store import-tsv";
  p.arguments["dtype"] = dtype_name(dtype);
  p.arguments["views"] = views;
  p.arguments["model"] = model;
  p.inputs.push_back(describe_input(tsv));
  writer->finish(std::move(p));
}

void export_r2r_tsv(const FeatureStore& store, const std::string& tsv) {
  AtomicFile out(tsv);
  const auto& info = store.info();
  std::vector<float> values(size_t(info.views) * size_t(info.dim));
  std::string line, vfov;
  if (info.vfov == std::floor(info.vfov)) vfov = std::to_string(int64_t(info.vfov));
  else append_json_double(vfov, info.vfov);
  for (const std::string& key : store.keys()) {
    store.get(key, values.data());
    std::string scan, vp;
    split_feature_key(key, &scan, &vp);  // a store's keys always split
    line.clear();
    line += scan;
    line += '\t';
    line += vp;
    line += '\t' + std::to_string(info.image_w) + '\t' + std::to_string(info.image_h) + '\t' + vfov + '\t';
    line += base64_encode(values.data(), values.size() * sizeof(float));
    line += "\r\n";
    out.write(line);
  }
  out.commit();
}

}  // namespace navforge
