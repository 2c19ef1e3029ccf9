# twophase — the few commands a user needs. Run from the repository root.
#
#   make run        the default scene: installs CGAL if missing, builds, runs, prints a summary
#   make test       the test suite (what CI runs); every property test draws its cases from one
#                   fixed seed (tests/common/proptest_seed.rs), so a run meets the same cases
#   make proptest-long  the property tests with a fresh random seed (printed; rerun a failure with
#                   PROPTEST_RNG_SEED=<seed> make proptest-long) and many more cases
#                   (PROPTEST_LONG_CASES, _DRAINAGE_CASES, _FORCES_CASES; ~1 min); a failing case
#                   is saved to the test's *.proptest-regressions, which every run replays first
#   make bench      Rust vs Yade timings, measured in the same run, printed as ratios (~25 min;
#                   DEM_BENCH_40K=0, DEM_BENCH_PACK=0, COUPLED_BENCH_40K=0 skip the 40k rows;
#                   SCALE_BENCH=0 skips the whole-command rows, SCALE_1M=0 their 1M runs,
#                   YADE_SCALE=1 adds Yade on the 320k and 1M tilings: ~30 min, ≥ 16 GB)
#   make match PACKING=FILE [STAGE=network|drainage|coupled] [PROFILE=yade]   run both codes on
#                   one packing at that stage, gate with twophase compare
#   make fuzz       the packing, scene and network readers fuzzed, 1e6 inputs each (FUZZ_CASES
#                   per generator, two generators per parser; ~200 s of CPU)
#   make quasi-static  the coupled n1000 drainage under each DEM equilibrium criterion against a
#                   tight reference and Yade's run, and the n5000 rows: the tables of
#                   docs/quasi-static.md (~70 min: the wall columns of its n1000 and n5000 tables
#                   add up to 15 and 52 min; the levers and density-scaling tables add ~6 min on
#                   the 2026-12-24 machine, 3.5x faster; --reuse in scripts/quasi_static.py keeps
#                   made runs)
#   make seed-40k   the seed's 40k-sphere test (scenes/seed-40k.toml), both profiles, coupled and
#                   rigid, beside the paper's figures: docs/seed-40k.md (~15 min)
#   make study      every knob's cost and error (twophase study): docs/speed-accuracy.md and the
#                   README's advice (~40 min; STUDY_QUICK=1: the n1000 drainage knobs, 1 min)
#   make reference  re-run Yade for every reference case (needs Yade)
#   make extremes   the extremes suite of issue 13 (rescaled, shifted, renumbered packings,
#                   lattices, wide PSDs, near-contacts, overlaps, degenerate packings; both
#                   profiles) and the 2000-sphere wide-PSD pack timings: writes docs/extremes.md
#                   (~2 min; EXTREMES_PACK_WIDE=0 skips the pack timings)
#   make body-radius the exact profile's body-radius definitions on n1000 and bench40k: the
#                   table of docs/exact-geometry.md (~1 min)

CARGO   ?= cargo
BIN     := target/release/twophase
RESULTS ?= results
PROFILE ?= yade
STAGE   ?= network
CASES   := loose30 n1000 n5000
FUZZ_CASES ?= 500000
PROPTEST_LONG_CASES          ?= 200000
PROPTEST_LONG_DRAINAGE_CASES ?= 50000
PROPTEST_LONG_FORCES_CASES   ?= 2000

.PHONY: run test proptest-long fuzz bench match reference deps deps-yade build clean-results study quasi-static extremes seed-40k body-radius

build: deps
	$(CARGO) build --release

# CGAL (header-only, with GMP and MPFR) and a TrueType font for the figures, from Debian, when missing.
deps:
	@if [ ! -f /usr/include/CGAL/Regular_triangulation_3.h ] || [ ! -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ]; then \
	  echo "installing CGAL (libcgal-dev libgmp-dev libmpfr-dev) and a font for the figures"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libcgal-dev libgmp-dev libmpfr-dev fonts-dejavu-core; \
	fi

# Yade 2023.02a from Debian, when it is missing (needed by match, reference, bench).
deps-yade:
	@if ! command -v yade >/dev/null 2>&1; then \
	  echo "installing Yade (Debian package yade)"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq yade; \
	fi

run: build
	$(BIN) run scenes/default.toml --out $(RESULTS)/default

test: deps
	$(CARGO) test --release

extremes: build
	python3 scripts/extremes.py --bin $(BIN) --work target/extremes --doc docs/extremes.md \
		$(if $(filter 0,$(EXTREMES_PACK_WIDE)),--no-pack-wide,)

body-radius: build
	python3 scripts/body_radius.py $(BIN) target/body-radius

