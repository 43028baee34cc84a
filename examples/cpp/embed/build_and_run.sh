#!/usr/bin/env bash
# Installs kinfilter's C++ library under a prefix of the user's own, builds the four embedding
# examples against the installed package (as firmware would: no Python), and runs them. The
# README's "Using it from C++" shows these same lines; tests/python/test_cpp_examples.py runs
# this script.
#   examples/cpp/embed/build_and_run.sh [PREFIX [BUILD]]
# PREFIX: where to install (default ~/.local); BUILD: where to build (default build/release).
# embed_performer filters the KERAAL CTK trial: $KINFILTER_DATA must hold keraal/ (kinfilter data).
set -euo pipefail
cd "$(dirname "$0")/../../.."
prefix=${1:-$HOME/.local} build=${2:-build/release}
cmake -S . -B "$build/kinfilter" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$prefix"
cmake --build "$build/kinfilter" -j 2 && cmake --install "$build/kinfilter"
cmake -S examples/cpp/embed -B "$build/embed" -DCMAKE_PREFIX_PATH="$prefix"
cmake --build "$build/embed" -j 2
"$build/embed/embed_filter"
"$build/embed/embed_multi_bodies"
"$build/embed/embed_performer" tests/data/performer/performer.toml \
  "${KINFILTER_DATA:?the recordings folder (kinfilter data)}/keraal/G3-Kinect-CTK-P1T1-Unknown-C-0.txt"
# Without OpenNI2 (or a camera) it says so and exits 1: that is the example working.
"$build/embed/embed_capture" || test $? -eq 1
