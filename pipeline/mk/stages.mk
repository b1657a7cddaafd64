# navforge's stages as make rules. Each stage's target is the file that says it finished (a
# dataset's manifest.json, a checkpoint, a JSON file written atomically), and its prerequisites
# are the files it reads, so `make` reruns exactly the stages whose inputs changed, and a stage
# killed half-way leaves no target: the next `make` reruns it, and featurize, make-triplets and
# pretrain-shards keep the shards they had already written (docs/pipelines.md).
#
# Include after setting (examples/synthetic.mk and examples/matterport.mk do):
#   OUT            output folder
#   CONNECTIVITY   folder of <scan>_connectivity.json and scans.txt
#   IMAGES_READY   a file that exists once the skyboxes under IMAGES are complete
#   IMAGES         the skybox folder (<scan>/matterport_skybox_images/)
#   MODEL, PRESET  the CNN (ONNX or Caffe) and its preprocessing preset
#   FEATURIZE_ARGS view size etc.
#   SPEAKER_TRAIN, SPEAKER_VAL   R2R-format instructions the speaker learns from / is validated on
#   SPEAKER_ARGS   train-speaker's sizes and schedule
#   PATH_ARGS      sample-paths' selection (scans, -n or --all, ...)
#   HUMAN          R2R-format human (or template) instructions merged into the triplets
#   BERT_VOCAB     bert-base-uncased vocab.txt
#   PRETRAIN_ARGS  pretrain's configuration and schedule
# and optionally NAVFORGE_BIN, THREADS, SEED, MPIRUN (e.g. "mpirun -np 4": the
# stages that scale out split their work by rank and give the same bytes).
# NAVFORGE_BIN by default: the install tree's bin/ when this file is the installed one
# (<prefix>/share/navforge/mk/stages.mk), else build/bin.
stages_mk_installed_bin := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))../../../bin)
NAVFORGE_BIN ?= $(if $(wildcard $(stages_mk_installed_bin)/sample-paths),$(stages_mk_installed_bin),build/bin)
THREADS ?= $(shell nproc)
SEED ?= 1
MPIRUN ?=

nf = $(NAVFORGE_BIN)

$(OUT)/paths.json: $(CONNECTIVITY)/scans.txt
	@mkdir -p $(@D)
	$(MPIRUN) $(nf)/sample-paths --connectivity $(CONNECTIVITY) $(PATH_ARGS) --seed $(SEED) --threads $(THREADS) -o $@

$(OUT)/features/manifest.json: $(CONNECTIVITY)/scans.txt $(IMAGES_READY) $(MODEL)
	@# A finished store of older inputs goes; a killed run's shards stay and are kept.
	@if [ -f $@ ]; then rm -rf $(@D); fi
	$(MPIRUN) $(nf)/featurize --connectivity $(CONNECTIVITY) --images $(IMAGES) --model $(MODEL) --preset $(PRESET) \
	  $(FEATURIZE_ARGS) --threads $(THREADS) -o $(@D)

$(OUT)/speaker/best.safetensors: $(OUT)/features/manifest.json $(SPEAKER_TRAIN) $(SPEAKER_VAL)
	rm -rf $(@D)
	$(nf)/train-speaker --connectivity $(CONNECTIVITY) --features $(OUT)/features --train $(SPEAKER_TRAIN) \
	  --val $(SPEAKER_VAL) $(SPEAKER_ARGS) --seed $(SEED) --threads $(THREADS) -o $(@D)

$(OUT)/synth.json: $(OUT)/speaker/best.safetensors $(OUT)/paths.json $(OUT)/features/manifest.json
	$(MPIRUN) $(nf)/synth-instructions --speaker $< --connectivity $(CONNECTIVITY) --features $(OUT)/features \
	  --paths $(OUT)/paths.json --threads $(THREADS) -o $@

$(OUT)/triplets/manifest.json: $(HUMAN) $(OUT)/synth.json $(OUT)/features/manifest.json
	rm -rf $(@D)
	$(MPIRUN) $(nf)/make-triplets --instructions $(HUMAN) $(OUT)/synth.json --connectivity $(CONNECTIVITY) \
	  --features $(OUT)/features --threads $(THREADS) -o $(@D)

$(OUT)/pretrain/manifest.json: $(OUT)/triplets/manifest.json $(BERT_VOCAB)
	rm -rf $(@D)
	$(MPIRUN) $(nf)/pretrain-shards --triplets $(OUT)/triplets --bert-vocab $(BERT_VOCAB) --seed $(SEED) \
	  --threads $(THREADS) -o $(@D)

$(OUT)/prevalent/best.safetensors: $(OUT)/pretrain/manifest.json
	$(nf)/pretrain --data $(OUT)/pretrain --features $(OUT)/features $(PRETRAIN_ARGS) --seed $(SEED) \
	  --threads $(THREADS) -o $(@D)

$(OUT)/report/index.html: $(OUT)/pretrain/manifest.json
	$(nf)/navforge report $(OUT) -o $(@D)

.PHONY: corpus pretrained
corpus: $(OUT)/pretrain/manifest.json
pretrained: $(OUT)/prevalent/best.safetensors
