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

WORLD = $(DEMO)/world/graphs
TRAIN = $(DEMO)/instructions_train.json
AUG = $(DEMO)/synth_train_argmax.json
UNSEEN = $(DEMO)/instructions_unseen.json
# The demo's pipeline has run (an order-only prerequisite: the experiment remakes the report).
DEMO_READY ?= $(DEMO)/report/index.html
COMMON = --connectivity $(WORLD) --features $(DEMO)/features --threads $(THREADS)
TRAIN_ARGS = --train $(TRAIN) --min-count 1 --batch 32 --hidden 128 --word-embedding 64 --log-every 100
# Teacher forcing, ITERATIONS iterations and train-follower's lr (1e-4) unless a configuration names its own
# (FEEDBACK_<config>, ITERATIONS_<config>, LR_<config>). EnvDrop's feedback (imitation + A2C) was
# set on a val-seen split of the train houses (an eighth of their paths held out; docs/follower.md):
# at 150 iterations and lr 1e-4 its val-seen SPL is half its SR (it stops late); at three times
# the iterations and lr 3e-4 its val-seen SR is teacher forcing's or above (2 seeds) and its TL
# 1.15-1.26x the reference paths'.
FEEDBACK_sample = sample
ITERATIONS_sample = $(shell echo $$(( 3 * $(ITERATIONS) )))
LR_sample = 3e-4
iterations_of = $(or $(ITERATIONS_$(1)),$(ITERATIONS))

# The trained configurations: what each adds to the one before, as train-follower arguments.
ARGS_scratch =
ARGS_sample =
ARGS_aug = --aug $(AUG)
ARGS_features = --aug $(AUG) --language features --train-features $(OUT)/words/train.safetensors \
                --aug-features $(OUT)/words/aug.safetensors
ARGS_finetune = --aug $(AUG) --language prevalent --prevalent $(DEMO)/prevalent_both/best.safetensors --bert-vocab $(BERT_VOCAB)
ARGS_finetune_mlm = --aug $(AUG) --language prevalent --prevalent $(DEMO)/prevalent_mlm/best.safetensors --bert-vocab $(BERT_VOCAB)
# "Does vision matter?": the best configuration (on the 3-seed run in docs/follower.md: from
# scratch) with the store's features read as zeros, in training and navigation.
BLIND_OF ?= scratch
ARGS_blind = $(ARGS_$(BLIND_OF)) --blind
# ... trained as that configuration is: its feedback, iterations and learning rate.
FEEDBACK_blind = $(FEEDBACK_$(BLIND_OF))
ITERATIONS_blind = $(ITERATIONS_$(BLIND_OF))
LR_blind = $(LR_$(BLIND_OF))
RUN_features = --word-features $(OUT)/words/unseen.safetensors
RUN_blind = $(RUN_$(BLIND_OF)) --blind
TRAINED = scratch sample aug features finetune finetune_mlm blind
CONFIGS ?= random shortest $(TRAINED)
LABEL_random = random walk (5 moves)
LABEL_shortest = shortest-path oracle
LABEL_scratch = follower from scratch, templates
LABEL_sample = from scratch, EnvDrop's feedback (imitation + A2C)
LABEL_aug = from scratch, templates + speaker aug
LABEL_features = PREVALENT feature-based, + aug
LABEL_finetune = PREVALENT fine-tuned, + aug
LABEL_finetune_mlm = PREVALENT fine-tuned (MLM-only pre-training), + aug
LABEL_blind = $(LABEL_$(BLIND_OF)), all-zero image features

metrics = $(foreach s,$(SEEDS),$(OUT)/$(1)/seed$(s)/unseen.metrics.json)
comma := ,
space := $(empty) $(empty)

.PHONY: all report
.SECONDARY:
all: report
report: $(OUT)/experiment.tsv
	$(BIN)/navforge report $(DEMO) -o $(DEMO)/report

$(OUT)/experiment.tsv: $(foreach c,$(CONFIGS),$(call metrics,$(c)))
	$(PY) $(SRC)/examples/finetune_table.py -o $@ \
	  --title "Navigation on the held-out houses ($(words $(SEEDS)) seeds, $(ITERATIONS) iterations, last checkpoint)" \
	  $(foreach c,$(CONFIGS),"$(LABEL_$(c))=$(subst $(space),$(comma),$(strip $(call metrics,$(c))))") > $(OUT)/experiment.md

$(DEMO_READY):
	bash $(SRC)/examples/demo.sh $(BIN) $(DEMO)

# PREVALENT's word features of each file, from the pre-trained (both losses) encoder.
$(OUT)/words/%.safetensors: | $(DEMO_READY)
	@mkdir -p $(@D)
	$(BIN)/encode --checkpoint $(DEMO)/prevalent_both/best.safetensors --bert-vocab $(BERT_VOCAB) --threads $(THREADS) \
	  --instructions $(if $(filter train,$*),$(TRAIN),$(if $(filter aug,$*),$(AUG),$(UNSEEN))) -o $@

DEPS_features = $(OUT)/words/train.safetensors $(OUT)/words/aug.safetensors $(OUT)/words/unseen.safetensors

define trained_rule
$(OUT)/$(1)/seed%/last.safetensors: $(DEPS_$(1)) $(if $(filter blind,$(1)),$(DEPS_$(BLIND_OF))) | $(DEMO_READY)
	@mkdir -p $$(@D)
	$(BIN)/train-follower $(COMMON) $(TRAIN_ARGS) --feedback $(or $(FEEDBACK_$(1)),teacher) \
	  --iterations $(call iterations_of,$(1)) --val-every $(call iterations_of,$(1)) $(if $(LR_$(1)),--lr $(LR_$(1))) \
	  $(ARGS_$(1)) --seed $$* -o $$(@D) 2> $$(@D).txt || (cat $$(@D).txt; exit 1)
$(OUT)/$(1)/seed%/unseen.json: $(OUT)/$(1)/seed%/last.safetensors
	$(BIN)/run-follower $(COMMON) $(RUN_$(1)) --follower $$< --split $(UNSEEN) -o $$@
endef
$(foreach c,$(TRAINED),$(eval $(call trained_rule,$(c))))

$(OUT)/random/seed%/unseen.json: | $(DEMO_READY)
	@mkdir -p $(@D)
	$(BIN)/run-follower $(COMMON) --split $(UNSEEN) --policy random --seed $* -o $@
$(OUT)/shortest/seed%/unseen.json: | $(DEMO_READY)
	@mkdir -p $(@D)
	$(BIN)/run-follower $(COMMON) --split $(UNSEEN) --policy shortest -o $@

$(OUT)/%/unseen.metrics.json: $(OUT)/%/unseen.json
	$(BIN)/eval-nav --connectivity $(WORLD) --split unseen=$(UNSEEN) --trajectories $< -o $@ > $(@D)/unseen.txt