# proptest reads PROPTEST_RNG_SEED and PROPTEST_CASES on top of the in-code configuration; the
# reject budget grows with the cases (prop_assume discards up to a third of the drainage cases).
proptest-long: deps
	@seed=$${PROPTEST_RNG_SEED:-$$(od -An -N8 -tu8 /dev/urandom | tr -d ' ')}; \
	echo "proptest-long: PROPTEST_RNG_SEED=$$seed"; \
	export PROPTEST_RNG_SEED=$$seed PROPTEST_MAX_GLOBAL_REJECTS=100000000; \
	PROPTEST_CASES=$(PROPTEST_LONG_CASES) $(CARGO) test --release --lib geometry && \
	PROPTEST_CASES=$(PROPTEST_LONG_CASES) $(CARGO) test --release --test kernel_properties && \
	PROPTEST_CASES=$(PROPTEST_LONG_DRAINAGE_CASES) $(CARGO) test --release --test drainage_oracle && \
	PROPTEST_CASES=$(PROPTEST_LONG_FORCES_CASES) $(CARGO) test --release --test forces_properties && \
	echo "proptest-long: passed with PROPTEST_RNG_SEED=$$seed"

# What every knob costs and loses (`twophase study`, one study per knob): docs/speed-accuracy.md
# and the README's advice. ~30 min; STUDY_QUICK=1 for the n1000 drainage knobs only,
# STUDY_40K_COUPLED=1 adds the 40k coupled check-interval study (~10 min more).
study: build
	BIN=$(BIN) scripts/speed_accuracy.sh target/study

# The packing, scene and generic-network readers fuzzed (tests/fuzz.rs): FUZZ_CASES inputs per
# generator, two generators per parser (arbitrary bytes; the format's own pieces), so 1e6
# inputs per parser by default (~200 s of CPU: 31 min wall on the shared 2-core machine at load
# ~10); `make test` runs 2000 per generator (~2.5 s).
fuzz: deps
	FUZZ_CASES=$(FUZZ_CASES) $(CARGO) test --release --test fuzz -- --nocapture

# Both codes on one packing at one stage (STAGE=network|drainage|coupled; the schedule PC_START,
# PC_STEP, PC_END and SURFACE_TENSION the same for both), then the agreement report: exit 1 if
# a gated tolerance fails (scripts/match.sh).
match: build deps-yade
	PACKING=$(PACKING) STAGE=$(STAGE) PROFILE=$(PROFILE) RESULTS=$(RESULTS) TOLERANCES=$(TOLERANCES) \
	  BIN=$(BIN) $(foreach v,PC_START PC_STEP PC_END SURFACE_TENSION FORCE_STEPS,$(if $($(v)),$(v)=$($(v)))) \
	  scripts/match.sh

reference: deps-yade
	for c in $(CASES); do SKIP_PACKING=1 yade-scripts/make_case.sh reference-data/$$c; done
	python3 yade-scripts/rerun_recorded.py $(foreach c,$(CASES),$(wildcard reference-data/$(c)/yade-forces*))
	for c in $(CASES); do python3 yade-scripts/forces_provenance.py reference-data/$$c; done
	@echo "The coupled references (reference-data/n1000/yade-coupled*, ~3 min per run) are re-made with:"
	@echo "  PACKING=reference-data/n1000/packing.txt OUT=reference-data/n1000/yade-coupled yade -x -n yade-scripts/drainage_dem.py"
	@echo "  and PERTURB=<p> for yade-coupled-perturbed (1e-12) and yade-coupled-scatter/perturb<p>; see provenance [coupled]."

bench: build deps-yade
	@mkdir -p target/bench
	PACKING=reference-data/n5000/packing.txt OUT=target/bench/yade-n5000.json yade -x -n yade-scripts/bench_yade.py
	PACKING=reference-data/bench40k/packing.txt OUT=target/bench/yade-bench40k.json yade -x -n yade-scripts/bench_yade.py
	PACKING=reference-data/n1000/packing.txt OUT=target/bench/yade-dem-n1000.json yade -x -n yade-scripts/dem_bench.py
	PACKING=reference-data/n5000/packing.txt OUT=target/bench/yade-dem-n5000.json yade -x -n yade-scripts/dem_bench.py
	PACKING=reference-data/n1000/packing.txt OUT=target/bench/yade-coupled-n1000 FORCE_STEPS=none yade -x -n yade-scripts/drainage_dem.py
	DEM_BENCH_40K=$${DEM_BENCH_40K:-1} DEM_BENCH_PACK=$${DEM_BENCH_PACK:-1} $(CARGO) bench --bench network --bench drainage --bench io --bench dem --bench forces --bench coupled
	if [ "$${YADE_SCALE:-0}" != 0 ]; then \
	  python3 scripts/tile_packing.py reference-data/bench40k/packing.txt target/bench/tiled320k.txt 2 2 2; \
	  python3 scripts/tile_packing.py reference-data/bench40k/packing.txt target/bench/tiled1m.txt 3 3 3; \
	  STACK=unlimited scripts/yade_scale.sh target/bench/tiled320k.txt target/bench/yade-320k 2700 12; \
	  STACK=unlimited RSS_KILL_GB=21 scripts/yade_scale.sh target/bench/tiled1m.txt target/bench/yade-1m 4800 0; \
	fi
	if [ "$${SCALE_BENCH:-1}" != 0 ]; then scripts/bench_scale.sh $(BIN); fi
	if [ "$${STUDY_BENCH:-1}" != 0 ]; then scripts/bench_study.sh $(BIN); fi
	python3 scripts/bench_report.py target/bench target/criterion

