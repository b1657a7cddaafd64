# PREVALENT's pre-training corpus at its own scale, in one command, on the shared Matterport graphs
# and R2R train (docs/pipelines.md, "PREVALENT's scale"):
#   make -f examples/prevalent.mk SHARED=../shared OUT=prevalent-scale            # -> OUT/summary.md
#   make -f examples/prevalent.mk ... FEATURES=/data/resnet152-store              # a real feature store
# Stages: every R2R-like path of the 61 R2R train scans (sample-paths --all: 178,300; PATHS="-n N"
# for fewer) -> the EnvDrop
# speaker trained on R2R train (orientation features, or FEATURES) -> PER_PATH sampled instructions
# a path, in SYNTH_SHARDS files (a kill loses one shard's work) -> triplets of R2R train's human
# instructions and the synthesized ones -> pre-training shards -> OUT/summary.md: the counts beside
# the paper's and each stage's time (OUT/timings.tsv).
#
# Why PER_PATH = 6 sampled draws: PREVALENT's 1,020K instructions on 178K paths are 5.7 a path;
# 6 draws a path (sampling, as its speaker's augmentation did, not argmax, which would say the
# same words 6 times) give 1.07M; make-triplets --unique drops a draw that repeats an earlier one
# of the same path (rare at temperature 1: 1 in the full run, docs/pipelines.md).
#
# Without FEATURES the speaker sees orientation features only, and the triplets reference a
# stand-in store: float16 [36, 2048] rows of a fixed sparse pattern in [0, 1) for the 10,567
# panoramas (bench-feature-store, which the makefile builds), because make-triplets and the pre-training reader need a store's rows. Such a
# corpus measures the pipeline (its counts and speed), not what pre-training on it would learn:
# for that, give FEATURES a store of real ResNet features (featurize, or `feature-store
# import-tsv` of the R2R release's ResNet-152 TSV).
#
# Resumable: every stage's target is written last (atomically, or as a manifest after its shards),
# so `make` after a kill reruns only the stage that was cut, and make-triplets and pretrain-shards
# keep the shards they had finished; the outputs have the bytes of an uninterrupted run.
SHARED ?= ../shared
OUT ?= prevalent-scale
FEATURES ?=
PATHS ?= --all
PER_PATH ?= 6
SYNTH_SHARDS ?= 16
SPEAKER_ITERATIONS ?= 1000
SEED ?= 1
THREADS ?= $(shell nproc)
SRC := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))..
NAVFORGE_BIN ?= $(SRC)/build/bin
nf = $(NAVFORGE_BIN)

CONNECTIVITY = $(SHARED)/data/matterport/connectivity
R2R = $(SHARED)/data/r2r
BERT_VOCAB = $(SRC)/examples/data/bert-base-uncased-vocab.txt
STORE = $(if $(FEATURES),$(FEATURES),$(OUT)/standin-features)
SPEAKER_FEATURES = $(if $(FEATURES),--features $(FEATURES))
shard_ids := $(shell seq 0 $$(($(SYNTH_SHARDS) - 1)))
synth_files = $(foreach i,$(shard_ids),$(OUT)/synth/synth.$(i).json)

# timed STAGE, COMMAND: runs COMMAND and appends "STAGE<tab>seconds" to OUT/timings.tsv.
timed = @mkdir -p $(OUT); start=$$(date +%s.%N); echo "$(2)"; $(2) && \
  awk -v s="$(1)" -v a="$$start" -v b="$$(date +%s.%N)" 'BEGIN { printf "%s\t%.1f\n", s, b - a }' >> $(OUT)/timings.tsv

.PHONY: corpus
corpus: $(OUT)/summary.md

$(OUT)/train_scans.txt: $(R2R)/R2R_train.json
	@mkdir -p $(@D)
	/usr/bin/python3 -c "import json,sys; print('\n'.join(sorted({p['scan'] for p in json.load(open(sys.argv[1]))})))" $< > $@

$(OUT)/paths.json: $(OUT)/train_scans.txt
	$(call timed,sample-paths,$(nf)/sample-paths --connectivity $(CONNECTIVITY) --scans-file $< $(PATHS) --seed $(SEED) \
	  --threads $(THREADS) -o $@)

# The stand-in store's writer is a benchmark, outside `make build`'s default targets: built here
# when the tools are the source tree's own (NAVFORGE_BIN left as build/bin).
$(SRC)/build/bin/bench-feature-store:
	cmake --build $(SRC)/build --target bench-feature-store

$(OUT)/standin-features/manifest.json: | $(nf)/bench-feature-store
	$(call timed,stand-in store,$(nf)/bench-feature-store --connectivity $(CONNECTIVITY) --keep --dir $(@D))

$(OUT)/speaker/best.safetensors: $(R2R)/R2R_train.json $(R2R)/R2R_val_seen.json
	rm -rf $(@D)
	$(call timed,train-speaker,$(nf)/train-speaker --connectivity $(CONNECTIVITY) $(SPEAKER_FEATURES) \
	  --train $(R2R)/R2R_train.json --val $(R2R)/R2R_val_seen.json --vocab $(R2R)/train_vocab.txt \
	  --iterations $(SPEAKER_ITERATIONS) --val-every 500 --seed $(SEED) --threads $(THREADS) -o $(@D))

$(OUT)/synth/synth.%.json: $(OUT)/speaker/best.safetensors $(OUT)/paths.json
	@mkdir -p $(@D)
	$(call timed,synth-instructions shard $*,$(nf)/synth-instructions --speaker $< $(SPEAKER_FEATURES) \
	  --connectivity $(CONNECTIVITY) --paths $(OUT)/paths.json --mode sample --per-path $(PER_PATH) --seed $(SEED) \
	  --shard $* --num-shards $(SYNTH_SHARDS) --threads $(THREADS) -o $@)

$(OUT)/triplets/manifest.json: $(R2R)/R2R_train.json $(synth_files) $(STORE)/manifest.json
	@# A finished set of older inputs goes; a killed run's shards (triplets.partial) stay.
	@if [ -f $@ ]; then rm -rf $(@D); fi
	$(call timed,make-triplets,$(nf)/make-triplets --instructions $(R2R)/R2R_train.json $(synth_files) --unique \
	  --connectivity $(CONNECTIVITY) --features $(STORE) --threads $(THREADS) -o $(@D))

$(OUT)/pretrain/manifest.json: $(OUT)/triplets/manifest.json $(BERT_VOCAB)
	@if [ -f $@ ]; then rm -rf $(@D); fi
	$(call timed,pretrain-shards,$(nf)/pretrain-shards --triplets $(OUT)/triplets --bert-vocab $(BERT_VOCAB) \
	  --seed $(SEED) --threads $(THREADS) -o $(@D))

$(OUT)/summary.md: $(OUT)/pretrain/manifest.json
	/usr/bin/python3 $(SRC)/examples/prevalent_summary.py $(OUT) > $@.tmp && mv $@.tmp $@
	@cat $@
