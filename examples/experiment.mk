# PREVALENT's experiment in its own regime, in miniature (docs/follower.md, "PREVALENT's experiment"):
#   make -f examples/experiment.mk -j2 EXP=experiment          # -> EXP/finetune/experiment{,_seen}.md
#   make -f examples/experiment.mk -j2 EXP=... corpus          # up to the pre-trained encoders
# The regime, scaled down from R2R + PREVALENT:
#   - a backbone trained on BACKBONE_HOUSES other houses (the stand-in for ImageNet: none of them is
#     in the experiment), at 4 views a viewpoint, 4 epochs of a cosine schedule with mirrored views
#     (room type 0.330 on 4 new houses; 0.356 at 6 epochs, docs/featurize.md);
#   - TRAIN_HOUSES train houses (R2R: 61 scenes) and UNSEEN_HOUSES held-out ones (R2R val unseen: 11);
#   - "human" data is scarce: template instructions (3 a path) on HUMAN_PATHS paths of the train
#     houses (R2R: 14,039 on 4,675 paths); val seen: 3 instructions on each of VAL_SEEN_PATHS other
#     paths of the train houses; val unseen: UNSEEN_PATHS paths of the held-out houses;
#   - synthesized data is plentiful: the speaker, trained on the human set alone, writes for every
#     R2R-like path of the train houses (sample-paths --all, val seen's pairs left out) its argmax
#     instruction (the follower's augmentation, mixed as AUG_MIXING says) and PER_PATH sampled ones; with the
#     human set these are the pre-training triplets (PREVALENT: 178K paths, 1,020K instructions);
#   - the encoder pre-trained PRETRAIN_STEPS steps with both losses and with MLM alone, its
#     checkpoint chosen on val seen's triplets;
#   - the follower fine-tuned in each configuration of examples/finetune.mk, 3 seeds, ITERATIONS
#     iterations, its checkpoint chosen on val seen, then val seen and val unseen navigated and
#     scored; the learning-curve rows train from scratch and PREVALENT fine-tuned on 10% and 30% of
#     the human set, for CURVE_ITERATIONS.
# 113 minutes measured from a clean folder on 2 cores (docs/follower.md, "The sixth run"). Nothing is
# chosen on the held-out houses. Resumable: every stage's target is written last, and the trainings
# (pretrain, train-follower) resume a killed run from its last checkpoint.
SRC := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))..)
BIN ?= $(SRC)/build/bin
EXP ?= experiment
PY ?= /usr/bin/python3
# Threads of the stages that run alone (world, backbone, features); the follower and pre-training
# runs take one each and run side by side under make -j.
BIG_THREADS ?= $(shell nproc)
BACKBONE_HOUSES ?= 204
BACKBONE_HOUSE_ARGS ?= --prefix cc --seed 11 --floors 1-2 --rooms 3-4
BACKBONE_ARGS ?= --views 4 --epochs 4 --batch 32 --lr 1e-3 --lr-schedule cosine --hflip --seed 1
TRAIN_HOUSES ?= 40
UNSEEN_HOUSES ?= 8
HOUSE_ARGS ?= --prefix house --seed 21 --floors 1-2 --rooms 3-4
HUMAN_PATHS ?= 1500
VAL_SEEN_PATHS ?= 250
UNSEEN_PATHS ?= 500
# The speaker's settings and store, chosen on val seen (docs/follower.md, "The sixth run"): without
# dropout (at 0.3 and 600 iterations it wrote one instruction for every path), lr 1e-3 for 4,000
# iterations (val seen BLEU-4 0.268 against 0.259 at 3e-3 for 2,000), on the backbone's predicted
# labels with each viewpoint's pooled room type (SPEAKER_STORE, below). One thread: train-speaker's
# small products run faster on one than on two.
SPEAKER_ARGS ?= --min-count 1 --iterations 4000 --batch 32 --hidden 128 --word-embedding 64 --dropout 0 --feature-dropout 0 \
  --lr 1e-3 --val-every 500 --val-paths 100 --log-every 250 --seed 1
PER_PATH ?= 3
PRETRAIN_ARGS ?= --config tiny --action-head candidates --steps 6000 --batch 32 --lr 1e-3 --eval-every 500 --log-every 250 \
  --seed 1
