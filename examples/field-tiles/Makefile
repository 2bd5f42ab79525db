# A geometry field built in bands of rows, in parallel, then merged into a
# file byte-identical to the one-shot `gf-field GIMAGE -o FIELD`.
#
#   make GIMAGE=bunny.exr N=48 TILES=8 -j4   bands 1..8, four at a time, then the merge
#   make check                               also builds the one-shot field and compares
#   make clean
#
# Every band is an independent job (about 1/TILES of the time and memory of
# the whole build), so the same bands can run on a cluster instead: see
# slurm.sh (a Slurm array job) and parallel.sh (GNU parallel, local job slots
# or ssh hosts); farm.sh builds many meshes' .gfp files, one Slurm task each.
# README.md: running them on a real cluster, and a scaling table.

GIMAGE  ?= ../out/closed-spot.gimage.exr
N       ?= 24
TILES   ?= 4
OUT     ?= out
GF_BIN  ?=
# Threads per band: 1 when make runs several bands at once (-j), or more.
THREADS ?= 1
COMPRESSION ?= rle

gf = $(if $(GF_BIN),$(GF_BIN)/$(1),$(1))
KS := $(shell seq 1 $(TILES))
BANDS := $(KS:%=$(OUT)/band-%-of-$(TILES).exr)

.PHONY: all check clean
.DELETE_ON_ERROR:

all: $(OUT)/field.exr

$(OUT):
	mkdir -p $@

# Band K of TILES; gf-field writes atomically, so an interrupted job leaves
# nothing that make would take for done.
$(OUT)/band-%-of-$(TILES).exr: $(GIMAGE) | $(OUT)
	$(call gf,gf-field) -q --n $(N) --tile $*/$(TILES) -j $(THREADS) \
	  --compression $(COMPRESSION) $< -o $@

$(OUT)/field.exr: $(BANDS)
	$(call gf,gf-field) -q --merge --compression $(COMPRESSION) $^ -o $@

$(OUT)/oneshot.exr: $(GIMAGE) | $(OUT)
	$(call gf,gf-field) -q --n $(N) --compression $(COMPRESSION) $< -o $@

check: $(OUT)/field.exr $(OUT)/oneshot.exr
	cmp $(OUT)/field.exr $(OUT)/oneshot.exr && echo "merged bands == one-shot build"

clean:
	rm -rf $(OUT)
