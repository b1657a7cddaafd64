# PREVALENT's corpus from Matterport3D + R2R as make rules over pipeline/mk/stages.mk, for users
# who have the Matterport3D skybox images (licensed per user; not in this repository):
#   make -f examples/matterport.mk SHARED=../shared MATTERPORT_IMAGES=/data/v1/scans \
#        RESNET=/models/resnet152.onnx OUT=prevalent-corpus MPIRUN="mpirun -np 8" corpus
# Stages: 178k R2R-like paths on the 61 R2R train scans; ResNet-152 features of all 10,567
# panoramas; the EnvDrop speaker trained on R2R train; its instructions for the paths; triplets of
# R2R train + synthesized instructions; pre-training shards; PREVALENT's base encoder.
SHARED ?= ../shared
OUT ?= prevalent-corpus
MATTERPORT_IMAGES ?= $(error set MATTERPORT_IMAGES to the folder of <scan>/matterport_skybox_images/)
RESNET ?= $(error set RESNET to a ResNet-152 ONNX (or Caffe) model)
SRC := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))..
NAVFORGE_BIN ?= $(SRC)/build/bin

CONNECTIVITY = $(SHARED)/data/matterport/connectivity
IMAGES = $(MATTERPORT_IMAGES)
IMAGES_READY = $(MATTERPORT_IMAGES)
MODEL = $(RESNET)
PRESET = caffe-resnet152
FEATURIZE_ARGS = --per-shard 256
PATH_ARGS = --scans-file $(OUT)/train_scans.txt --all --exclude-pairs $(SHARED)/data/r2r/R2R_train.json
SPEAKER_TRAIN = $(SHARED)/data/r2r/R2R_train.json
SPEAKER_VAL = $(SHARED)/data/r2r/R2R_val_seen.json
SPEAKER_ARGS = --vocab $(SHARED)/data/r2r/train_vocab.txt --iterations 80000
HUMAN = $(SHARED)/data/r2r/R2R_train.json
BERT_VOCAB = $(SRC)/examples/data/bert-base-uncased-vocab.txt
PRETRAIN_ARGS = --config base --val-data $(OUT)/pretrain --steps 100000 --batch 96

include $(SRC)/pipeline/mk/stages.mk

# The R2R train scans (sample-paths draws its paths there, as PREVALENT did).
$(OUT)/train_scans.txt: $(SHARED)/data/r2r/R2R_train.json
	@mkdir -p $(@D)
	/usr/bin/python3 -c "import json,sys; print('\n'.join(sorted({p['scan'] for p in json.load(open(sys.argv[1]))})))" $< > $@
$(OUT)/paths.json: $(OUT)/train_scans.txt