BERT_VOCAB = $(SRC)/examples/data/bert-base-uncased-vocab.txt
VIEW_ARGS = --width 128 --height 96 --input-size 64x48

BB = $(EXP)/backbone_world
WORLD_DIR = $(EXP)/world
GRAPHS = $(WORLD_DIR)/graphs
STORE = $(EXP)/features
CORPUS_READY = $(EXP)/corpus.done

.PHONY: experiment corpus
.SECONDARY:
# The tables, then the report page (finetune.mk's report: navforge report EXP).
experiment: report
corpus: $(CORPUS_READY)

# Two worlds (pipeline/mk/world.mk), skyboxes of face 128: the backbone's houses and the experiment's.
include $(SRC)/pipeline/mk/world.mk
$(eval $(call world_rules,$(BB),$(BACKBONE_HOUSES),$(BACKBONE_HOUSE_ARGS),1,128,$(BIG_THREADS),$(BIN)))
$(eval $(call world_rules,$(WORLD_DIR),$(shell echo $$(( $(TRAIN_HOUSES) + $(UNSEEN_HOUSES) ))),$(HOUSE_ARGS),1,128,$(BIG_THREADS),$(BIN)))

# The backbone: all but the last 4 backbone houses train it, those 4 score it.
$(EXP)/backbone.safetensors: $(BB)/images/.complete
	head -n -4 $(BB)/graphs/scans.txt > $(BB)/train_scans.txt
	tail -n 4 $(BB)/graphs/scans.txt > $(BB)/val_scans.txt
	$(BIN)/train-backbone --connectivity $(BB)/graphs --images $(BB)/images --houses $(BB)/houses \
	  --scans-file $(BB)/train_scans.txt --val-scans-file $(BB)/val_scans.txt $(VIEW_ARGS) $(BACKBONE_ARGS) \
	  --threads $(BIG_THREADS) -o $@ 2> $(EXP)/backbone.txt || (cat $(EXP)/backbone.txt; exit 1)

$(STORE)/manifest.json: $(EXP)/backbone.safetensors $(WORLD_DIR)/images/.complete
	$(BIN)/featurize --connectivity $(GRAPHS) --images $(WORLD_DIR)/images --model $< --preset torchvision $(VIEW_ARGS) \
	  --per-shard 128 --threads $(BIG_THREADS) -o $(STORE)

# What the backbone recognised in each view instead of the 512 numbers it recognised it from: its
# own heads' predictions of the view's labels (room type, wall pattern, objects: label-features
# --predict-with), 78 a view; the `predicted` row below reads these. The speaker's store adds each
# viewpoint's room type, the predictions' mean over its 36 views (--pool-room-types, 92 a view):
# instructions name the room a path starts and stops in, which the whole panorama tells better
# than one view (0.445 against 0.313 right on held-out houses).
PREDICTED_STORE = $(EXP)/predicted_features
SPEAKER_STORE ?= $(EXP)/speaker_features
predict_labels = $(BIN)/label-features --like $(STORE) --predict-with $(EXP)/backbone.safetensors
$(PREDICTED_STORE)/manifest.json: $(STORE)/manifest.json $(EXP)/backbone.safetensors
	rm -rf $(@D)
	$(predict_labels) -o $(@D)
$(EXP)/speaker_features/manifest.json: $(STORE)/manifest.json $(EXP)/backbone.safetensors
	rm -rf $(@D)
	$(predict_labels) --pool-room-types -o $(@D)

$(EXP)/train_scans.txt: $(GRAPHS)/scans.txt
	head -n $(TRAIN_HOUSES) $< > $@
$(EXP)/unseen_scans.txt: $(GRAPHS)/scans.txt
	tail -n $(UNSEEN_HOUSES) $< > $@

# Paths: the human set's, val seen's (other pairs of the train houses), val unseen's, and every
# R2R-like pair of the train houses but val seen's (the speaker's).
sample = $(BIN)/sample-paths --connectivity $(GRAPHS) --threads 1
$(EXP)/paths/human.json: $(EXP)/train_scans.txt
	@mkdir -p $(@D)
	$(sample) --scans-file $< -n $(HUMAN_PATHS) --seed 2 -o $@
