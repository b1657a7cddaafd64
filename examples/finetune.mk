# PREVALENT's fine-tuning experiment on the synthetic world (docs/follower.md): the EnvDrop follower
# trained on the 12 train houses and scored by eval-nav on the 3 held-out houses, over 3 seeds,
# for each language input and corpus.
#   make -f examples/finetune.mk                    # runs `make demo`'s pipeline first if DEMO lacks it
#   make -f examples/finetune.mk DEMO=demo-out SEEDS="1 2 3" ITERATIONS=300 -j2
#   make -f examples/finetune.mk DEMO=... OUT=... CONFIGS="random scratch" SEEDS=1 DEMO_READY= OUT/experiment.tsv
#                                                   # a part of it (make demo's section 12)
# Writes $(OUT)/experiment.tsv and .md (the table; `navforge report $(DEMO)` shows it, and `all`
# remakes that report) and per run $(OUT)/<config>/seed<S>/{last.safetensors, unseen.json,
# unseen.metrics.json}, with train-follower's log in $(OUT)/<config>/seed<S>.txt.
# Every follower is scored by its last checkpoint: nothing is selected on the held-out houses.
SRC := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))..)
BIN ?= $(SRC)/build/bin
DEMO ?= demo-out
OUT ?= $(DEMO)/finetune
SEEDS ?= 1 2 3
ITERATIONS ?= 300
THREADS ?= 1
PY ?= /usr/bin/python3
BERT_VOCAB = $(SRC)/examples/data/bert-base-uncased-vocab.txt

# The inputs, the demo's unless given (examples/experiment.mk gives its own corpus's).
WORLD ?= $(DEMO)/world/graphs
FEATURES ?= $(DEMO)/features
TRAIN ?= $(DEMO)/instructions_train.json
AUG ?= $(DEMO)/synth_train_argmax.json
UNSEEN ?= $(DEMO)/instructions_unseen.json
PREVALENT_BOTH ?= $(DEMO)/prevalent_both/best.safetensors
PREVALENT_MLM ?= $(DEMO)/prevalent_mlm/best.safetensors
# Val seen (VAL: other instructions in the train houses): when given, every follower is validated on
# it every VAL_EVERY iterations, navigates by its best checkpoint there (train-follower's
# best.safetensors), and is scored on it too (seen.metrics.json, $(OUT)/experiment_seen.tsv). Without
# VAL (the demo has no val-seen split) each navigates by its last checkpoint.
VAL ?=
VAL_EVERY ?= 100
CHECKPOINT = $(if $(VAL),best,last)
SPLITS = unseen $(if $(VAL),seen)
split_file = $(if $(filter seen,$(1)),$(VAL),$(UNSEEN))
# The demo's pipeline has run (an order-only prerequisite: the experiment remakes the report).
DEMO_READY ?= $(DEMO)/report/index.html
# A configuration's store: FEATURES_<config> (a bound's label store, say) or FEATURES.
COMMON = --connectivity $(WORLD) --features $(or $(FEATURES_$(1)),$(FEATURES)) --threads $(THREADS)
# A configuration's training file: TRAIN_<config> (a learning curve's fraction of it) or TRAIN.
train_of = $(or $(TRAIN_$(1)),$(TRAIN))
# The follower's dropout and dropout on the visual features (empty: train-follower's, EnvDrop's 0.5
# and 0.3; examples/experiment.mk sets its own).
DROPOUT ?=
FEATURE_DROPOUT ?=
TRAIN_ARGS = --min-count 1 --batch 32 --hidden 128 --word-embedding 64 --log-every 100 \
  $(if $(DROPOUT),--dropout $(DROPOUT)) $(if $(FEATURE_DROPOUT),--feature-dropout $(FEATURE_DROPOUT))
# Teacher forcing, ITERATIONS iterations and LR (empty: train-follower's 1e-4) unless a configuration
# names its own (FEEDBACK_<config>, ITERATIONS_<config>, LR_<config>). EnvDrop's feedback (imitation + A2C) was
# set on a val-seen split of the train houses (an eighth of their paths held out; docs/follower.md):
# at 150 iterations and lr 1e-4 its val-seen SPL is half its SR (it stops late); at three times
# the iterations and lr 3e-4 its val-seen SR is teacher forcing's or above (2 seeds) and its TL
# 1.15-1.26x the reference paths'.
FEEDBACK_sample = sample
ITERATIONS_sample = $(shell echo $$(( 3 * $(ITERATIONS) )))
LR_sample = 3e-4
iterations_of = $(or $(ITERATIONS_$(1)),$(ITERATIONS))
LR ?=
lr_of = $(or $(LR_$(1)),$(LR))

