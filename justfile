# rrt-control tasks. `just --list` shows them.

# The comparison: planners against the references, report + .rrd under reports/<problem>/.
compare problem="oscillator" *args="":
    cargo run --release -- compare {{problem}} {{args}}

# Open the comparison's recording in the Rerun viewer (pip install rerun-sdk==0.36.3).
view problem="oscillator":
    @command -v rerun >/dev/null || { echo "just view: no rerun on PATH (pip install rerun-sdk==0.36.3)" >&2; exit 127; }
    @test -f reports/{{problem}}/{{problem}}.rrd || { echo "just view: no reports/{{problem}}/{{problem}}.rrd (run: just compare {{problem}})" >&2; exit 2; }
    rerun reports/{{problem}}/{{problem}}.rrd

# One plan.
run problem="oscillator" *args="":
    cargo run --release -- run {{problem}} {{args}}

# A named experiment of a problem file.
experiment problem="oscillator" name="random_starts" *args="":
    cargo run --release -- experiment {{problem}} {{name}} {{args}}

# The test suite (what CI runs, less the viewer check).
test:
    cargo test --workspace

# Lints as CI runs them.
lint:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets -- -D warnings

# Criterion benchmarks of planners and references.
bench:
    cargo bench -p planners -p reference

# scripts/bench.sh: the benchmarks, then README.md's and BENCHMARKS.md's tables.
bench-table *args="":
    scripts/bench.sh {{args}}

# bench/ompl/run.sh: OMPL's control::RRT and SST against ours in one run (time ratios).
bench-ompl rounds="3" *args="":
    bench/ompl/run.sh {{rounds}} {{args}}

# The book (docs/, mdBook 0.4.52: cargo install mdbook --version 0.4.52): build it into
# docs/book and run its runnable blocks against the release binary, as CI does.
book:
    mdbook build docs
    cargo build --release
    python3 scripts/run_doc_blocks.py --bin {{env_var_or_default("CARGO_TARGET_DIR", "target")}}/release/rrt-control
