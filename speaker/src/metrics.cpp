#include "navforge/speaker/metrics.h"

#include <cmath>
#include <map>
#include <stdexcept>
#include <unordered_map>

namespace navforge {

namespace {
// n-grams of one length as "w1 w2 ..." keys (a space never occurs inside an R2R token).
using Counts = std::unordered_map<std::string, int>;

Counts ngrams(const Tokens& t, int n) {
  Counts c;
  for (size_t i = 0; i + size_t(n) <= t.size(); ++i) {
    std::string key = t[i];
    for (int k = 1; k < n; ++k) key += ' ' + t[i + size_t(k)];
    ++c[key];
  }
  return c;
}
}  // namespace

BleuScore corpus_bleu(const std::vector<Tokens>& hyps, const std::vector<std::vector<Tokens>>& refs, BleuLength rule) {
  if (hyps.size() != refs.size()) throw std::invalid_argument("corpus_bleu: one reference set per hypothesis");
  long long matched[4] = {0, 0, 0, 0}, total[4] = {0, 0, 0, 0};
  BleuScore s;
  for (size_t i = 0; i < hyps.size(); ++i) {
    const Tokens& h = hyps[i];
    if (refs[i].empty()) throw std::invalid_argument("corpus_bleu: a hypothesis without references");
    s.hypothesis_length += (long long)h.size();
    long long best = -1;
    for (const Tokens& r : refs[i]) {
      const long long len = (long long)r.size();
      if (best < 0) { best = len; continue; }
      if (rule == BleuLength::kShortest) {
        best = std::min(best, len);
      } else {
        const long long d = std::llabs(len - (long long)h.size()), bd = std::llabs(best - (long long)h.size());
        if (d < bd || (d == bd && len < best)) best = len;
      }
    }
    s.reference_length += best;
    for (int n = 1; n <= 4; ++n) {
      const Counts hc = ngrams(h, n);
      Counts maxref;
      for (const Tokens& r : refs[i])
        for (auto& [g, c] : ngrams(r, n)) maxref[g] = std::max(maxref[g], c);
      for (auto& [g, c] : hc) {
        auto it = maxref.find(g);
        matched[n - 1] += std::min(c, it == maxref.end() ? 0 : it->second);
        total[n - 1] += c;
      }
    }
  }
  const double c = double(s.hypothesis_length), r = double(s.reference_length);
  s.brevity_penalty = c == 0 ? 0 : (c > r ? 1.0 : std::exp(1 - r / c));
  double log_sum = 0;
  bool zero = false;
  for (int n = 0; n < 4; ++n) {
    s.precision[n] = total[n] ? double(matched[n]) / double(total[n]) : 0;
    if (s.precision[n] == 0) zero = true;
    if (!zero) log_sum += std::log(s.precision[n]);
    s.bleu[n] = zero ? 0 : s.brevity_penalty * std::exp(log_sum / (n + 1));
  }
  return s;
}

double corpus_cider_d(const std::vector<Tokens>& hyps, const std::vector<std::vector<Tokens>>& refs) {
  if (hyps.size() != refs.size()) throw std::invalid_argument("corpus_cider_d: one reference set per hypothesis");
  if (hyps.empty()) return 0;
  // Document frequency: in how many items' reference sets an n-gram occurs.
  std::unordered_map<std::string, int> df;
  for (auto& rs : refs) {
    std::unordered_map<std::string, bool> seen;
    for (auto& r : rs)
      for (int n = 1; n <= 4; ++n)
        for (auto& kv : ngrams(r, n)) seen[kv.first] = true;
    for (auto& kv : seen) ++df[kv.first];
  }
  const double log_items = std::log(double(hyps.size()));
  struct Vec {
    std::unordered_map<std::string, double> w[4];
    double norm[4] = {0, 0, 0, 0};
    int length = 0;  // coco-caption's: the number of bigrams
  };
  auto vectorise = [&](const Tokens& t) {
    Vec v;
    for (int n = 1; n <= 4; ++n)
      for (auto& [g, tf] : ngrams(t, n)) {
        auto it = df.find(g);
        const double idf = log_items - std::log(std::max(1.0, it == df.end() ? 0.0 : double(it->second)));
        const double x = double(tf) * idf;
        v.w[n - 1][g] = x;
        v.norm[n - 1] += x * x;
        if (n == 2) v.length += tf;
      }
    for (double& x : v.norm) x = std::sqrt(x);
    return v;
  };
  const double sigma = 6.0;
  double total = 0;
  for (size_t i = 0; i < hyps.size(); ++i) {
    const Vec h = vectorise(hyps[i]);
    double score = 0;
    for (auto& r : refs[i]) {
      const Vec rv = vectorise(r);
      const double delta = double(h.length - rv.length);
      double sum_n = 0;
      for (int n = 0; n < 4; ++n) {
        double val = 0;
        for (auto& [g, x] : h.w[n]) {
          auto it = rv.w[n].find(g);
          if (it != rv.w[n].end()) val += std::min(x, it->second) * it->second;
        }
        if (h.norm[n] != 0 && rv.norm[n] != 0) val /= h.norm[n] * rv.norm[n];
        sum_n += val * std::exp(-(delta * delta) / (2 * sigma * sigma));
      }
      score += sum_n / 4;
    }
    total += score / double(refs[i].size()) * 10.0;
  }
  return total / double(hyps.size());
}


SpeakerScores score_instructions(const std::vector<Tokens>& hyps, const std::vector<std::vector<Tokens>>& refs) {
  SpeakerScores s;
  s.count = hyps.size();
  s.closest = corpus_bleu(hyps, refs, BleuLength::kClosest);
  s.shortest = corpus_bleu(hyps, refs, BleuLength::kShortest);
  s.cider_d = corpus_cider_d(hyps, refs);
  double len = 0;
  for (auto& h : hyps) len += double(h.size());
  s.average_length = hyps.empty() ? 0 : len / double(hyps.size());
  return s;
}

}  // namespace navforge
