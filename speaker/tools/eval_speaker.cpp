// eval-speaker: BLEU-1..4 (closest and shortest reference length), CIDEr-D and length of
// generated instructions against the references of an R2R-format file, matched by path_id.
#include <map>

#include "navforge/common/tool.h"
#include "navforge/formats/error.h"
#include "navforge/formats/r2r.h"
#include "navforge/formats/tokenizer.h"
#include "navforge/speaker/metrics.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Score generated instructions against references (R2R format, matched by path_id).", "eval-speaker"};
  std::string pred, ref, baseline;
  bool all = false;
  auto* pred_opt = app.add_option("--predictions", pred, "R2R file with generated instructions");
  app.add_option("--baseline-most-common", baseline,
                 "instead of predictions, score the most common instruction of this (training) file, said for every path")
      ->excludes(pred_opt);
  app.add_option("--references", ref, "R2R file with the reference instructions (e.g. R2R_val_seen.json)")->required();
  app.add_flag("--all", all, "score every generated instruction of a path, not only the first");
  return tool_main(app, argc, argv, [&] {
    std::map<int64_t, std::vector<Tokens>> refs;
    for (auto& p : read_r2r(ref)) {
      auto& v = refs[p.path_id];
      for (auto& s : p.instructions) v.push_back(r2r_split_sentence(s));
    }
    std::vector<Tokens> hyps;
    std::vector<std::vector<Tokens>> hrefs;
    if (pred.empty() && baseline.empty()) throw InputError("", "--predictions", "give --predictions or --baseline-most-common");
    if (!baseline.empty()) {
      // The baseline: one instruction for every path, the training file's most frequent (by its
      // tokens; ties go to the first seen).
      std::map<Tokens, std::pair<int, size_t>> count;
      size_t order = 0;
      for (auto& p : read_r2r(baseline))
        for (auto& s : p.instructions) {
          auto& c = count.emplace(r2r_split_sentence(s), std::make_pair(0, order++)).first->second;
          ++c.first;
        }
      if (count.empty()) throw InputError(baseline, "", "holds no instructions");
      auto best = count.begin();
      for (auto it = count.begin(); it != count.end(); ++it)
        if (it->second.first > best->second.first ||
            (it->second.first == best->second.first && it->second.second < best->second.second))
          best = it;
      std::string text;
      for (auto& w : best->first) text += (text.empty() ? "" : " ") + w;
      std::printf("baseline: \"%s\" (%d times in %s)\n", text.c_str(), best->second.first, baseline.c_str());
      for (auto& [id, rs] : refs) {
        if (rs.empty()) continue;
        hyps.push_back(best->first);
        hrefs.push_back(rs);
      }
    }
    size_t i = 0;
    for (auto& p : pred.empty() ? std::vector<R2RPath>{} : read_r2r(pred)) {
      const std::string record = "record " + std::to_string(i++) + " (path_id " + std::to_string(p.path_id) + ")";
      auto it = refs.find(p.path_id);
      if (it == refs.end() || it->second.empty()) throw InputError(pred, record, "path_id has no references in " + ref);
      if (p.instructions.empty()) throw InputError(pred, record, "has no generated instruction");
      for (size_t k = 0; k < (all ? p.instructions.size() : 1); ++k) {
        hyps.push_back(r2r_split_sentence(p.instructions[k]));
        hrefs.push_back(it->second);
      }
    }
    if (hyps.empty()) throw InputError(pred, "", "holds no paths");
    for (BleuLength rule : {BleuLength::kClosest, BleuLength::kShortest}) {
      BleuScore s = corpus_bleu(hyps, hrefs, rule);
      std::printf("BLEU (%s reference length): BLEU-1 %.4f  BLEU-2 %.4f  BLEU-3 %.4f  BLEU-4 %.4f  (BP %.4f, %lld/%lld words)\n",
                  rule == BleuLength::kClosest ? "closest" : "shortest", s.bleu[0], s.bleu[1], s.bleu[2], s.bleu[3],
                  s.brevity_penalty, s.hypothesis_length, s.reference_length);
    }
    double len = 0;
    for (auto& h : hyps) len += double(h.size());
    std::printf("CIDEr-D %.4f   average length %.2f words   %zu instructions\n", corpus_cider_d(hyps, hrefs),
                len / double(hyps.size()), hyps.size());
  });
}
