#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
## @file The detector as the pipeline on a CPU (docs/pipeline.md, "Detecting ahead"): a model with
## YOLOv8s's layers and random weights at 1920 px input (make_yolov8s_onnx.py, written into the
## build folder, never committed), a short synthetic 4K flight (geotrack synth), then in one run
## of geotrack_detector_first_bench: raw forward() vs OnnxYoloDetector::detect (the backend's
## own cost), the detector alone over the frames vs the whole extract with the detection thread
## ahead (detect_ahead 1) and without (0); then the same with a Python detector
## (python_detector_bench.py: PyTorch when python3-torch is installed, else NumPy).
## Usage: benchmarks/detection/detector_first.sh [BUILD_DIR=build] [FRAMES=4] [THREADS=all cores]
## BUILD_DIR must be configured with -DGEOTRACK_BUILD_BENCHMARKS=ON (it builds the two targets).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
frames="${2:-4}"
threads="${3:-$(nproc)}"
out="$build/bench/detector_first"
mkdir -p "$out"
source "$root/scripts/build-env.sh"
cmake --build "$build" -j "${GEOTRACK_JOBS:-2}" --target geotrack_cli geotrack_detector_first_bench
flight="$out/flight_4k"
if [[ ! -f $flight/synth.json ]]; then
  # a few frames more than used: the video's first FRAMES frames are measured
  "$build/bin/geotrack" -q synth --scene "$root/examples/data/00003.jpg" --out "$flight" \
    --seconds "$(/usr/bin/python3 -c "print(($frames + 2) / 29.97)")" --size 3840x2160 --seed 3
fi
model="$out/yolov8s_random_1920.onnx"
[[ -f $model ]] || /usr/bin/python3 "$root/benchmarks/detection/make_yolov8s_onnx.py" "$model" --imgsz 1920 \
  --calibration-video "$flight/video.mp4"
echo "== C++: ONNX backend vs raw forward, detector alone vs extract ($frames frames, $threads threads)"
GEOTRACK_BENCH_MODEL="$model" GEOTRACK_BENCH_VIDEO="$flight/video.mp4" GEOTRACK_BENCH_FRAMES="$frames" \
  GEOTRACK_BENCH_THREADS="$threads" "$build/benchmarks/geotrack_detector_first_bench" \
  --benchmark_out="$out/detector_first_bench.json" --benchmark_out_format=json
echo "== Python detector: alone vs geotrack.extract ($frames frames, $threads threads)"
PYTHONPATH="$build/python${PYTHONPATH:+:$PYTHONPATH}" /usr/bin/python3 "$root/benchmarks/detection/python_detector_bench.py" \
  "$flight/video.mp4" --frames "$frames" --threads "$threads" --json "$out/python_detector_bench.json"
