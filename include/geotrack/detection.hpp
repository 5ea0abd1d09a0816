// SPDX-License-Identifier: MIT
/// @file Umbrella header of the detection stage: ObjectDetector concept, NMS, letterbox, replay and
/// ONNX (OpenCV DNN) backends.
#pragma once

#include "geotrack/detection/concepts.hpp"
#include "geotrack/detection/letterbox.hpp"
#include "geotrack/detection/nms.hpp"
#include "geotrack/detection/onnx_yolo.hpp"
#include "geotrack/detection/replay.hpp"