$(EXP)/paths/val_seen.json: $(EXP)/train_scans.txt $(EXP)/paths/human.json
	$(sample) --scans-file $< -n $(VAL_SEEN_PATHS) --seed 3 --exclude-pairs $(EXP)/paths/human.json --exclude-reversed \
	  --path-id-base 2000000 -o $@
$(EXP)/paths/unseen.json: $(EXP)/unseen_scans.txt
	@mkdir -p $(@D)
	$(sample) --scans-file $< -n $(UNSEEN_PATHS) --seed 4 --path-id-base 3000000 -o $@
$(EXP)/paths/all.json: $(EXP)/train_scans.txt $(EXP)/paths/val_seen.json
	$(sample) --scans-file $< --all --exclude-pairs $(EXP)/paths/val_seen.json --exclude-reversed --seed 5 \
	  --path-id-base 4000000 -o $@

# Template ("human") instructions, 3 a path; the learning curve's 10% and 30% (the first paths:
# the sample is in random order).
templates = $(BIN)/make-house-instructions --houses $(WORLD_DIR)/houses --connectivity $(GRAPHS)
$(EXP)/instructions/%.json: $(EXP)/paths/%.json $(WORLD_DIR)/houses/scans.txt
	@mkdir -p $(@D)
	$(templates) --paths $< -k 3 --seed $(if $(filter human,$*),1,$(if $(filter val_seen,$*),2,3)) -o $@
# The generator's templates on the speaker's paths, one a path as the speaker's argmax (the aug_oracle bound).
$(EXP)/instructions/all.json: $(EXP)/paths/all.json $(WORLD_DIR)/houses/scans.txt
	$(templates) --paths $< -k 1 --seed 6 -o $@
$(EXP)/instructions/human_%pc.json: $(EXP)/instructions/human.json
	$(PY) -c "import json, sys; d = json.load(open(sys.argv[1])); json.dump(d[:len(d) * int(sys.argv[2]) // 100], open(sys.argv[3] + '.tmp', 'w'), indent=1)" \
	  $< $* $@ && mv $@.tmp $@

$(EXP)/speaker/best.safetensors: $(EXP)/instructions/human.json $(EXP)/instructions/val_seen.json $(SPEAKER_STORE)/manifest.json
	rm -rf $(@D)
	$(BIN)/train-speaker --connectivity $(GRAPHS) --features $(SPEAKER_STORE) --train $< --val $(EXP)/instructions/val_seen.json \
	  $(SPEAKER_ARGS) --threads 1 -o $(@D) 2> $(EXP)/speaker.txt || (cat $(EXP)/speaker.txt; exit 1)

synth = $(BIN)/synth-instructions --speaker $(EXP)/speaker/best.safetensors --connectivity $(GRAPHS) --features $(SPEAKER_STORE) \
  --paths $(EXP)/paths/all.json --threads $(BIG_THREADS)
$(EXP)/synth/argmax.json: $(EXP)/speaker/best.safetensors $(EXP)/paths/all.json
	@mkdir -p $(@D)
	$(synth) --mode argmax -o $@
$(EXP)/synth/sample.json: $(EXP)/speaker/best.safetensors $(EXP)/paths/all.json
	@mkdir -p $(@D)
	$(synth) --mode sample -k $(PER_PATH) --seed 1 -o $@

# The speaker's argmax instructions against the generator's templates of the same paths (BLEU,
# CIDEr-D), and how often they name the rooms the paths start and end in (eval-house-instructions).
$(EXP)/speaker_eval.txt: $(EXP)/synth/argmax.json $(EXP)/instructions/all.json
	$(BIN)/eval-speaker --predictions $< --references $(EXP)/instructions/all.json > $@.tmp
	$(BIN)/eval-house-instructions --instructions $< --houses $(WORLD_DIR)/houses --connectivity $(GRAPHS) >> $@.tmp
	mv $@.tmp $@

# Triplets and pre-training shards: the train houses' (human + synthesized, repeats dropped), val seen's.
$(EXP)/triplets/manifest.json: $(EXP)/instructions/human.json $(EXP)/synth/argmax.json $(EXP)/synth/sample.json
	@if [ -f $@ ]; then rm -rf $(@D); fi
	$(BIN)/make-triplets --instructions $^ --unique --connectivity $(GRAPHS) --features $(STORE) \
	  --threads $(BIG_THREADS) -o $(@D)
