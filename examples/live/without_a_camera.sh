#!/usr/bin/env bash
# kinfilter live with no camera: OpenNI2 with the project's test device driver, which serves a real
# photograph of a person (scikit-image's astronaut, NASA, public domain) with a depth map made for
# it at 30 fps, through MediaPipe Pose and the filter, into a file of filtered poses. Needs the
# Debian OpenNI2 packages (libopenni2-dev), cmake, and kinfilter with its mediapipe extra and
# scikit-image (pip install 'kinfilter[mediapipe]' scikit-image; `make install` has them).
#   examples/live/without_a_camera.sh [BUILD [FRAMES]]
# BUILD: where the driver, the scene and the take go (default build/live); FRAMES: the take's length.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/live} frames=${2:-150}
cmake -S tests/drivers -B "$build/drivers" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build/drivers" -j 2
python tests/python/astronaut_scene.py "$build/scene"
openni2=$build/drivers/openni2/libOpenNI2.so.0  # OpenNI2 with the test driver beside it
camera="kinfilter-test://astronaut?color_file=$build/scene/astronaut.ppm&depth_file=$build/scene/astronaut_depth.pgm"
# The device streams until stopped: record a take of it, then filter the take live (as it was
# recorded); `kinfilter live "$camera" --openni2 "$openni2" --view` streams it until Ctrl-C.
kinfilter capture record "$camera" "$build/take.oni" --frames "$frames" --openni2 "$openni2"
kinfilter live "$build/take.oni" --openni2 "$openni2" --out "$build/poses.csv"
