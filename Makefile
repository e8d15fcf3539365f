# scanshade - make, make demo, make test, make bench, make deps, make install, make lib, make fuzz, make clean
#
# src/   the portable library (integer only, no OS): build/libscanshade.a
# host/  PC programs and sinks (PNG, capture); tests/ cmocka tests and the float reference.
# A sanitizer build of the same sources lives in build/san/ (make test runs both).

CC      ?= cc
OUT     ?= build
CFLAGS  ?= -O2 -g
WARN    := -std=c11 -Wall -Wextra -Wconversion -Wsign-conversion -Wshadow -Wstrict-prototypes \
           -Wmissing-prototypes -Wvla
CPPFLAGS := -Iinclude -D_DEFAULT_SOURCE
# src/ must not touch the FPU: on x86-64 GCC -mgeneral-regs-only makes any float an error.
SRC_ONLY := $(shell $(CC) -mgeneral-regs-only -x c -c -o /dev/null /dev/null 2>/dev/null && echo -mgeneral-regs-only)

# SDL2 is optional: with it (pkg-config sdl2) the programs can open a window (host/window.c)
SDL_LIBS   = $(shell pkg-config --libs sdl2 2>/dev/null)
SDL_CFLAGS = $(if $(SDL_LIBS),-DSCANSHADE_SDL $(patsubst -I%,-isystem %,$(shell pkg-config --cflags sdl2 2>/dev/null)))
PKG_CFLAGS = $(shell pkg-config --cflags cmocka libserialport 2>/dev/null) $(SDL_CFLAGS)
STB_LIBS   = -lstb
HOST_LIBS  = $(STB_LIBS) $(shell pkg-config --libs libserialport 2>/dev/null) $(SDL_LIBS) -lm
TEST_LIBS  = $(shell pkg-config --libs cmocka 2>/dev/null) $(HOST_LIBS)