$(EXP)/triplets_seen/manifest.json: $(EXP)/instructions/val_seen.json $(STORE)/manifest.json
	@if [ -f $@ ]; then rm -rf $(@D); fi
	$(BIN)/make-triplets --instructions $< --connectivity $(GRAPHS) --features $(STORE) --threads $(BIG_THREADS) -o $(@D)
define shards_rule
$(EXP)/pretrain$(1)/manifest.json: $(EXP)/triplets$(1)/manifest.json
	@if [ -f $$@ ]; then rm -rf $$(@D); fi
	$(BIN)/pretrain-shards --triplets $$(<D) --bert-vocab $(BERT_VOCAB) --per-shard 4096 --seed 1 --threads $(BIG_THREADS) -o $$(@D)
endef
$(eval $(call shards_rule,))
$(eval $(call shards_rule,_seen))

# The encoder, both losses and MLM alone, validated (and its checkpoint chosen) on val seen.
# Trained in <run>.partial and renamed when finished; a killed run resumes from its last checkpoint.
$(EXP)/prevalent_%/best.safetensors: $(EXP)/pretrain/manifest.json $(EXP)/pretrain_seen/manifest.json
	@rm -rf $(@D) && mkdir -p $(@D).partial
	$(BIN)/pretrain $(PRETRAIN_ARGS) --loss $* --data $(EXP)/pretrain --val-data $(EXP)/pretrain_seen --features $(STORE) \
	  $(if $(wildcard $(@D).partial/last.safetensors),--resume $(@D).partial/last.safetensors) \
	  --threads 1 -o $(@D).partial > $(EXP)/prevalent_$*.txt 2>&1 || (cat $(EXP)/prevalent_$*.txt; exit 1)
	@mv $(@D).partial $(@D)

$(CORPUS_READY): $(EXP)/prevalent_both/best.safetensors $(EXP)/prevalent_mlm/best.safetensors $(EXP)/speaker_eval.txt \
                 $(EXP)/instructions/unseen.json $(EXP)/instructions/human_10pc.json $(EXP)/instructions/human_30pc.json
	touch $@

# The downstream runs: examples/finetune.mk on this corpus, with val seen, into EXP/finetune.
OUT = $(EXP)/finetune
DEMO = $(EXP)
DEMO_READY = $(CORPUS_READY)
WORLD = $(GRAPHS)
FEATURES = $(STORE)
TRAIN = $(EXP)/instructions/human.json
AUG = $(EXP)/synth/argmax.json
VAL = $(EXP)/instructions/val_seen.json
UNSEEN = $(EXP)/instructions/unseen.json
# 2,000 iterations, chosen on val seen (docs/follower.md, "The sixth run"): the seeing followers'
# val-seen SR still rises after 1,000 (from scratch 0.448 to 0.487, 3 seeds), and the speaker's
# augmentation helps only once the follower has seen it for longer. The learning curve's 10% and
# 30% rows train for CURVE_ITERATIONS: they have seen their data 71 and 24 times by 1,000 (batch
# 32), and their checkpoints are chosen on val seen as every row's are.
ITERATIONS ?= 2000
CURVE_ITERATIONS ?= 1000
VAL_EVERY ?= 200
# The follower's learning rate, chosen on val seen (seed 1, 1,000 iterations; docs/follower.md):
# 1e-3 against 3e-4 and train-follower's 1e-4 for from scratch, blind and on the labels.
LR ?= 1e-3
# The follower's dropout and feature dropout, chosen on val seen (seed 1; docs/follower.md, "The fifth
# run"): at EnvDrop's 0.5 and 0.3 it underfits (val seen SR 0.303 at 1,000 iterations), at 0 it does not (0.444).
DROPOUT ?= 0
FEATURE_DROPOUT ?= 0
# How the speaker's augmentation joins the templates, chosen on val seen (seed 1; docs/follower.md):
# EnvDrop's alternating batches, against one pool and Speaker-Follower's aug-then-templates.
AUG_MIXING ?= alternate
EXTRA_TRAINED = scratch_10pc scratch_30pc finetune_10pc finetune_30pc aug_pool aug_alternate aug_first aug_oracle labels \
  predicted finetune_noaug
