#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Writes an ONNX model with YOLOv8s's layers and random weights, for the detection benchmarks.

Usage: make_yolov8s_onnx.py OUT.onnx [--imgsz 1920] [--classes 80] [--candidates 150] [--seed 0]
                            [--calibration-video VIDEO]

The graph is YOLOv8s's (width 0.5, depth 0.33; ultralytics' yolov8.yaml) with the batch-norms
folded into the convolutions: Conv(3x3, s2) + SiLU stem, C2f stages with bottlenecks, SPPF, the
PAN neck (nearest upsampling, concatenations), and the decoupled head per stride 8/16/32 (box
branch 64 = 4 x 16 DFL bins, class branch), then what `model.export(format="onnx")` appends: the
DFL softmax-expectation, dist2bbox and the sigmoid of the class scores. Output `output0`
[1, 4 + classes, anchors]: cx, cy, w, h in input pixels and class scores, as
geotrack::detection::decode_yolov8 reads it. About 11.2 M parameters with 80 classes (YOLOv8s:
11.17 M). Opset 11, read by OpenCV 4.6's DNN importer.

The weights are random (He-scaled, seeded). The DFL bins are biased toward short distances, so
boxes are vehicle-sized (about 3 strides). The class head's bias is chosen so that about
`--candidates` anchors score above 0.25 on the first frame of `--calibration-video` (the
benchmark's flight; default a synthetic ground image), letterboxed as OnnxYoloDetector does;
calibrated with OpenCV DNN when python3-opencv is installed, else a fixed bias. The anchors above
the threshold are spread over the frame, so NMS (IoU 0.7) keeps most of them: a YOLOv8s's tens to
a few hundred boxes per frame.
Needs Debian's python3-onnx and python3-numpy. Generated at benchmark time, never committed.
"""
import argparse

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper


class Graph:
    def __init__(self, seed):
        self.rng = np.random.default_rng(seed)
        self.nodes, self.inits, self.n = [], [], 0
        self.params = 0

    def name(self, base):
        self.n += 1
        return f"{base}_{self.n}"

    def const(self, array, base="c"):
        n = self.name(base)
        self.inits.append(numpy_helper.from_array(np.asarray(array), n))
        return n

    def node(self, op, inputs, outputs=1, **attrs):
        outs = [self.name(op.lower()) for _ in range(outputs)]
        self.nodes.append(helper.make_node(op, inputs, outs, **attrs))
        return outs[0] if outputs == 1 else outs

    def conv(self, x, c1, c2, k=1, s=1, act=True, w_scale=1.0, bias=None):
        """Conv + folded BN (+ SiLU)."""
        w = self.rng.standard_normal((c2, c1, k, k)).astype(np.float32) * np.float32(w_scale * np.sqrt(2.0 / (c1 * k * k)))
        b = np.zeros(c2, np.float32) if bias is None else np.asarray(bias, np.float32)
        self.params += w.size + b.size
        y = self.node("Conv", [x, self.const(w, "w"), self.const(b, "b")], kernel_shape=[k, k], strides=[s, s],
                      pads=[k // 2] * 4)
        return self.node("Mul", [y, self.node("Sigmoid", [y])]) if act else y

    def c2f(self, x, c1, c2, n, shortcut):
        c = c2 // 2
        y = self.conv(x, c1, 2 * c, 1)
        a, b = self.node("Split", [y], outputs=2, axis=1, split=[c, c])
        ys = [a, b]
        for _ in range(n):
            t = self.conv(self.conv(ys[-1], c, c, 3), c, c, 3)
            ys.append(self.node("Add", [ys[-1], t]) if shortcut else t)
        return self.conv(self.node("Concat", ys, axis=1), (2 + n) * c, c2, 1)

    def sppf(self, x, c1, c2):
        c = c1 // 2
        y = [self.conv(x, c1, c, 1)]
        for _ in range(3):
            y.append(self.node("MaxPool", [y[-1]], kernel_shape=[5, 5], strides=[1, 1], pads=[2, 2, 2, 2]))
        return self.conv(self.node("Concat", y, axis=1), 4 * c, c2, 1)

    def up(self, x):
        return self.node("Resize", [x, self.const(np.zeros(0, np.float32), "roi"),
                                    self.const(np.array([1, 1, 2, 2], np.float32), "scales")],
                         mode="nearest", coordinate_transformation_mode="asymmetric", nearest_mode="floor")


def build(size, nc, cls_bias, seed):
    g = Graph(seed)
    x = "images"
    x = g.conv(x, 3, 32, 3, 2)
    x = g.conv(x, 32, 64, 3, 2)
    x = g.c2f(x, 64, 64, 1, True)
    x = g.conv(x, 64, 128, 3, 2)
    p3 = g.c2f(x, 128, 128, 2, True)
    x = g.conv(p3, 128, 256, 3, 2)
    p4 = g.c2f(x, 256, 256, 2, True)
    x = g.conv(p4, 256, 512, 3, 2)
    x = g.c2f(x, 512, 512, 1, True)
    p5 = g.sppf(x, 512, 512)
    # neck (PAN)
    h4 = g.c2f(g.node("Concat", [g.up(p5), p4], axis=1), 768, 256, 1, False)
    o3 = g.c2f(g.node("Concat", [g.up(h4), p3], axis=1), 384, 128, 1, False)
    o4 = g.c2f(g.node("Concat", [g.conv(o3, 128, 128, 3, 2), h4], axis=1), 384, 256, 1, False)
    o5 = g.c2f(g.node("Concat", [g.conv(o4, 256, 256, 3, 2), p5], axis=1), 768, 512, 1, False)
    # head: per level box (4 x 16 DFL bins) and class branches
    reg_max, c2, c3 = 16, 64, max(128, min(nc, 100))
    dfl_bias = np.tile(-0.45 * np.arange(reg_max, dtype=np.float32), 4)  # short distances: vehicle-sized boxes
    levels, anchors, strides = [], [], []
    for feat, ch, stride in ((o3, 128, 8), (o4, 256, 16), (o5, 512, 32)):
        box = g.conv(g.conv(g.conv(feat, ch, c2, 3), c2, c2, 3), c2, 4 * reg_max, 1, act=False, w_scale=0.3,
                     bias=dfl_bias)
        cls = g.conv(g.conv(g.conv(feat, ch, c3, 3), c3, c3, 3), c3, nc, 1, act=False, bias=np.full(nc, cls_bias))
        cat = g.node("Concat", [box, cls], axis=1)
        hw = (size // stride) ** 2
        levels.append(g.node("Reshape", [cat, g.const(np.array([1, 4 * reg_max + nc, hw], np.int64), "shape")]))
        n = size // stride
        ys, xs = np.meshgrid(np.arange(n, dtype=np.float32) + 0.5, np.arange(n, dtype=np.float32) + 0.5, indexing="ij")
        anchors.append(np.stack([xs.ravel(), ys.ravel()]))
        strides.append(np.full(hw, stride, np.float32))
    a = sum(s.size for s in strides)
    out = g.node("Concat", levels, axis=2)
    box, cls = g.node("Split", [out], outputs=2, axis=1, split=[4 * reg_max, nc])
    # DFL: softmax over the 16 bins, expectation by a fixed 1x1 convolution with weights 0..15
    b = g.node("Reshape", [box, g.const(np.array([1, 4, reg_max, a], np.int64), "shape")])
    b = g.node("Softmax", [g.node("Transpose", [b], perm=[0, 2, 1, 3])], axis=1)
    dfl_w = np.arange(reg_max, dtype=np.float32).reshape(1, reg_max, 1, 1)
    b = g.node("Conv", [b, g.const(dfl_w, "dfl")], kernel_shape=[1, 1])
    dist = g.node("Reshape", [b, g.const(np.array([1, 4, a], np.int64), "shape")])
    # dist2bbox in input pixels (the anchors and distances times their stride; constants of the
    # full shape: OpenCV 4.6 broadcasts a [1, 1, A] operand wrongly)
    stride = np.concatenate(strides)
    dist = g.node("Mul", [dist, g.const(np.tile(stride, (4, 1)).reshape(1, 4, a), "strides")])
    lt, rb = g.node("Split", [dist], outputs=2, axis=1, split=[2, 2])
    anc = g.const((np.concatenate(anchors, axis=1) * stride).reshape(1, 2, a), "anchors")
    x1y1 = g.node("Sub", [anc, lt])
    x2y2 = g.node("Add", [anc, rb])
    cxy = g.node("Div", [g.node("Add", [x1y1, x2y2]), g.const(np.array(2, np.float32), "two")])
    wh = g.node("Sub", [x2y2, x1y1])
    xywh = g.node("Concat", [cxy, wh], axis=1)
    g.nodes.append(helper.make_node("Concat", [xywh, g.node("Sigmoid", [cls])], ["output0"], axis=1))
    graph = helper.make_graph(
        g.nodes, "yolov8s_random",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, size, size])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, 4 + nc, a])],
        initializer=g.inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 11)])
    model.ir_version = 6
    onnx.checker.check_model(model)
    return model, g.params


def calibration_image(size, seed):
    """A blurred noise ground with a few bright rectangles (the benchmark's synthetic flights' look)."""
    rng = np.random.default_rng(seed + 1)
    img = rng.integers(0, 256, (size // 8, size // 8, 3)).astype(np.float32)
    img = np.kron(img, np.ones((8, 8, 1), np.float32))
    for _ in range(40):
        x, y = rng.integers(0, size - 40, 2)
        img[y:y + 16, x:x + 36] = rng.integers(0, 256, 3)
    return img.astype(np.uint8)


def letterbox(frame, size):
    """OnnxYoloDetector's letterbox (detection/letterbox.hpp): scale to fit, grey 114 padding."""
    import cv2
    h, w = frame.shape[:2]
    s = min(size / w, size / h)
    nw, nh = round(w * s), round(h * s)
    img = np.full((size, size, 3), 114, np.uint8)
    top, left = round((size - nh) / 2 - 0.1), round((size - nw) / 2 - 0.1)
    img[top:top + nh, left:left + nw] = cv2.resize(frame, (nw, nh), interpolation=cv2.INTER_LINEAR)
    return img


def calibrate(path, size, candidates, seed, video=None):
    """The class bias that puts `candidates` anchors' best score above 0.25 (None without OpenCV)."""
    try:
        import cv2
    except ImportError:
        return None
    image = calibration_image(size, seed)
    if video:
        ok, frame = cv2.VideoCapture(video).read()
        if not ok:
            raise SystemExit(f"{video}: no frame to calibrate with")
        image = letterbox(frame, size)
    net = cv2.dnn.readNetFromONNX(path)
    net.setInput(cv2.dnn.blobFromImage(image, 1 / 255.0, swapRB=True))
    out = net.forward()[0]
    best = out[4:].max(axis=0).astype(np.float64)  # scores with bias 0
    logits = np.sort(np.log(best) - np.log1p(-best))[::-1]
    # sigmoid(logit + bias) > 0.25  <=>  logit > log(1/3) - bias
    return float(np.log(1 / 3) - logits[min(candidates, logits.size - 1)])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--imgsz", type=int, default=1920)
    ap.add_argument("--classes", type=int, default=80)
    ap.add_argument("--candidates", type=int, default=150)
    ap.add_argument("--calibration-video")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    if a.imgsz % 32 != 0:
        ap.error("--imgsz must be a multiple of 32")
    model, params = build(a.imgsz, a.classes, 0.0, a.seed)
    onnx.save(model, a.out)
    bias = calibrate(a.out, a.imgsz, a.candidates, a.seed, a.calibration_video)
    if bias is None:
        bias = -4.0
    model, params = build(a.imgsz, a.classes, bias, a.seed)
    onnx.save(model, a.out)
    print(f"{a.out}: {params / 1e6:.2f} M parameters, input {a.imgsz}, {a.classes} classes, class bias {bias:.3f}")


if __name__ == "__main__":
    main()