LIB_SRC  := $(wildcard src/*.c)
HOST_LIB_SRC := host/args.c host/linksim.c host/outfile.c host/shapes.c host/scene.c host/image.c host/faults.c host/link.c host/ref.c host/meshbuild.c host/meshload.c host/obj.c host/stl.c host/ply.c host/font.c host/panelsim.c host/window.c
TEST_SUPPORT := tests/frame_util.c tests/test_util.c
TESTS    := $(patsubst tests/%.c,%,$(filter-out $(TEST_SUPPORT),$(wildcard tests/test_*.c)))

LIB_OBJ  = $(patsubst src/%.c,$(OUT)/src/%.o,$(LIB_SRC))
VERSION  := $(shell sed -n 's/^\#define SHADE_VERSION_\(MAJOR\|MINOR\|PATCH\) //p' include/scanshade.h | paste -sd.)
SO_MAJOR := $(firstword $(subst ., ,$(VERSION)))
SO_NAME  := libscanshade.so.$(VERSION)
LIB_PIC_OBJ = $(patsubst src/%.c,$(OUT)/pic/%.o,$(LIB_SRC))
HOST_OBJ = $(patsubst host/%.c,$(OUT)/host/%.o,$(HOST_LIB_SRC))
TEST_OBJ = $(patsubst tests/%.c,$(OUT)/tests/%.o,$(TEST_SUPPORT))

# keep the objects make would call intermediate
.SECONDARY:

.PHONY: all deps deps-host check-host demo test test-plain test-san bench clean
all: check-host $(OUT)/libscanshade.a $(OUT)/$(SO_NAME) $(OUT)/scanshade-demo $(OUT)/scanshade-display $(OUT)/scanshade

# ---- dependencies: Debian packages, installed when missing --------------------------------
DEB_FOR_cmocka := libcmocka-dev
DEB_FOR_libserialport := libserialport-dev
DEB_FOR_stb := libstb-dev
# What is missing is installed with apt-get (through sudo when not root), after an update, since
# a fresh machine's package lists may be empty; elsewhere the packages are named and make stops.
# deps-host: the libraries the PC programs and tests link; deps: those and the firmware tools.
define INSTALL_MISSING
	if [ -n "$$missing" ]; then \
	  if command -v apt-get >/dev/null 2>&1; then \
	    if [ "$$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi; \
	    echo "deps: installing$$missing with apt-get"; \
	    $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing \
	      || { echo "deps: apt-get failed; install these packages:$$missing" >&2; exit 1; }; \
	  else \
	    echo "deps: missing$$missing; this is not a Debian/Ubuntu system: install the equivalents of" >&2; \
	    echo "deps: libcmocka-dev libserialport-dev libstb-dev pkg-config (and, for make test," >&2; \
	    echo "deps: gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm g++ cmake libsdl2-dev)" >&2; \
	    exit 1; \
	  fi; \
	fi
endef

# the host libraries' Debian packages that are missing, into $$missing
define FIND_MISSING_HOST
	missing=""; \
	command -v pkg-config >/dev/null 2>&1 || missing="pkg-config"; \
	for pc in cmocka libserialport stb; do \
	  pkg-config --exists $$pc 2>/dev/null || case $$pc in \
	    cmocka) missing="$$missing $(DEB_FOR_cmocka)";; \
	    libserialport) missing="$$missing $(DEB_FOR_libserialport)";; \
	    stb) missing="$$missing $(DEB_FOR_stb)";; esac; \
	done
endef

deps-host:
	@$(FIND_MISSING_HOST); \
	$(INSTALL_MISSING)

# plain make installs nothing: it names what is missing and stops
check-host:
	@$(FIND_MISSING_HOST); \
	if [ -n "$$missing" ]; then \
	  echo "make: missing the Debian packages$$missing; 'make deps' installs them" >&2; exit 1; \
	fi

deps: deps-host
	@missing=""; \
	command -v g++ >/dev/null 2>&1 || missing="$$missing g++"; \
	command -v cmake >/dev/null 2>&1 || missing="$$missing cmake"; \
	command -v arm-none-eabi-gcc >/dev/null 2>&1 || missing="$$missing gcc-arm-none-eabi"; \
	[ -f /usr/lib/arm-none-eabi/newlib/libc_nano.a ] || [ -f "$$(arm-none-eabi-gcc -print-file-name=libc_nano.a 2>/dev/null)" ] \
	  || missing="$$missing libnewlib-arm-none-eabi"; \
	command -v qemu-system-arm >/dev/null 2>&1 || missing="$$missing qemu-system-arm"; \
	pkg-config --exists sdl2 2>/dev/null || missing="$$missing libsdl2-dev"; \
	$(INSTALL_MISSING)

# ---- library ------------------------------------------------------------------------------
$(OUT)/src/%.o: src/%.c $(wildcard include/scanshade/*.h src/*.h) | $(OUT)/src
	$(CC) $(CPPFLAGS) $(WARN) $(CFLAGS) $(SRC_ONLY) -c -o $@ $<

$(OUT)/libscanshade.a: $(LIB_OBJ)
	$(AR) rcs $@ $^

# The shared library: the same sources position-independent, exporting the public shade_*
# functions only (the shade__* internals stay local), soname libscanshade.so.MAJOR.
$(OUT)/pic/%.o: src/%.c $(wildcard include/scanshade/*.h src/*.h) | $(OUT)/pic
	$(CC) $(CPPFLAGS) $(WARN) $(CFLAGS) $(SRC_ONLY) -fPIC -c -o $@ $<

$(OUT)/scanshade.map: | $(OUT)/pic
	printf '{\n  global: shade_[!_]*;\n  local: *;\n};\n' > $@

$(OUT)/$(SO_NAME): $(LIB_PIC_OBJ) $(OUT)/scanshade.map
	$(CC) -shared -Wl,-soname,libscanshade.so.$(SO_MAJOR) -Wl,--version-script=$(OUT)/scanshade.map $(CFLAGS) -o $@ $(LIB_PIC_OBJ)

# ---- host ---------------------------------------------------------------------------------
$(OUT)/host/%.o: host/%.c $(wildcard include/scanshade/*.h host/*.h) | $(OUT)/host
	$(CC) $(CPPFLAGS) -Ihost $(WARN) -Wno-format-truncation $(CFLAGS) $(PKG_CFLAGS) -c -o $@ $<

$(OUT)/scanshade-demo: $(OUT)/host/demo.o $(HOST_OBJ) $(OUT)/libscanshade.a
	$(CC) $(CFLAGS) -o $@ $^ $(HOST_LIBS)

$(OUT)/scanshade-display: $(OUT)/host/display.o $(HOST_OBJ) $(OUT)/libscanshade.a
	$(CC) $(CFLAGS) -o $@ $^ $(HOST_LIBS)

$(OUT)/scanshade: $(OUT)/host/cli.o $(OUT)/host/model_opts.o $(OUT)/host/cmd_render.o $(OUT)/host/cmd_compare.o $(OUT)/host/cmd_info.o $(OUT)/host/cmd_c.o $(OUT)/host/cmd_view.o $(HOST_OBJ) $(OUT)/libscanshade.a
	$(CC) $(CFLAGS) -o $@ $^ $(HOST_LIBS)

$(OUT)/bench: $(OUT)/host/bench.o $(HOST_OBJ) $(OUT)/libscanshade.a
	$(CC) $(CFLAGS) -o $@ $^ $(HOST_LIBS)

demo: deps-host $(OUT)/scanshade-demo
	$(OUT)/scanshade-demo out

# ---- tests --------------------------------------------------------------------------------
$(OUT)/tests/%.o: tests/%.c $(wildcard include/scanshade/*.h host/*.h tests/*.h src/*.h) | $(OUT)/tests
	$(CC) $(CPPFLAGS) -Ihost -Itests -Isrc -Ifirmware $(WARN) -Wno-missing-prototypes $(CFLAGS) $(PKG_CFLAGS) -c -o $@ $<

$(OUT)/tests/test_%: $(OUT)/tests/test_%.o $(TEST_OBJ) $(HOST_OBJ) $(OUT)/libscanshade.a
	$(CC) $(CFLAGS) -o $@ $^ $(TEST_LIBS)

# the libserialport-over-pty shim (tests only); built without sanitizers, as it is preloaded
$(OUT)/tests/libspshim.so: tests/sp_shim.c | $(OUT)/tests
	$(CC) -O2 -fPIC -shared -Wall -o $@ $< -ldl

test-plain: $(addprefix $(OUT)/tests/,$(TESTS)) $(OUT)/tests/libspshim.so $(OUT)/scanshade $(OUT)/scanshade-display $(OUT)/scanshade-demo
	@set -e; for t in $(TESTS); do echo "== $$t"; SCANSHADE_BIN=$(OUT)/scanshade $(OUT)/tests/$$t; done

SAN_FLAGS := -O1 -g -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
test-san:
	$(MAKE) --no-print-directory OUT=build/san CFLAGS="$(SAN_FLAGS)" test-plain

test: deps
	$(MAKE) --no-print-directory firmware-check
	$(MAKE) --no-print-directory test-plain
	$(MAKE) --no-print-directory test-san
	@echo "make test: all suites passed (plain and ASan+UBSan)"

# ---- fuzzing: make fuzz [FUZZ_SECONDS=N] (not part of make test) ------------------------------
# libFuzzer harnesses under ASan + UBSan (tests/fuzz/): scenes from bytes into the renderer,
# mesh files into the readers and then the renderer, packets into the wire receiver. Each
# runs FUZZ_SECONDS (default 60) from its corpus in build/fuzz/ (the mesh files of
# tests/data seed the readers'); a finding stops it and is saved beside the corpus.
FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 60
FUZZ_FLAGS   := -std=c11 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
FUZZ_HOST_mesh := host/obj.c host/stl.c host/ply.c host/meshbuild.c host/shapes.c host/scene.c
FUZZ_SEEDS_mesh := tests/data
.PHONY: fuzz fuzz-check
fuzz-check:
	@printf 'int LLVMFuzzerTestOneInput(const unsigned char *d, unsigned long n) { return (int)(d[0] * 0 + n * 0); }\n' | \
	  $(FUZZ_CC) -fsanitize=fuzzer,address,undefined -x c - -o /dev/null 2>/dev/null || \
	  { echo "fuzz: $(FUZZ_CC) cannot build a libFuzzer target; on Debian/Ubuntu: apt-get install clang libclang-rt-dev" >&2; exit 1; }
build/fuzz/fuzz_%: tests/fuzz/fuzz_%.c $(LIB_SRC) $(wildcard include/scanshade/*.h src/*.h host/*.h host/*.c) | fuzz-check
	@mkdir -p build/fuzz
	$(FUZZ_CC) $(FUZZ_FLAGS) $(CPPFLAGS) -Ihost -o $@ $< $(LIB_SRC) $(FUZZ_HOST_$*) -lm
fuzz: build/fuzz/fuzz_render build/fuzz/fuzz_mesh build/fuzz/fuzz_wire
	@set -e; for t in render mesh wire; do \
	  mkdir -p build/fuzz/corpus_$$t build/fuzz/found_$$t; echo "== fuzz_$$t for $(FUZZ_SECONDS) s"; \
	  build/fuzz/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -timeout=10 -artifact_prefix=build/fuzz/found_$$t/ \
	    build/fuzz/corpus_$$t $$( [ $$t = mesh ] && echo $(FUZZ_SEEDS_mesh) ) 2>build/fuzz/fuzz_$$t.log || \
	    { tail -40 build/fuzz/fuzz_$$t.log; echo "fuzz_$$t: a finding, in build/fuzz/found_$$t/" >&2; exit 1; }; \
	  grep -E '^#[0-9]+.*DONE' build/fuzz/fuzz_$$t.log | tail -1; \
	done; echo "make fuzz: nothing found"

# ---- firmware: bare-metal Cortex-M images, run end to end in QEMU by make test ------------
ARM_CC   := arm-none-eabi-gcc
FW_DIR   := firmware/build
FW_CFLAGS := -std=c11 -O2 -g -Wall -Wextra -Wconversion -Wshadow -ffunction-sections -fdata-sections \
             -mthumb -mfloat-abi=soft -Iinclude -Ifirmware
FW_LDFLAGS := -nostartfiles --specs=nano.specs -Wl,--gc-sections -Lfirmware/link
FW_SRC   := firmware/startup.c firmware/main.c

# ---- the library cross-built: make lib CROSS=arm-none-eabi- CPU=cortex-m4 [LIB_DEFS=...] -----
# gives build/<cpu>[-tag]/libscanshade.a from the cross ar; the firmware links these archives,
# so the route a user takes into their own firmware is the one the tests run.
CROSS    ?= arm-none-eabi-
CPU      ?= cortex-m4
LIB_TAG  ?=
LIB_DEFS ?=
CROSS_CFLAGS := -std=c11 -O2 -g -Wall -Wextra -Wconversion -Wshadow -ffunction-sections -fdata-sections \
                -mthumb -mfloat-abi=soft -Iinclude
.PHONY: lib
lib: build/$(CPU)$(LIB_TAG)/libscanshade.a

# cpu, tag, defines: the archive for one CPU and set of compile-time options
define CROSS_LIB
build/$(1)$(2)/%.o: src/%.c $(wildcard include/scanshade/*.h src/*.h)
	@mkdir -p $$(@D)
	$(CROSS)gcc $(CROSS_CFLAGS) -mcpu=$(1) $(3) -c -o $$@ $$<
build/$(1)$(2)/libscanshade.a: $(patsubst src/%.c,build/$(1)$(2)/%.o,$(LIB_SRC))
	rm -f $$@
	$(CROSS)ar rcs $$@ $$^
endef
# the archives the firmware links, and any other a user asks for
FW_LIBS := cortex-m3 cortex-m4 cortex-m7 cortex-m0 cortex-m0-pv8
$(eval $(call CROSS_LIB,cortex-m3,,))
$(eval $(call CROSS_LIB,cortex-m4,,))
$(eval $(call CROSS_LIB,cortex-m7,,))
$(eval $(call CROSS_LIB,cortex-m0,,))
$(eval $(call CROSS_LIB,cortex-m0,-pv8,-DSHADE_MAX_POLY_VERTS=8))
$(if $(filter $(CPU)$(LIB_TAG),$(FW_LIBS)),,$(eval $(call CROSS_LIB,$(CPU),$(LIB_TAG),$(LIB_DEFS))))

# board, cpu, board source, linker script, width, height, scene, extra flags, library tag,
# frames of a spin after the three modes (none when empty)
define FW_BOARD
$(FW_DIR)/$(1)/scene.c: build/scanshade
	@mkdir -p $$(@D)
	build/scanshade scene2c $(7) --size $(5)x$(6) --name fw_scene --spin $(or $(10),1) -o $$@
$(FW_DIR)/$(1)/scanshade.elf: $(FW_SRC) $(3) $(FW_DIR)/$(1)/scene.c firmware/link/$(4) build/$(2)$(9)/libscanshade.a $(wildcard include/scanshade/*.h firmware/*.h)
	$(ARM_CC) $(FW_CFLAGS) $(8) -mcpu=$(2) -DBOARD_NAME='"$(1)"' -DFW_WIDTH=$(5) -DFW_HEIGHT=$(6) -DFW_SPIN=$(or $(10),0)u $(FW_LDFLAGS) \
	  -Tfirmware/link/$(4) -Wl,-Map=$$(@:.elf=.map) -o $$@ $(FW_SRC) $(3) $(FW_DIR)/$(1)/scene.c \
	  -Lbuild/$(2)$(9) -lscanshade -lc -lgcc
$(FW_DIR)/$(1)/scanshade-reliable.elf: $(FW_SRC) $(3) $(FW_DIR)/$(1)/scene.c firmware/link/$(4) build/$(2)$(9)/libscanshade.a $(wildcard include/scanshade/*.h firmware/*.h)
	$(ARM_CC) $(FW_CFLAGS) $(8) -mcpu=$(2) -DBOARD_NAME='"$(1)"' -DFW_WIDTH=$(5) -DFW_HEIGHT=$(6) -DFW_RELIABLE=1 -DFW_SPIN=$(or $(10),0)u \
	  $(FW_LDFLAGS) -Tfirmware/link/$(4) -o $$@ $(FW_SRC) $(3) $(FW_DIR)/$(1)/scene.c \
	  -Lbuild/$(2)$(9) -lscanshade -lc -lgcc
FW_ELFS += $(FW_DIR)/$(1)/scanshade.elf $(FW_DIR)/$(1)/scanshade-reliable.elf
endef
$(eval $(call FW_BOARD,mps2-an385,cortex-m3,firmware/boards/mps2.c,mps2.ld,320,240,demo,,,4))
$(eval $(call FW_BOARD,mps2-an386,cortex-m4,firmware/boards/mps2.c,mps2.ld,320,240,demo,,,4))
$(eval $(call FW_BOARD,mps2-an500,cortex-m7,firmware/boards/mps2.c,mps2.ld,320,240,demo,,,4))
# 16 KB of RAM: polygons of at most 8 vertices keep the clipper's stack small
$(eval $(call FW_BOARD,microbit,cortex-m0,firmware/boards/microbit.c,microbit.ld,160,128,small,-DSHADE_MAX_POLY_VERTS=8,-pv8,4))
# make bench's reference sphere as firmware, on the an385: Cortex-M3 code, and Cortex-M0 code
# (Thumb-1 only, no 64-bit multiply or divide) on the same board for its RAM
$(eval $(call FW_BOARD,sphere-m3,cortex-m3,firmware/boards/mps2.c,mps2.ld,320,240,sphere))
$(eval $(call FW_BOARD,sphere-m0,cortex-m0,firmware/boards/mps2.c,mps2.ld,320,240,sphere))

# the lm3s6965evb: its own main (oled.c) drives the SSD0323 OLED QEMU emulates on SSI0, the
# demo scene at the OLED's 128x64
LM3S_SRC := firmware/startup.c firmware/oled.c firmware/boards/lm3s6965.c
$(FW_DIR)/lm3s6965evb/scene.c: build/scanshade
	@mkdir -p $(@D)
	build/scanshade scene2c demo --size 128x64 --name fw_scene --spin 12 -o $@
$(FW_DIR)/lm3s6965evb/scanshade.elf: $(LM3S_SRC) $(FW_DIR)/lm3s6965evb/scene.c firmware/link/lm3s6965.ld build/cortex-m3/libscanshade.a $(wildcard include/scanshade/*.h firmware/*.h)
	$(ARM_CC) $(FW_CFLAGS) -mcpu=cortex-m3 -DBOARD_NAME='"lm3s6965evb"' $(FW_LDFLAGS) -Tfirmware/link/lm3s6965.ld \
	  -Wl,-Map=$(@:.elf=.map) -o $@ $(LM3S_SRC) $(FW_DIR)/lm3s6965evb/scene.c -Lbuild/cortex-m3 -lscanshade -lc -lgcc
FW_ELFS += $(FW_DIR)/lm3s6965evb/scanshade.elf

.PHONY: firmware firmware-check
firmware: $(FW_ELFS)
	@arm-none-eabi-size $(filter %/scanshade.elf,$(FW_ELFS))

# integer-only, checked on the linked images: no soft-float helper may be in them
firmware-check: firmware
	@bad=$$(for e in $(FW_ELFS); do arm-none-eabi-nm $$e | grep -E ' __([a-z]+(sf|df)[a-z0-9]*|aeabi_[fd][a-z0-9]*)$$' | sed "s|^|$$e: |"; done); \
	if [ -n "$$bad" ]; then echo "firmware-check: soft-float helpers linked in:"; echo "$$bad"; exit 1; fi; \
	echo "firmware-check: no soft-float helpers in $(words $(FW_ELFS)) images"

# ---- benchmark ----------------------------------------------------------------------------
bench: deps $(OUT)/bench firmware $(OUT)/scanshade-display
	@command -v valgrind >/dev/null || { echo "bench: valgrind is needed (apt-get install valgrind)"; exit 1; }
	$(OUT)/bench

# ---- install: headers, the library, pkg-config, the programs -------------------------------
PREFIX  ?= /usr/local
DESTDIR ?=
.PHONY: install
install: check-host $(OUT)/libscanshade.a $(OUT)/$(SO_NAME) $(OUT)/scanshade $(OUT)/scanshade-display $(OUT)/scanshade-demo
	install -d $(DESTDIR)$(PREFIX)/include/scanshade $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/bin
	install -m 644 include/scanshade.h $(DESTDIR)$(PREFIX)/include/
	install -m 644 include/scanshade/*.h $(DESTDIR)$(PREFIX)/include/scanshade/
	install -m 644 $(OUT)/libscanshade.a $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(OUT)/$(SO_NAME) $(DESTDIR)$(PREFIX)/lib/
	ln -sf $(SO_NAME) $(DESTDIR)$(PREFIX)/lib/libscanshade.so.$(SO_MAJOR)
	ln -sf libscanshade.so.$(SO_MAJOR) $(DESTDIR)$(PREFIX)/lib/libscanshade.so
	install -m 755 $(OUT)/scanshade $(OUT)/scanshade-display $(OUT)/scanshade-demo $(DESTDIR)$(PREFIX)/bin/
	printf 'prefix=%s\nincludedir=$${prefix}/include\nlibdir=$${prefix}/lib\n\nName: scanshade\nDescription: %s\nVersion: %s\nCflags: -I$${includedir}\nLibs: -L$${libdir} -lscanshade\n' \
	  '$(PREFIX)' 'fixed-point scanline polygon shader (flat, Gouraud, Phong)' \
	  '$(VERSION)' \
	  > $(DESTDIR)$(PREFIX)/lib/pkgconfig/scanshade.pc

$(OUT)/src $(OUT)/host $(OUT)/tests $(OUT)/pic:
	mkdir -p $@

clean:
	rm -rf build out firmware/build
