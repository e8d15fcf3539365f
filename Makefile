# scanshade - make, make demo, make test, make bench, make deps, make clean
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

PKG_CFLAGS = $(shell pkg-config --cflags cmocka libserialport 2>/dev/null)
STB_LIBS   = -lstb
HOST_LIBS  = $(STB_LIBS) $(shell pkg-config --libs libserialport 2>/dev/null) -lm
TEST_LIBS  = $(shell pkg-config --libs cmocka 2>/dev/null) $(HOST_LIBS)

LIB_SRC  := $(wildcard src/*.c)
HOST_LIB_SRC := host/shapes.c host/scene.c host/image.c host/faults.c host/link.c host/ref.c host/obj.c host/font.c
TEST_SUPPORT := tests/frame_util.c
TESTS    := $(patsubst tests/%.c,%,$(filter-out $(TEST_SUPPORT),$(wildcard tests/test_*.c)))

LIB_OBJ  = $(patsubst src/%.c,$(OUT)/src/%.o,$(LIB_SRC))
HOST_OBJ = $(patsubst host/%.c,$(OUT)/host/%.o,$(HOST_LIB_SRC))
TEST_OBJ = $(patsubst tests/%.c,$(OUT)/tests/%.o,$(TEST_SUPPORT))

# keep the objects make would call intermediate
.SECONDARY:

.PHONY: all deps demo test test-plain test-san bench clean
all: deps $(OUT)/libscanshade.a $(OUT)/scanshade-demo $(OUT)/scanshade-display $(OUT)/scanshade

# ---- dependencies: Debian packages, installed when missing --------------------------------
DEB_FOR_cmocka := libcmocka-dev
DEB_FOR_libserialport := libserialport-dev
DEB_FOR_stb := libstb-dev
deps:
	@missing=""; \
	command -v pkg-config >/dev/null 2>&1 || missing="pkg-config"; \
	for pc in cmocka libserialport stb; do \
	  pkg-config --exists $$pc 2>/dev/null || case $$pc in \
	    cmocka) missing="$$missing $(DEB_FOR_cmocka)";; \
	    libserialport) missing="$$missing $(DEB_FOR_libserialport)";; \
	    stb) missing="$$missing $(DEB_FOR_stb)";; esac; \
	done; \
	if [ -n "$$missing" ]; then \
	  if command -v apt-get >/dev/null 2>&1; then \
	    if [ "$$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi; \
	    echo "deps: installing$$missing with apt-get"; \
	    $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing \
	      || { echo "deps: apt-get failed; install these packages:$$missing" >&2; exit 1; }; \
	  else \
	    echo "deps: missing$$missing; this is not a Debian/Ubuntu system, please install the" >&2; \
	    echo "deps: equivalents of: libcmocka-dev libserialport-dev libstb-dev pkg-config" >&2; \
	    exit 1; \
	  fi; \
	fi

# ---- library ------------------------------------------------------------------------------
$(OUT)/src/%.o: src/%.c $(wildcard include/scanshade/*.h) | $(OUT)/src
	$(CC) $(CPPFLAGS) $(WARN) $(CFLAGS) $(SRC_ONLY) -c -o $@ $<

$(OUT)/libscanshade.a: $(LIB_OBJ)
	$(AR) rcs $@ $^

# ---- host ---------------------------------------------------------------------------------
$(OUT)/host/%.o: host/%.c $(wildcard include/scanshade/*.h host/*.h) | $(OUT)/host
	$(CC) $(CPPFLAGS) -Ihost $(WARN) -Wno-format-truncation $(CFLAGS) $(PKG_CFLAGS) -c -o $@ $<

$(OUT)/scanshade-demo: $(OUT)/host/demo.o $(HOST_OBJ) $(OUT)/libscanshade.a
	$(CC) $(CFLAGS) -o $@ $^ $(HOST_LIBS)

$(OUT)/scanshade-display: $(OUT)/host/display.o $(HOST_OBJ) $(OUT)/libscanshade.a
	$(CC) $(CFLAGS) -o $@ $^ $(HOST_LIBS)

$(OUT)/scanshade: $(OUT)/host/cli.o $(OUT)/host/model.o $(HOST_OBJ) $(OUT)/libscanshade.a
	$(CC) $(CFLAGS) -o $@ $^ $(HOST_LIBS)

$(OUT)/bench: $(OUT)/host/bench.o $(HOST_OBJ) $(OUT)/libscanshade.a
	$(CC) $(CFLAGS) -o $@ $^ $(HOST_LIBS)

demo: deps $(OUT)/scanshade-demo
	$(OUT)/scanshade-demo out

# ---- tests --------------------------------------------------------------------------------
$(OUT)/tests/%.o: tests/%.c $(wildcard include/scanshade/*.h host/*.h tests/*.h) | $(OUT)/tests
	$(CC) $(CPPFLAGS) -Ihost -Itests -Isrc $(WARN) -Wno-missing-prototypes $(CFLAGS) $(PKG_CFLAGS) -c -o $@ $<

$(OUT)/tests/test_%: $(OUT)/tests/test_%.o $(TEST_OBJ) $(HOST_OBJ) $(OUT)/libscanshade.a
	$(CC) $(CFLAGS) -o $@ $^ $(TEST_LIBS)

# the libserialport-over-pty shim (tests only); built without sanitizers, as it is preloaded
$(OUT)/tests/libspshim.so: tests/sp_shim.c | $(OUT)/tests
	$(CC) -O2 -fPIC -shared -Wall -o $@ $< -ldl

test-plain: $(addprefix $(OUT)/tests/,$(TESTS)) $(OUT)/tests/libspshim.so $(OUT)/scanshade $(OUT)/scanshade-display
	@set -e; for t in $(TESTS); do echo "== $$t"; SCANSHADE_BIN=$(OUT)/scanshade $(OUT)/tests/$$t; done

SAN_FLAGS := -O1 -g -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
test-san:
	$(MAKE) --no-print-directory OUT=build/san CFLAGS="$(SAN_FLAGS)" test-plain

test: deps
	$(MAKE) --no-print-directory test-plain
	$(MAKE) --no-print-directory test-san
	@echo "make test: all suites passed (plain and ASan+UBSan)"

# ---- benchmark ----------------------------------------------------------------------------
bench: deps $(OUT)/bench
	@command -v valgrind >/dev/null || { echo "bench: valgrind is needed (apt-get install valgrind)"; exit 1; }
	$(OUT)/bench

$(OUT)/src $(OUT)/host $(OUT)/tests:
	mkdir -p $@

clean:
	rm -rf build out
