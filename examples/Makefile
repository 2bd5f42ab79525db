# A Makefile-driven gf asset build, to copy next to your meshes.
#
#   make                 build every stage, up to the .gfp, for every mesh
#   make -j4             the same, in parallel
#   make inspect         validate and summarize the meshes
#   make scenes          the gf-view example scenes (scenes/Makefile): their
#                        objects from meshes, GL pictures and exact references
#   make clean
#
# Each stage is a pattern rule from the previous stage's file, so touching one
# mesh rebuilds only its own chain, and interrupted builds never leave a file
# make believes is fresh (every gf command writes atomically).

MESH_DIR ?= ../tests/data
MESHES   ?= closed-spot genus-bob
OUT      ?= out
GF_BIN   ?=
# Stage options.
PARAM_FLAGS  ?=
GIMAGE_SIZE  ?= 257
FIELD_N      ?= 24
PACK_FLAGS   ?=

gf = $(if $(GF_BIN),$(GF_BIN)/$(1),$(1))

.PHONY: all inspect scenes clean
.DELETE_ON_ERROR:
.SECONDARY:

all: $(MESHES:%=$(OUT)/%.gfp)

inspect: $(MESHES:%=$(OUT)/%.inspect.json)

$(OUT):
	mkdir -p $@

# The source mesh of NAME, whatever its format.
src = $(firstword $(wildcard $(MESH_DIR)/$(1).obj $(MESH_DIR)/$(1).off $(MESH_DIR)/$(1).ply $(MESH_DIR)/$(1).stl $(MESH_DIR)/$(1).drc))

.SECONDEXPANSION:
$(OUT)/%.inspect.json: $$(call src,$$*) | $(OUT)
	$(call gf,gf-inspect) --json $< >$@.part && mv $@.part $@

$(OUT)/%.uv.obj: $$(call src,$$*) | $(OUT)
	$(call gf,gf-param) -q $(PARAM_FLAGS) $< -o $@

$(OUT)/%.gimage.exr: $(OUT)/%.uv.obj
	$(call gf,gf-gimage) -q --size $(GIMAGE_SIZE) $< -o $@

$(OUT)/%.field.exr: $(OUT)/%.gimage.exr
	$(call gf,gf-field) -q --n $(FIELD_N) $< -o $@

$(OUT)/%.gfp: $(OUT)/%.gimage.exr $(OUT)/%.field.exr
	$(call gf,gf-pack) -q $(PACK_FLAGS) $^ -o $@

# GF_BIN is passed on as written, or made absolute when relative, since the
# scenes are built from their own folder.
scenes:
	$(MAKE) -C scenes $(if $(GF_BIN),GF_BIN=$(abspath $(GF_BIN)))

clean:
	rm -rf $(OUT)