# The trained configurations: what each adds to the one before, as train-follower arguments.
# AUG_MIXING: how the augmentation joins the human set (train-follower --aug-mixing; empty: pool).
AUG_MIXING ?=
AUG_MIXING_ARG = $(if $(AUG_MIXING),--aug-mixing $(AUG_MIXING))
WITH_AUG = --aug $(AUG) $(AUG_MIXING_ARG)
AUG_NOTE = $(if $(AUG_MIXING), ($(AUG_MIXING) mixing))
ARGS_scratch =
ARGS_sample =
ARGS_aug = $(WITH_AUG)
ARGS_features = $(WITH_AUG) --language features --train-features $(OUT)/words/train.safetensors \
                --aug-features $(OUT)/words/aug.safetensors $(if $(VAL),--val-features $(OUT)/words/seen.safetensors)
ARGS_finetune = $(WITH_AUG) --language prevalent --prevalent $(PREVALENT_BOTH) --bert-vocab $(BERT_VOCAB)
ARGS_finetune_mlm = $(WITH_AUG) --language prevalent --prevalent $(PREVALENT_MLM) --bert-vocab $(BERT_VOCAB)
# "Does vision matter?": the best configuration (on the 3-seed run in docs/follower.md: from
# scratch) with the store's features read as zeros, in training and navigation.
BLIND_OF ?= scratch
ARGS_blind = $(ARGS_$(BLIND_OF)) --blind
# ... trained as that configuration is: its feedback, iterations and learning rate.
FEEDBACK_blind = $(FEEDBACK_$(BLIND_OF))
ITERATIONS_blind = $(ITERATIONS_$(BLIND_OF))
LR_blind = $(LR_$(BLIND_OF))
# run-follower's arguments of a configuration on split $(2) (unseen or seen).
RUN_features = --word-features $(OUT)/words/$(2).safetensors
RUN_blind = $(call RUN_$(BLIND_OF),$(1),$(2)) --blind
# EXTRA_TRAINED: configurations a including makefile defines (ARGS_<c>, and TRAIN_<c>, LABEL_<c>, ...).
TRAINED = scratch sample aug features finetune finetune_mlm blind $(EXTRA_TRAINED)
CONFIGS ?= random shortest $(TRAINED)
LABEL_random = random walk (5 moves)
LABEL_shortest = shortest-path oracle
LABEL_scratch = follower from scratch, templates
LABEL_sample = from scratch, EnvDrop's feedback (imitation + A2C)
LABEL_aug = from scratch, templates + speaker aug$(AUG_NOTE)
LABEL_features = PREVALENT feature-based, + aug$(AUG_NOTE)
LABEL_finetune = PREVALENT fine-tuned, + aug$(AUG_NOTE)
LABEL_finetune_mlm = PREVALENT fine-tuned (MLM-only pre-training), + aug$(AUG_NOTE)
LABEL_blind = $(LABEL_$(BLIND_OF)), all-zero image features

metrics = $(foreach s,$(SEEDS),$(OUT)/$(1)/seed$(s)/$(or $(2),unseen).metrics.json)
comma := ,
space := $(empty) $(empty)

.PHONY: all report
.SECONDARY:
all: report
report: $(OUT)/experiment.tsv
	$(BIN)/navforge report $(DEMO) -o $(DEMO)/report

CHOSEN = $(if $(VAL),best checkpoint on val seen,last checkpoint)
table_title = $(1) ($(words $(SEEDS)) seeds, $(ITERATIONS) iterations, $(CHOSEN))
table_runs = $(foreach c,$(CONFIGS),"$(LABEL_$(c))=$(subst $(space),$(comma),$(strip $(call metrics,$(c),$(1))))")

