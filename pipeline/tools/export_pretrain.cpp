// export-pretrain: a triplet set -> the file PREVALENT, HAMT, DUET or ScaleVLN reads (docs/formats.md, "Exports"):
// PREVALENT's pre-training JSON, the *_enc.json fine-tuning file, DUET's or HAMT's pre-training
// jsonl. (scanvp_candview_relangles.json comes from export-candviews.)
#include <cstdio>
#include <thread>

#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/pipeline/exporters.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Export a triplet set as PREVALENT/HAMT/DUET pre-training or fine-tuning files.", "export-pretrain"};
  std::string triplets, vocab, out, format;
  ExportOptions o;
  o.threads = int(std::max(1u, std::thread::hardware_concurrency()));
  app.add_option("--triplets", triplets, "triplet set folder (make-triplets)")->required();
  app.add_option("--bert-vocab", vocab, "bert-base-uncased vocab.txt")->required();
  std::string names;
  for (const ExportFormat& f : export_formats()) names += std::string(names.empty() ? "" : " | ") + f.name;
  app.add_option("--format", format, names)->required();
  app.add_option("-o,--output", out, "output file")->required();
  app.add_option("--split-sentences", o.split_sentences, "1: [CLS] s1 [SEP] s2 [SEP] ..., 0: [CLS] text [SEP] "
                                                         "(default: 1 for prevalent, else 0)");
  app.add_option("--max-length", o.max_length, "cut and pad encodings to this length, 0 none (default: 80 for "
                                               "prevalent, else 0)");
  add_threads_option(app, &o.threads);
  return tool_main(app, argc, argv, [&] {
    const ExportFormat& f = export_format_from_name(format);
    const TripletSet set(triplets);
    const WordPiece wp = WordPiece::read(vocab);
    const double t0 = now_seconds();
    const ExportStats s = export_corpus(set, wp, f, o, out);
    std::fprintf(stderr, "export-pretrain: %lld records (%lld instructions, %lld encodings truncated) as %s in %.2f s -> %s\n",
                 (long long)s.records, (long long)s.instructions, (long long)s.truncated, format.c_str(),
                 now_seconds() - t0, out.c_str());
  });
}
