# The two commands of the README. Everything else is plumbing for them.
#   make run   — install missing packages, build Release, render the built-in Cornell box
#   make test  — install missing packages, build, run the whole CTest suite
BUILD ?= build
JOBS ?= $(shell nproc)
SPP ?= 64
PREFIX ?= /usr/local

.PHONY: run test build install deps bench bench-budget bench-cycles bench-load study study-presets study-samplers study-lights gallery clean format

deps:
	@bash scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

run: build
	@mkdir -p out
	@$(BUILD)/strata render cornell-box --integrator mis --spp $(SPP) -o out/cornell-box.exr -o out/cornell-box.png

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The binary, the scripts it runs and the docs under $(PREFIX) (bin/, share/strata/, share/doc/).
install: build
	@cmake --install $(BUILD) --prefix $(PREFIX)

bench: build
	@$(BUILD)/bench/strata_bench --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true $(BENCH_ARGS)

# strata against Blender Cycles 3.4 on the Cornell box at equal settings (installs blender).
bench-cycles: build
	@BUILD=$(BUILD) bash bench/cycles-vs-strata.sh

# The four presets on the Cornell box and veach-mis with `strata study`: out/study/*/report.md.
study: build
	@mkdir -p out/study
	@for scene in cornell-box veach-mis; do \
	  $(BUILD)/strata study $$scene --vary integrator=reference,bsdf,nee,mis --spp 1,4,16,64 -o out/study/$$scene || exit 1; \
	done

# The README's preset tables (equal spp 16 and equal time 10 s, per plate on veach-mis).
study-presets: build
	@mkdir -p out/presets && $(BUILD)/bench/strata_study out/presets | tee out/presets/study.md

gallery: build
	@BUILD=$(BUILD) bash scripts/gallery.sh

study-samplers: build
	@mkdir -p out/samplers && $(BUILD)/bench/strata_study_samplers out/samplers | tee out/samplers/samplers.md
	@/usr/bin/python3 scripts/plot-samplers.py out/samplers/samplers.csv docs/images/samplers-convergence.png

study-lights: build
	@mkdir -p out/lights && $(BUILD)/bench/strata_study_lights out/lights | tee out/lights/lights.md
	@/usr/bin/python3 scripts/plot-lights.py out/lights/veach.csv docs/images/veach-plates-selectors.png

# Issue 12's load benchmark: generated OBJs of 1M and 10M triangles, process start to the first
# sample (median of 5) and resident bytes a triangle (bench/load-bench.sh; about 2 minutes).
bench-load: build
	@BUILD=$(BUILD) bash bench/load-bench.sh

# Issue 23's budget table: --time-budget 1, 4, 20 s at 128² and 512², requested against wall
# time, and start-up and first-sample time (bench/budget-bench.sh; about 3 minutes, twice that
# with BEFORE=path/to/another/strata).
bench-budget: build
	@BUILD=$(BUILD) bash bench/budget-bench.sh

format:
	@clang-format -i $$(git ls-files '*.cpp' '*.h')

clean:
	@rm -rf $(BUILD) out
