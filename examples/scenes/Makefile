# The example scenes of gf-view: builds their objects from meshes through the
# whole gf pipeline (gf-param, gf-gimage, gf-field, gf-pack) and renders each
# scene headless, with the GL renderer and with the exact reference.
#
#   make                       objects (out/*.gfp) and pictures (out/NAME.png,
#                              out/NAME-reference.png)
#   make objects               the .gfp files only
#   make compare               PSNR of each GL picture against its reference
#   make GF_BIN=../../build/tools   use a build's commands (default: $PATH)
#   make FIELD_N=16 SIZE=129 OUT=small   a cheaper build elsewhere
#   gf-view heads-ball.scene   (after make) the interactive window
#
# Every gf command writes atomically, so an interrupted make leaves no file
# that looks fresh. The scenes name their objects as out/NAME.gfp; with another
# OUT the pictures are rendered with gf-view --assets $(OUT).

GF_BIN    ?=
OUT       ?= out
SIZE      ?= 257
FLOOR_SIZE ?= 33
FIELD_N   ?= 24
PARAM_FLAGS ?=
PACK_FLAGS ?=
VIEW_SIZE ?= 512x512
VIEW_FLAGS ?=

SCENES  := heads-torus heads-ball two-balls face-face glass-ball concave-bowl
OBJECTS := spot bob devil ball torus bowl floor

src_spot  := ../../tests/data/closed-spot.obj
src_bob   := ../../tests/data/genus-bob.obj
src_devil := ../../tests/data/disk-mannequin-devil.off
src_ball  := ../meshes/ball.obj
src_torus := ../meshes/torus.obj
src_bowl  := ../meshes/bowl.obj
src_floor := ../meshes/floor.obj

gf = $(if $(GF_BIN),$(GF_BIN)/$(1),$(1))
# The objects a scene file names.
objects_of = $(patsubst %,$(OUT)/%.gfp,$(shell sed -n 's/^object *[^ ]* .*gfp *\([^ ]*\)\.gfp.*/\1/p' $(1)))

.PHONY: all objects pictures compare clean
.DELETE_ON_ERROR:
.SECONDARY:

all: objects pictures
objects: $(OBJECTS:%=$(OUT)/%.gfp)
pictures: $(SCENES:%=$(OUT)/%.png) $(SCENES:%=$(OUT)/%-reference.png)

$(OUT):
	mkdir -p $@

.SECONDEXPANSION:
$(OUT)/%.uv.obj: $$(src_$$*) | $(OUT)
	$(call gf,gf-param) -q $(PARAM_FLAGS) $< -o $@

$(OUT)/%.gimage.exr: $(OUT)/%.uv.obj
	$(call gf,gf-gimage) -q --size $(if $(filter floor,$*),$(FLOOR_SIZE),$(SIZE)) $< -o $@

$(OUT)/%.field.exr: $(OUT)/%.gimage.exr
	$(call gf,gf-field) -q --n $(FIELD_N) $< -o $@

$(OUT)/%.gfp: $(OUT)/%.gimage.exr $(OUT)/%.field.exr
	$(call gf,gf-pack) -q $(PACK_FLAGS) $^ -o $@

$(OUT)/%-reference.png: %.scene $$(call objects_of,$$*.scene)
	$(call gf,gf-view) -q $(VIEW_FLAGS) $< --assets $(OUT) --size $(VIEW_SIZE) --reference --snapshot $@

$(OUT)/%.png: %.scene $$(call objects_of,$$*.scene)
	$(call gf,gf-view) -q $(VIEW_FLAGS) $< --assets $(OUT) --size $(VIEW_SIZE) --snapshot $@

compare: objects
	@for s in $(SCENES); do \
	  printf '%-14s ' $$s; \
	  $(call gf,gf-view) $(VIEW_FLAGS) $$s.scene --assets $(OUT) --size $(VIEW_SIZE) --compare || exit 1; \
	done

clean:
	rm -rf $(OUT)
