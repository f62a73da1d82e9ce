#!/usr/bin/env bash
# One-time set-up after cloning: Rust dependencies, the release build, and the Python venv
# (.venv, pinned packages of tests/peers/requirements.txt) that the tests use as stand-in
# peers, and the native Cyclone DDS / Fast DDS peers (launch_scripts/build_peers.sh, from
# Debian's cyclonedds-dev, cyclonedds-tools, libfastrtps-dev and fastddsgen). Needs crates.io
# and PyPI; everything afterwards runs offline.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fetch --locked
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/pip install -q --disable-pip-version-check -r tests/peers/requirements.txt
cargo build --release --locked --offline -j2 --all-targets
# The Cyclone DDS C and Fast DDS peers of the interop tests (Debian packages: see .ci/run).
launch_scripts/build_peers.sh
echo "set-up done: run the tests with launch_scripts/isolated cargo test --release --locked --offline"