# The three mixings side by side (the aug row is the one AUG_MIXING names). One pool: 4 of 5
# episodes are the speaker's.
ARGS_aug_pool = --aug $(AUG) --aug-mixing pool
LABEL_aug_pool = from scratch, templates + speaker aug, one pool
# EnvDrop's mixing: a human batch, then an augmented one.
ARGS_aug_alternate = --aug $(AUG) --aug-mixing alternate
LABEL_aug_alternate = from scratch, templates + speaker aug, alternating batches (EnvDrop's)
# Speaker-Follower's schedule: the augmentation alone for half the run, then the templates alone.
ARGS_aug_first = --aug $(AUG) --aug-mixing first
LABEL_aug_first = from scratch, speaker aug then templates (Speaker-Follower's)
# PREVALENT fine-tuned on the templates alone: pre-training without the augmentation beside it.
ARGS_finetune_noaug = --language prevalent --prevalent $(PREVALENT_BOTH) --bert-vocab $(BERT_VOCAB)
LABEL_finetune_noaug = PREVALENT fine-tuned, templates only
# A bound, not a speaker: the augmentation a perfect speaker would write, the generator's own
# templates for the speaker's paths (one a path), mixed as the aug row is.
ARGS_aug_oracle = --aug $(EXP)/instructions/all.json $(AUG_MIXING_ARG)
DEPS_aug_oracle = $(EXP)/instructions/all.json
LABEL_aug_oracle = from scratch, templates + the generator's templates on the speaker's paths (a bound)
# A bound, not a follower that sees: from scratch on the generator's own labels of each view (room
# type, wall pattern, objects: label-features), what a perfect backbone of those labels would give.
LABEL_STORE = $(EXP)/label_features
$(LABEL_STORE)/manifest.json: $(STORE)/manifest.json
	rm -rf $(@D)
	$(BIN)/label-features --connectivity $(GRAPHS) --houses $(WORLD_DIR)/houses --like $(STORE) --threads $(BIG_THREADS) -o $(@D)
FEATURES_labels = $(LABEL_STORE)
DEPS_labels = $(LABEL_STORE)/manifest.json
LABEL_labels = from scratch on the generator's view labels (a bound)
# From scratch on the backbone's predicted view labels (PREDICTED_STORE, above).
FEATURES_predicted = $(PREDICTED_STORE)
DEPS_predicted = $(PREDICTED_STORE)/manifest.json
LABEL_predicted = from scratch on the backbone's predicted view labels
$(foreach p,10 30,$(eval TRAIN_scratch_$(p)pc = $(EXP)/instructions/human_$(p)pc.json) \
  $(eval TRAIN_finetune_$(p)pc = $(EXP)/instructions/human_$(p)pc.json) \
  $(eval ITERATIONS_scratch_$(p)pc = $(CURVE_ITERATIONS)) $(eval ITERATIONS_finetune_$(p)pc = $(CURVE_ITERATIONS)) \
  $(eval ARGS_finetune_$(p)pc = $$(ARGS_finetune)) \
  $(eval LABEL_scratch_$(p)pc = follower from scratch, $(p)% of the templates, $(CURVE_ITERATIONS) iterations) \
  $(eval LABEL_finetune_$(p)pc = PREVALENT fine-tuned, + aug$$(AUG_NOTE), $(p)% of the templates, $(CURVE_ITERATIONS) iterations))
# The table's rows. Left out, to keep the run in its 2 hours (docs/follower.md measures them; name
# them in CONFIGS to run them): EnvDrop's feedback, `sample`; the three mixings, aug_pool,
# aug_alternate and aug_first; the followers on view labels, `predicted` and the `labels` bound;
# and, since the clean run's followers ran about a quarter slower than the sixth run's (which
# estimated 107 minutes; docs/follower.md), the perfect speaker's bound `aug_oracle` and
# pre-training without the augmentation, `finetune_noaug`: six trainings, 10 to 14 minutes.
CONFIGS ?= random shortest scratch_10pc scratch_30pc scratch finetune_10pc finetune_30pc finetune aug features \
  finetune_mlm blind
include $(SRC)/examples/finetune.mk
