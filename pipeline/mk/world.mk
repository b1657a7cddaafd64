# The synthetic world's stages as one make macro (no variables are set here, so any makefile can
# include it): houses -> walkable graphs from their meshes -> skyboxes.
#   $(eval $(call world_rules,DIR,HOUSES,MAKE_HOUSES_ARGS,MESH_SEED,FACE,THREADS,BIN))
# gives DIR/houses/scans.txt (make-houses: HOUSES houses, MAKE_HOUSES_ARGS with their --seed),
# DIR/graphs/scans.txt (mesh-graph --seed MESH_SEED; its report to DIR/graphs_report.txt) and
# DIR/images/.complete (render-skyboxes at FACE pixels a cube face, touched once all are written),
# each stage on THREADS threads, with the tools of BIN (docs/pipelines.md).
define world_rules
$(1)/houses/scans.txt:
	$(7)/make-houses --houses $(2) $(3) --threads $(6) -o $$(@D)
$(1)/graphs/scans.txt: $(1)/houses/scans.txt
	$(7)/mesh-graph --meshes $(1)/houses --seed $(4) --threads $(6) -o $$(@D) 2> $(1)/graphs_report.txt
$(1)/images/.complete: $(1)/graphs/scans.txt
	$(7)/render-skyboxes --connectivity $(1)/graphs --meshes $(1)/houses --face-size $(5) --threads $(6) \
	  -o $$(@D) && touch $$@
endef
