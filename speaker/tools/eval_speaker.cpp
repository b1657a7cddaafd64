// eval-speaker: BLEU-1..4 (closest and shortest reference length), CIDEr-D and length of
// generated instructions against the references of an R2R-format file, matched by path_id; on
// synthetic houses (--houses), how often they name the rooms their paths start and end in.
#include <map>

#include "navforge/common/tool.h"
#include "navforge/formats/error.h"
#include "navforge/formats/r2r.h"
#include "navforge/formats/tokenizer.h"
#include "navforge/speaker/metrics.h"
#include "navforge/world/instructions.h"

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
  std::string houses, connectivity;
  auto* houses_opt = app.add_option("--houses", houses,
                                    "make-houses' output folder: also score the rooms the instructions name against "
                                    "the rooms each path starts and ends in");
  app.add_option("--connectivity", connectivity, "with --houses: the houses' connectivity folder")->needs(houses_opt);
  houses_opt->needs("--connectivity");
  return tool_main(app, argc, argv, [&] {
    std::map<int64_t, std::vector<Tokens>> refs;
    const std::vector<R2RPath> ref_paths = read_r2r(ref);
    std::map<int64_t, const R2RPath*> path_of;
    for (auto& p : ref_paths) {
      path_of.emplace(p.path_id, &p);
      auto& v = refs[p.path_id];
      for (auto& s : p.instructions) v.push_back(r2r_split_sentence(s));
    }
    std::vector<Tokens> hyps;
    std::vector<std::pair<const R2RPath*, std::string>> spoken;  // for --houses: each hypothesis's path and text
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
        spoken.emplace_back(path_of.at(id), text);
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
        spoken.emplace_back(path_of.at(p.path_id), p.instructions[k]);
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
    if (!houses.empty()) {
      // The references' paths (the same path_id's), so a baseline is scored on them too.
      const RoomNaming r = score_room_naming(houses, connectivity, spoken);
      const auto rate = [&](size_t n) { return r.naming ? double(n) / double(r.naming) : 0.0; };
      std::printf("rooms: the start room named first %.4f, the goal room named last %.4f (%zu of %zu instructions name a "
                  "room; always the most common type: start %.4f, goal %.4f)\n",
                  rate(r.start_named), rate(r.goal_named), r.naming, r.instructions, rate(r.start_majority),
                  rate(r.goal_majority));
    }
  });
}
