#!/usr/bin/env bash
# Runs every check and test of CLPT Lab: format, lints (native and wasm32),
# native unit/integration/UI tests, the release web build with its size,
# and the headless-browser tests. `.ci/run` calls exactly this.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export PATH="$PWD/scripts/node/node_modules/.bin:$HOME/.cargo/bin:$PATH"
# Each step also says how much disk the build holds and how much is left: a CI disk can be small.
step() {
  echo; echo "==== $* ($(date -u +%H:%M:%S); target/ $(du -sh target 2>/dev/null | cut -f1 || echo 0), $(df -h . | awk 'NR==2 {print $4}') free)"
}
# A clean clone builds once: incremental caches (~1.7 GB) only cost disk there.
if [ "${CI-}" = true ]; then export CARGO_INCREMENTAL=0; fi

step "tools"
scripts/setup-tools.sh --browser
rustup component list --installed | grep -q '^rustfmt' || rustup component add rustfmt
rustup component list --installed | grep -q '^clippy' || rustup component add clippy

step "cargo fmt --check"
cargo fmt --all --check

step "clippy (native, all targets)"
cargo clippy --workspace --all-targets -- -D warnings

step "clippy (wasm32)"
# The app as the browser builds it (no NetCDF reader: crates/clpt_readers is the second module), then the libraries.
cargo clippy -p clpt_lab --target wasm32-unknown-unknown -- -D warnings
cargo clippy -p clpt_engine -p clpt_ocean -p clpt_glider -p clpt_readers --target wasm32-unknown-unknown -- -D warnings

step "cargo test (native: engine, CLI, UI)"
# The kernels this kind of machine has (x86_64 with AVX2): a missing one fails the ensemble tests.
if [ "$(uname -m)" = x86_64 ]; then export CLPT_EXPECT_SIMD="${CLPT_EXPECT_SIMD-avx2}"; fi
cargo test --workspace

step "Python package: the wheel (maturin) into a venv, pytest, the example"
# The venv is made once (packages from PyPI) and reused; the wheel is rebuilt each run.
py="$PWD/target/py-clpt"
[ -x "$py/bin/python" ] || python3 -m venv "$py"
"$py/bin/python" -c "import maturin, numpy, xarray, dask, distributed, pytest, netCDF4" 2>/dev/null \
  || "$py/bin/pip" install --quiet --disable-pip-version-check maturin numpy xarray "dask[array]" distributed pytest netCDF4
py_start=$(date +%s)
# maturin (the build backend) runs from the venv's bin.
PATH="$py/bin:$PATH" "$py/bin/pip" install --quiet --disable-pip-version-check --no-build-isolation --no-deps --force-reinstall .
echo "wheel built and installed in $(( $(date +%s) - py_start )) s"
CLPT_BIN="$PWD/target/debug/clpt" "$py/bin/python" -m pytest -q -p no:cacheprovider python/tests
"$py/bin/python" examples/predictability_study.py --cells 48x48
echo "Python step: $(( $(date +%s) - py_start )) s"

step "fuzz every parser (bounded: 10 s per target)"
scripts/fuzz.sh 10

step "web build (trunk, release)"
trunk build --release
scripts/wasm-size.sh

step "the drag bench's 100 MB model file (a Python venv with netCDF4 from PyPI; made once)"
bench_nc="$PWD/target/bench/bench-360h.nc"
if [ ! -s "$bench_nc" ]; then
  [ -x target/py-bench/bin/python ] || python3 -m venv target/py-bench
  target/py-bench/bin/python -c "import netCDF4, numpy" 2>/dev/null \
    || target/py-bench/bin/pip install --quiet --disable-pip-version-check netCDF4 numpy
  mkdir -p target/bench
  target/py-bench/bin/python crates/clpt_ocean/scripts/make_bench_file.py "$bench_nc.part" 360
  mv "$bench_nc.part" "$bench_nc"
fi
export CLPT_BENCH_NC="$bench_nc"

step "browser tests (headless Chromium)"
node --test tests/browser/
step "done"