$(OUT)/experiment.tsv: $(foreach c,$(CONFIGS),$(call metrics,$(c))) $(if $(VAL),$(OUT)/experiment_seen.tsv)
	$(PY) $(SRC)/examples/finetune_table.py -o $@ --title "$(call table_title,Navigation on the held-out houses)" \
	  $(call table_runs,unseen) > $(OUT)/experiment.md
$(OUT)/experiment_seen.tsv: $(foreach c,$(CONFIGS),$(call metrics,$(c),seen))
	$(PY) $(SRC)/examples/finetune_table.py -o $@ --title "$(call table_title,Navigation on val seen: other paths of the train houses)" \
	  $(call table_runs,seen) > $(OUT)/experiment_seen.md

ifeq ($(DEMO_READY),$(DEMO)/report/index.html)
$(DEMO_READY):
	bash $(SRC)/examples/demo.sh $(BIN) $(DEMO)
endif

# PREVALENT's word features of each file, from the pre-trained (both losses) encoder.
words_input = $(if $(filter train,$(1)),$(TRAIN),$(if $(filter aug,$(1)),$(AUG),$(call split_file,$(1))))
$(OUT)/words/%.safetensors: | $(DEMO_READY)
	@mkdir -p $(@D)
	$(BIN)/encode --checkpoint $(PREVALENT_BOTH) --bert-vocab $(BERT_VOCAB) --threads $(THREADS) \
	  --instructions $(call words_input,$*) -o $@

DEPS_features = $(foreach f,train aug $(SPLITS),$(OUT)/words/$(f).safetensors)

define trained_rule
# A run trains in <seed>.partial and is renamed when it finishes, so a killed run leaves no target;
# the rerun resumes from the partial run's last checkpoint (written every --val-every), exactly.
$(OUT)/$(1)/seed%/last.safetensors: $(DEPS_$(1)) $(if $(filter blind,$(1)),$(DEPS_$(BLIND_OF))) | $(DEMO_READY)
	@rm -rf $$(@D) && mkdir -p $$(@D).partial
	$(BIN)/train-follower $(call COMMON,$(1)) --train $(call train_of,$(1)) $(TRAIN_ARGS) --feedback $(or $(FEEDBACK_$(1)),teacher) \
	  --iterations $(call iterations_of,$(1)) --val-every $(if $(VAL),$(VAL_EVERY),$(call iterations_of,$(1))) \
	  $(if $(VAL),--val $(VAL)) $(if $(call lr_of,$(1)),--lr $(call lr_of,$(1))) \
	  $(ARGS_$(1)) --seed $$* $$(if $$(wildcard $$(@D).partial/last.safetensors),--resume $$(@D).partial/last.safetensors) \
	  -o $$(@D).partial 2> $$(@D).txt || (cat $$(@D).txt; exit 1)
	@mv $$(@D).partial $$(@D)
$(foreach split,$(SPLITS),$(call navigated_rule,$(1),$(split)))
endef
# navigated_rule CONFIG, SPLIT: the split decoded by the configuration's chosen checkpoint.
define navigated_rule
$(OUT)/$(1)/seed%/$(2).json: $(OUT)/$(1)/seed%/last.safetensors
	$(BIN)/run-follower $(call COMMON,$(1)) $(call RUN_$(1),$(1),$(2)) --follower $$(<D)/$(CHECKPOINT).safetensors \
	  --split $(call split_file,$(2)) -o $$@

endef
$(foreach c,$(TRAINED),$(eval $(call trained_rule,$(c))))

define baseline_rules
$(OUT)/random/seed%/$(1).json: | $(DEMO_READY)
	@mkdir -p $$(@D)
	$(BIN)/run-follower $(call COMMON,) --split $(call split_file,$(1)) --policy random --seed $$* -o $$@
$(OUT)/shortest/seed%/$(1).json: | $(DEMO_READY)
	@mkdir -p $$(@D)
	$(BIN)/run-follower $(call COMMON,) --split $(call split_file,$(1)) --policy shortest -o $$@
$(OUT)/%/$(1).metrics.json: $(OUT)/%/$(1).json
	$(BIN)/eval-nav --connectivity $(WORLD) --split $(1)=$(call split_file,$(1)) --trajectories $$< -o $$@ > $$(@D)/$(1).txt

endef
$(foreach split,$(SPLITS),$(eval $(call baseline_rules,$(split))))
