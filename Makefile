# The two commands of the README, and the steps they are made of.
MAKEFLAGS += --no-print-directory
BUILD ?= build
JOBS ?= $(shell nproc)
DEEPIMAGE := $(BUILD)/apps/deepimage/deepimage
DEMO_SCENE ?= atrium
DEMO_VIEW ?= v1
DEMO_SIZE ?= 1920x1080

.PHONY: all setup configure build demo test clean

all: build

setup:
	@bash scripts/install-deps.sh

configure: setup
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release > $(BUILD).configure.log 2>&1 \
		|| (cat $(BUILD).configure.log; exit 1)

build: configure
	@cmake --build $(BUILD) -j$(JOBS)

# The atrium needs the Sponza data set; without it the demo says so and renders the procedural
# power plant instead.
demo: build
	@mkdir -p out
	@if $(DEEPIMAGE) render --scene $(DEMO_SCENE) --view $(DEMO_VIEW) --size $(DEMO_SIZE) \
			-o out/demo.png --stats; then :; \
	else echo "demo: $(DEMO_SCENE) could not be rendered (see above); rendering powerplant v3"; \
		$(DEEPIMAGE) render --scene powerplant --view v3 --size $(DEMO_SIZE) -o out/demo.png --stats; \
	fi
	@echo "demo: to fly through it in a window (where a display is present; docs/VIEWER.md):"
	@echo "  $(DEEPIMAGE) view --scene $(DEMO_SCENE) --view $(DEMO_VIEW)"

# ctest, then how many tests skipped and why; with CI=true, a skip for anything but missing
# hardware (AVX2/AVX-512, a GPU) fails.
test: build
	@bash scripts/ctest-summary.sh $(BUILD) $(JOBS)

clean:
	rm -rf $(BUILD) $(BUILD).configure.log out
