#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Builds a tiny YOLOv8-layout ONNX model with known outputs for tests/detection/onnx_yolo_test.cpp.

Usage: make_yolo_onnx.py OUT.onnx INPUT_SIZE
Input `images` [1, 3, S, S]; output [1, 7, 10] = 4 box rows (cx, cy, w, h in input px) + 3 class
scores. Anchor 0 has a constant box and, as class scores, the per-channel means of the input (so a
test can check the RGB order, the 1/255 scaling and the letterbox padding); anchors 1..9 are
constants (see ANCHORS). Needs Debian's python3-onnx and python3-numpy.
"""
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

ANCHORS = [  # cx, cy, w, h, s0, s1, s2
    (20, 30, 10, 8, 0.9, 0.1, 0.05),
    (21, 30, 10, 8, 0.1, 0.8, 0.0),
    (50, 40, 6, 6, 0.2, 0.0, 0.3),
    (10, 20, 4, 4, 0.25, 0.0, 0.0),
    (40, 20, 8, 8, 0.0, 0.0, 0.24),
    (62, 47, 8, 8, 0.6, 0.0, 0.0),
    (30, 25, 5, 5, 0.5, 0.0, 0.0),
    (0, 0, 0, 0, 0.0, 0.0, 0.0),
    (0, 0, 0, 0, 0.0, 0.0, 0.0),
]
ANCHOR0_BOX = (5, 40, 4, 4)


def main():
    out_path, size = sys.argv[1], int(sys.argv[2])
    rest = np.array(ANCHORS, dtype=np.float32).T.reshape(1, 7, len(ANCHORS))
    box0 = np.array(ANCHOR0_BOX, dtype=np.float32).reshape(1, 4, 1)
    inits = [
        numpy_helper.from_array(rest, "rest"),
        numpy_helper.from_array(box0, "box0"),
        numpy_helper.from_array(np.array([1, 3, 1], dtype=np.int64), "shape3"),
    ]
    nodes = [
        helper.make_node("GlobalAveragePool", ["images"], ["gap"]),
        helper.make_node("Reshape", ["gap", "shape3"], ["means"]),
        helper.make_node("Concat", ["box0", "means"], ["anchor0"], axis=1),
        helper.make_node("Concat", ["anchor0", "rest"], ["output0"], axis=2),
    ]
    graph = helper.make_graph(
        nodes, "tiny_yolov8",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, size, size])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, 7, 1 + len(ANCHORS)])],
        initializer=inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 11)])
    model.ir_version = 6
    onnx.checker.check_model(model)
    onnx.save(model, out_path)


if __name__ == "__main__":
    main()
