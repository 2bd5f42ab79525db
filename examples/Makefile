# A Makefile-driven gf asset build, to copy next to your meshes.
#
#   make                 build every stage, up to the .gfp, for every mesh
#   make -j4             the same, in parallel
#   make inspect         validate and summarize the meshes
#   make scenes          the gf-view example scenes (needs scenes/ and meshes/ beside it)
#   make clean
#
# The meshes are one variable, MESHES: paths (a.obj ../scans/b.ply), or names
# looked up in MESH_DIR (name.obj, .off, .ply, .stl, .drc or .glb). By default
# every mesh in MESH_DIR (default: this folder) is built. The gf commands are
# found on PATH, or in GF_BIN (a build's tools folder):
#
#   make GF_BIN=~/gf/build/tools MESHES="spot.obj bob.off" FIELD_N=32
#
# Each stage is a pattern rule from the previous stage's file, so touching one
# mesh rebuilds only its own chain, and interrupted builds never leave a file
# make believes is fresh (every gf command writes atomically). The options of
# each stage are kept in a stamp file ($(OUT)/STAGE.options): changing
# FIELD_N, say, rebuilds the fields and the .gfp files, not the images.

MESH_DIR ?= .
MESHES   ?= $(wildcard $(addprefix $(MESH_DIR)/*.,obj off ply stl drc glb))
OUT      ?= out
GF_BIN   ?=
# Stage options.
PARAM_FLAGS  ?=
GIMAGE_SIZE  ?= 257
GIMAGE_FLAGS ?=
FIELD_N      ?= 24
FIELD_FLAGS  ?=
PACK_FLAGS   ?=

gf = $(if $(GF_BIN),$(GF_BIN)/$(1),$(1))
exts = obj off ply stl drc glb

# MESHES as paths: a name without a file is looked up in MESH_DIR.
find_mesh = $(firstword $(wildcard $(1) $(foreach e,$(exts),$(MESH_DIR)/$(1).$(e))))
MESH_PATHS := $(foreach m,$(MESHES),$(or $(call find_mesh,$(m)),$(m)))
NAMES := $(basename $(notdir $(MESH_PATHS)))
# The source mesh of NAME.
src = $(firstword $(foreach p,$(MESH_PATHS),$(if $(filter $(1),$(basename $(notdir $(p)))),$(p))))

# What is missing, said before anything runs (clean needs nothing; scenes
# needs no meshes here, scenes/Makefile checks its own).
ifeq ($(filter clean,$(MAKECMDGOALS)),)
 ifneq ($(filter-out scenes,$(or $(MAKECMDGOALS),all)),)
  missing := $(strip $(foreach p,$(MESH_PATHS),$(if $(wildcard $(p)),,$(p))))
  ifneq ($(missing),)
    $(error no such mesh: $(missing) (MESHES holds paths, or names found in MESH_DIR = $(MESH_DIR)))
  endif
  ifeq ($(strip $(MESH_PATHS)),)
    $(error no meshes: none of $(exts:%=*.%) in MESH_DIR = $(MESH_DIR); give MESH_DIR=FOLDER or MESHES="a.obj b.ply")
  endif
  ifneq ($(words $(NAMES)),$(words $(sort $(NAMES))))
    $(error two meshes share a name in MESHES = $(MESHES): the outputs are named after them)
  endif
 endif
  ifeq ($(GF_BIN),)
    ifeq ($(shell command -v gf-param 2>/dev/null),)
      $(error the gf commands are not on PATH: install gf, or give GF_BIN=FOLDER (a build's tools folder))
    endif
  else
    ifeq ($(wildcard $(GF_BIN)/gf-param),)
      $(error no gf-param in GF_BIN = $(GF_BIN): give the folder holding gf-param, gf-gimage, gf-field and gf-pack)
    endif
  endif
endif

.PHONY: all inspect scenes clean
.DELETE_ON_ERROR:
.SECONDARY:

all: $(NAMES:%=$(OUT)/%.gfp)

inspect: $(NAMES:%=$(OUT)/%.inspect.json)

$(OUT):
	mkdir -p $@

# A stage's options in its stamp file, rewritten (when make reads this file)
# only when they changed, so that what depends on it is rebuilt exactly then.
stamp = $(shell mkdir -p $(OUT) && { printf '%s\n' '$(2)' | cmp -s - $(OUT)/$(1).options || \
          printf '%s\n' '$(2)' >$(OUT)/$(1).options; })
ifeq ($(filter clean,$(MAKECMDGOALS)),)
  $(call stamp,param,$(PARAM_FLAGS))
  $(call stamp,gimage,--size $(GIMAGE_SIZE) $(GIMAGE_FLAGS))
  $(call stamp,field,--n $(FIELD_N) $(FIELD_FLAGS))
  $(call stamp,pack,$(PACK_FLAGS))
endif

.SECONDEXPANSION:
$(OUT)/%.inspect.json: $$(call src,$$*) | $(OUT)
	$(call gf,gf-inspect) --json $< >$@.part && mv $@.part $@

$(OUT)/%.uv.obj: $$(call src,$$*) $(OUT)/param.options | $(OUT)
	$(call gf,gf-param) -q $(PARAM_FLAGS) $< -o $@

$(OUT)/%.gimage.exr: $(OUT)/%.uv.obj $(OUT)/gimage.options
	$(call gf,gf-gimage) -q --size $(GIMAGE_SIZE) $(GIMAGE_FLAGS) $< -o $@

$(OUT)/%.field.exr: $(OUT)/%.gimage.exr $(OUT)/field.options
	$(call gf,gf-field) -q --n $(FIELD_N) $(FIELD_FLAGS) $< -o $@

$(OUT)/%.gfp: $(OUT)/%.gimage.exr $(OUT)/%.field.exr $(OUT)/pack.options
	$(call gf,gf-pack) -q $(PACK_FLAGS) $(OUT)/$*.gimage.exr $(OUT)/$*.field.exr -o $@

# The example scenes live in examples/scenes, their meshes in examples/meshes
# (the folder works copied out of gf's source tree); GF_BIN is
# passed on made absolute, since they are built from their own folder.
scenes:
	$(if $(wildcard scenes/Makefile),,$(error make scenes needs gf's examples/scenes and examples/meshes folders: scenes/Makefile is not here))
	$(MAKE) -C scenes $(if $(GF_BIN),GF_BIN=$(abspath $(GF_BIN)))

clean:
	rm -rf $(OUT)