LEVERS := tight2 converged conv-step conv-step-x converged-x conv-t0.5-x conv-t1-x conv-step-dt1 \
  converged-dt1 converged-x-dt1 conv-t0.2-w1-damping0.2 conv-t0.2-w1-damping0.7 \
  conv-t0.2-w1-density-scaling converged-ds conv-ds-t0.25 conv-ds-t0.3 conv-ds-t0.5-x

DS_ROWS := tight2 tight2-ds conv-t0.2-w1-density-scaling converged-ds conv-ds-t0.25 conv-ds-t0.3 \
  conv-ds-t0.5-x

quasi-static: build
	python3 scripts/quasi_static.py --bin $(BIN) --out target/quasi-static --doc docs/quasi-static.md
	python3 scripts/quasi_static.py --bin $(BIN) --out target/quasi-static-n5000 --doc docs/quasi-static.md \
	  --packing reference-data/n5000/packing.txt --tag n5000 \
	  --only tight tight2 tight2-perturbed yade-protocol fixed-100 converged conv-step conv-t0.3-w2 conv-t0.5-w2 \
	  conv-step-start3 conv-step-start6 conv-step-start3-c1000 converged-start3 yade-profile conv-yade-profile
	# the same runs against the second tight reference (docs/quasi-static.md, "How far apart ...")
	python3 scripts/quasi_static.py --bin $(BIN) --out target/quasi-static --doc docs/quasi-static.md \
	  --reuse --tag n1000-tight2 --tight tight2 \
	  --only tight tight2-perturbed yade-protocol fixed-100 converged conv-step conv-t0.3-w2 conv-t0.5-w2 \
	  conv-step-start3 converged-start3
	python3 scripts/quasi_static.py --bin $(BIN) --out target/quasi-static-n5000 --doc docs/quasi-static.md \
	  --reuse --packing reference-data/n5000/packing.txt --tag n5000-tight2 --tight tight2 \
	  --only tight tight2-perturbed yade-protocol fixed-100 converged conv-step conv-t0.3-w2 conv-t0.5-w2 \
	  conv-step-start3 converged-start3
	# more levers against tight2: the tail extrapolated, the time step, damping, density scaling
	python3 scripts/quasi_static.py --bin $(BIN) --out target/quasi-static --doc docs/quasi-static.md \
	  --reuse --tag n1000-levers --tight tight2 --only $(LEVERS)
	python3 scripts/quasi_static.py --bin $(BIN) --out target/quasi-static-n5000 --doc docs/quasi-static.md \
	  --reuse --packing reference-data/n5000/packing.txt --tag n5000-levers --tight tight2 --only $(LEVERS)
	python3 scripts/quasi_static.py --bin $(BIN) --out target/quasi-static-n5000 --doc docs/quasi-static.md \
	  --reuse --packing reference-data/n5000/packing.txt --tag n5000-ds --tight tight2-ds --only $(DS_ROWS)
	python3 scripts/response_times.py target/quasi-static/converged target/quasi-static/conv-step \
	  target/quasi-static-n5000/converged target/quasi-static-n5000/conv-step \
	  target/quasi-static-bench40k/converged target/quasi-static-bench40k/conv-step \
	  target/quasi-static-bench40k/conv-step-dt1 target/quasi-static-bench40k/conv-t0.2-w1-density-scaling \
	  target/quasi-static-bench40k/conv-ds-t0.25 --doc docs/quasi-static.md

# the seed's own test (docs/seed-40k.md): scenes/seed-40k.toml, both profiles, coupled and rigid
seed-40k: build
	TWOPHASE_COMMIT=$$(git describe --always --dirty) python3 scripts/seed_40k.py --bin $(BIN) \
	  --out target/seed-40k --doc docs/seed-40k.md

clean-results:
	rm -rf $(RESULTS)
