#include "navforge/speaker/corpus.h"

#include <algorithm>

#include "navforge/formats/error.h"
#include "navforge/sampler/geometry.h"

namespace navforge {

SpeakerCorpus load_speaker_corpus(const SpeakerWorld& world, const std::string& file, const R2RVocab& vocab,
                          bool need_instructions, size_t max_length) {
  SpeakerCorpus c;
  c.file = file;
  c.records = read_r2r(file);
  if (c.records.empty()) throw InputError(file, "", "holds no paths");
  for (size_t i = 0; i < c.records.size(); ++i) {
    const R2RPath& p = c.records[i];
    const std::string record = "record " + std::to_string(i) + " (path_id " + std::to_string(p.path_id) + ")";
    c.paths.push_back(world.prepare(p, file, record));
    if (need_instructions && p.instructions.empty()) throw InputError(file, record, "has no instructions");
    std::vector<std::vector<int32_t>> enc;
    std::vector<Tokens> refs;
    for (auto& text : p.instructions) {
      std::vector<int32_t> ids = vocab.encode(text, max_length);
      while (!ids.empty() && ids.back() == R2RVocab::kPad) ids.pop_back();
      enc.push_back(std::move(ids));
      refs.push_back(r2r_split_sentence(text));
    }
    c.encoded.push_back(std::move(enc));
    c.references.push_back(std::move(refs));
  }
  return c;
}

SpeakerBatch make_speaker_batch(const SpeakerWorld& world, const std::vector<const SpeakerPath*>& paths, torch::Device device,
                                bool with_views) {
  const int64_t b = int64_t(paths.size()), f = world.feature_dim();
  int64_t t = 0;
  for (auto* p : paths) t = std::max<int64_t>(t, int64_t(p->steps.size()));
  auto views = with_views ? torch::zeros({b, t, kNumViews, f}) : torch::Tensor();
  auto actions = torch::zeros({b, t, f});
  auto lengths = torch::empty({b}, torch::kLong);
  for (int64_t i = 0; i < b; ++i) {
    world.fill(*paths[size_t(i)], with_views ? views[i].data_ptr<float>() : nullptr, actions[i].data_ptr<float>());
    lengths[i] = int64_t(paths[size_t(i)]->steps.size());
  }
  return {actions.to(device), with_views ? views.to(device) : views, lengths};
}

}  // namespace navforge
