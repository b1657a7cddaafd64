// encode: a pre-trained PREVALENT checkpoint + R2R-format files -> each instruction's contextual
// word features (the language stream's outputs, what the paper's feature-based fine-tuners read),
// as one safetensors file a Python fine-tuner opens with numpy (docs/formats.md).
#include <cstdio>
#include <thread>

#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/pretrain/training.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Encode instructions with a pre-trained PREVALENT checkpoint.", "encode"};
  std::string checkpoint, vocab, out;
  std::vector<std::string> files;
  EncodeOptions o;
  o.threads = int(std::max(1u, std::thread::hardware_concurrency()));
  bool f32 = false, no_split = false;
  app.add_option("--checkpoint", checkpoint, "a pretrain checkpoint (best/last.safetensors)")->required();
  app.add_option("--instructions", files, "R2R-format files")->required()->expected(1, -1);
  app.add_option("--bert-vocab", vocab, "bert-base-uncased vocab.txt")->required();
  app.add_option("-o,--output", out, "output safetensors")->required();
  app.add_option("--max-length", o.max_length, "tokens per instruction")->capture_default_str();
  app.add_flag("--no-split-sentences", no_split, "[CLS] text [SEP] instead of one [SEP] per sentence");
  app.add_flag("--f32", f32, "float32 features (default float16)");
  app.add_option("--batch", o.batch, "instructions per forward pass")->capture_default_str();
  add_threads_option(app, &o.threads);
  add_device_option(app, &o.device);
  return tool_main(app, argc, argv, [&] {
    o.f16 = !f32;
    o.split_sentences = !no_split;
    const double t0 = now_seconds();
    const int64_t n = encode_instructions(checkpoint, files, vocab, out, o);
    std::fprintf(stderr, "encode: %lld instructions in %.2f s -> %s\n", (long long)n, now_seconds() - t0, out.c_str());
  });
}
