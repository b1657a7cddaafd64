# The synthetic world as make rules over pipeline/mk/stages.mk: houses -> graphs from their
# meshes -> skyboxes -> features, template instructions -> speaker -> synthesized instructions
# -> triplets -> pre-training shards -> a tiny PREVALENT encoder.
#   make -f examples/synthetic.mk OUT=synthetic-out corpus       # up to the pre-training shards
#   make -f examples/synthetic.mk OUT=synthetic-out pretrained   # and the encoder
#   make -f examples/synthetic.mk ... MPIRUN="mpirun -np 2"      # the scale-out stages by rank
# (`make demo` runs the fuller examples/demo.sh: held-out houses, BLEU, every export.)
OUT ?= synthetic-out
HOUSES ?= 8
HOUSE_ARGS ?= --floors 1-2 --rooms 3-4
FACE ?= 64
SRC := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))..
NAVFORGE_BIN ?= $(SRC)/build/bin

CONNECTIVITY = $(OUT)/world/graphs
IMAGES = $(OUT)/world/images
IMAGES_READY = $(IMAGES)/.complete
MODEL = $(OUT)/models/resnet18.safetensors
PRESET = torchvision
FEATURIZE_ARGS = --width 128 --height 96 --input-size 64x48 --per-shard 32
PATH_ARGS = -n 400
SPEAKER_TRAIN = $(OUT)/templates.json
SPEAKER_VAL = $(OUT)/templates_val.json
SPEAKER_ARGS = --min-count 1 --iterations 60 --batch 32 --hidden 64 --word-embedding 32 --val-every 30
HUMAN = $(OUT)/templates.json
BERT_VOCAB = $(SRC)/examples/data/bert-base-uncased-vocab.txt
PRETRAIN_ARGS = --config tiny --steps 50 --batch 16 --eval-every 50

include $(SRC)/pipeline/mk/stages.mk

include $(SRC)/pipeline/mk/world.mk
$(eval $(call world_rules,$(OUT)/world,$(HOUSES),$(HOUSE_ARGS) --seed $(SEED),$(SEED),$(FACE),$(THREADS),$(NAVFORGE_BIN)))

$(MODEL):
	@mkdir -p $(@D)
	/usr/bin/python3 $(SRC)/scripts/resnet_to_safetensors.py --arch resnet18 --random-seed 0 -o $@

# Template instructions: for the speaker's own paths, and for a validation set of other paths.
$(OUT)/template_paths.json: $(CONNECTIVITY)/scans.txt
	$(NAVFORGE_BIN)/sample-paths --connectivity $(CONNECTIVITY) -n 600 --seed 11 --path-id-base 3000000 -o $@
$(OUT)/template_val_paths.json: $(CONNECTIVITY)/scans.txt
	$(NAVFORGE_BIN)/sample-paths --connectivity $(CONNECTIVITY) -n 100 --seed 12 --path-id-base 4000000 -o $@
$(OUT)/templates.json: $(OUT)/template_paths.json
	$(NAVFORGE_BIN)/make-house-instructions --houses $(OUT)/world/houses --connectivity $(CONNECTIVITY) --paths $< \
	  -k 3 --seed $(SEED) -o $@
$(OUT)/templates_val.json: $(OUT)/template_val_paths.json
	$(NAVFORGE_BIN)/make-house-instructions --houses $(OUT)/world/houses --connectivity $(CONNECTIVITY) --paths $< \
	  -k 3 --seed $(SEED) -o $@
