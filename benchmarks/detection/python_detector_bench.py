#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""A Python detector as the pipeline: the detector alone over a video's first frames vs
geotrack.extract(detector=...) on the same frames with the same thread count, with the detection
thread ahead (detect_ahead=1) and without (0).

The detector is a PyTorch model with YOLOv8s's layers and random weights (Debian's python3-torch)
when torch imports, else a NumPy callable of comparable cost (a few matrix products); its boxes
come from the model's output the way an Ultralytics post-processing makes them (letterbox,
confidence threshold, NMS with OpenCV).

Usage: python_detector_bench.py VIDEO [--frames 4] [--threads N] [--imgsz 1920] [--json OUT]
"""
import argparse
import json
import sys
import time

import cv2
import numpy as np

import geotrack


def letterbox(frame, size):
    h, w = frame.shape[:2]
    s = min(size / w, size / h)
    nw, nh = round(w * s), round(h * s)
    img = np.full((size, size, 3), 114, np.uint8)
    top, left = (size - nh) // 2, (size - nw) // 2
    img[top:top + nh, left:left + nw] = cv2.resize(frame, (nw, nh), interpolation=cv2.INTER_LINEAR)
    return img, s, left, top


def boxes_from(out, s, left, top, conf=0.25, iou=0.7):
    """[4 + C, A] (cx, cy, w, h, scores) -> (N, 6) x1, y1, x2, y2, score, class in frame pixels."""
    scores = out[4:]
    cls = scores.argmax(0)
    best = scores[cls, np.arange(scores.shape[1])]
    keep = best > conf
    b, best, cls = out[:4, keep].T, best[keep], cls[keep]
    x1, y1 = (b[:, 0] - b[:, 2] / 2 - left) / s, (b[:, 1] - b[:, 3] / 2 - top) / s
    w, h = b[:, 2] / s, b[:, 3] / s
    idx = cv2.dnn.NMSBoxes(np.column_stack([x1, y1, w, h]).tolist(), best.tolist(), conf, iou)
    idx = np.asarray(idx, int).reshape(-1)
    return np.column_stack([x1[idx], y1[idx], x1[idx] + w[idx], y1[idx] + h[idx], best[idx], cls[idx]])


def torch_detector(size, nc=80, seed=0):
    import torch
    from torch import nn

    torch.manual_seed(seed)

    class Conv(nn.Sequential):
        def __init__(self, c1, c2, k=1, s=1):
            super().__init__(nn.Conv2d(c1, c2, k, s, k // 2), nn.SiLU())

    class C2f(nn.Module):
        def __init__(self, c1, c2, n, shortcut):
            super().__init__()
            self.c, self.shortcut = c2 // 2, shortcut
            self.cv1, self.cv2 = Conv(c1, 2 * self.c), Conv((2 + n) * self.c, c2)
            self.m = nn.ModuleList(nn.Sequential(Conv(self.c, self.c, 3), Conv(self.c, self.c, 3)) for _ in range(n))

        def forward(self, x):
            y = list(self.cv1(x).chunk(2, 1))
            for m in self.m:
                y.append(y[-1] + m(y[-1]) if self.shortcut else m(y[-1]))
            return self.cv2(torch.cat(y, 1))

    class SPPF(nn.Module):
        def __init__(self, c1, c2):
            super().__init__()
            self.cv1, self.cv2, self.m = Conv(c1, c1 // 2), Conv(c1 * 2, c2), nn.MaxPool2d(5, 1, 2)

        def forward(self, x):
            y = [self.cv1(x)]
            for _ in range(3):
                y.append(self.m(y[-1]))
            return self.cv2(torch.cat(y, 1))

    class YoloV8s(nn.Module):
        def __init__(self):
            super().__init__()
            self.b = nn.ModuleList([Conv(3, 32, 3, 2), Conv(32, 64, 3, 2), C2f(64, 64, 1, True), Conv(64, 128, 3, 2),
                                    C2f(128, 128, 2, True), Conv(128, 256, 3, 2), C2f(256, 256, 2, True),
                                    Conv(256, 512, 3, 2), C2f(512, 512, 1, True), SPPF(512, 512)])
            self.h4, self.o3 = C2f(768, 256, 1, False), C2f(384, 128, 1, False)
            self.d3, self.o4 = Conv(128, 128, 3, 2), C2f(384, 256, 1, False)
            self.d4, self.o5 = Conv(256, 256, 3, 2), C2f(768, 512, 1, False)
            self.box = nn.ModuleList(nn.Sequential(Conv(c, 64, 3), Conv(64, 64, 3), nn.Conv2d(64, 64, 1))
                                     for c in (128, 256, 512))
            self.cls = nn.ModuleList(nn.Sequential(Conv(c, 128, 3), Conv(128, 128, 3), nn.Conv2d(128, nc, 1))
                                     for c in (128, 256, 512))
            for m in self.box:
                m[-1].bias.data = (-0.45 * torch.arange(16.0)).repeat(4)
            self.up = nn.Upsample(scale_factor=2, mode="nearest")

        def forward(self, x):
            for i, m in enumerate(self.b):
                x = m(x)
                if i == 4:
                    p3 = x
                elif i == 6:
                    p4 = x
            p5 = x
            h4 = self.h4(torch.cat([self.up(p5), p4], 1))
            o3 = self.o3(torch.cat([self.up(h4), p3], 1))
            o4 = self.o4(torch.cat([self.d3(o3), h4], 1))
            o5 = self.o5(torch.cat([self.d4(o4), p5], 1))
            outs = []
            for f, box, cls, stride in zip((o3, o4, o5), self.box, self.cls, (8, 16, 32)):
                n, _, hh, ww = f.shape
                d = box(f).view(n, 4, 16, hh * ww).softmax(2)
                d = (d * torch.arange(16.0).view(1, 1, 16, 1)).sum(2) * stride  # DFL expectation, px
                ys, xs = torch.meshgrid(torch.arange(hh) + 0.5, torch.arange(ww) + 0.5, indexing="ij")
                a = torch.stack([xs.reshape(-1), ys.reshape(-1)]) * stride
                x1y1, x2y2 = a - d[:, :2], a + d[:, 2:]
                xywh = torch.cat([(x1y1 + x2y2) / 2, x2y2 - x1y1], 1)
                outs.append(torch.cat([xywh, cls(f).view(n, nc, -1).sigmoid()], 1))
            return torch.cat(outs, 2)

    model = YoloV8s().eval()
    params = sum(p.numel() for p in model.parameters())

    def run(images):
        x = torch.from_numpy(np.stack([i[..., ::-1] for i in images])).permute(0, 3, 1, 2).float().div(255)
        with torch.no_grad():
            return model(x).numpy()

    def calibrate(frame, candidates=200):
        img, *_ = letterbox(frame, size)
        best = run([img])[0, 4:].max(0).astype(np.float64)
        logits = np.sort(np.log(best) - np.log1p(-best))[::-1]
        shift = float(np.log(1 / 3) - logits[min(candidates, logits.size - 1)])
        for m in model.cls:
            m[-1].bias.data += shift

    return run, calibrate, f"PyTorch {torch.__version__} YOLOv8s layers, {params / 1e6:.2f} M parameters"


def numpy_detector(size, nc=80, seed=0):
    rng = np.random.default_rng(seed)
    w1 = rng.standard_normal((48, 256)).astype(np.float32) / 7
    w2 = rng.standard_normal((256, 4 + nc)).astype(np.float32) / 16

    def run(images):
        outs = []
        for img in images:
            p = img.reshape(size // 4, 4, size // 4, 4, 3).transpose(0, 2, 1, 3, 4).reshape(-1, 48) / 255.0
            y = np.maximum(p.astype(np.float32) @ w1, 0) @ w2
            a = np.arange(p.shape[0])
            cx, cy = (a % (size // 4)) * 4 + 2.0, (a // (size // 4)) * 4 + 2.0
            box = np.stack([cx, cy, np.full_like(cx, 24), np.full_like(cx, 16)])
            outs.append(np.concatenate([box, 1 / (1 + np.exp(-(y[:, 4:].T - 3)))], 0))
        return np.stack(outs)

    return run, lambda frame: None, "NumPy patch MLP (no python3-torch)"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("video")
    ap.add_argument("--frames", type=int, default=4)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--imgsz", type=int, default=1920)
    ap.add_argument("--json")
    a = ap.parse_args()
    try:
        import torch
        if a.threads > 0:
            torch.set_num_threads(a.threads)
        run, calibrate, what = torch_detector(a.imgsz)
    except ImportError:
        run, calibrate, what = numpy_detector(a.imgsz)
    if a.threads > 0:
        cv2.setNumThreads(a.threads)
    cap = cv2.VideoCapture(a.video)
    frames = []
    while len(frames) < a.frames:
        ok, f = cap.read()
        if not ok:
            break
        frames.append(f)
    calibrate(frames[0])
    calls = [0]

    def detector(frame, k):
        calls[0] += 1
        img, s, left, top = letterbox(frame, a.imgsz)
        return boxes_from(run([img])[0], s, left, top)

    print(f"{what}; {len(frames)} frames of {frames[0].shape[1]}x{frames[0].shape[0]}, input {a.imgsz}, "
          f"threads {a.threads or 'default'}", flush=True)
    detector(frames[0], 0)  # warm
    t0 = time.perf_counter()
    n_boxes = sum(len(detector(f, k)) for k, f in enumerate(frames))
    alone = len(frames) / (time.perf_counter() - t0)
    res = {"detector": what, "frames": len(frames), "threads": a.threads, "detections_per_frame": n_boxes / len(frames),
           "alone_frames_per_s": alone}
    print(f"detector alone: {alone:.3f} frames/s ({n_boxes / len(frames):.0f} boxes/frame)", flush=True)
    for ahead in (1, 0):
        t0 = time.perf_counter()
        t = geotrack.extract(a.video, detector=detector, progress=False, cut_frame_right=len(frames) - 1,
                             registration_threads=1, detect_ahead=ahead)
        wall = time.perf_counter() - t0
        fps = t.summary["frames"] / wall
        ms = t.summary["ms_total"]
        res[f"extract_ahead{ahead}_frames_per_s"] = fps
        print(f"geotrack.extract detect_ahead={ahead}: {fps:.3f} frames/s = {fps / alone:.3f} x the detector alone "
              f"(detect {ms['detect'] / t.summary['frames']:.0f} ms/frame, waited "
              f"{ms['detect_wait'] / t.summary['frames']:.0f}, register {ms['register'] / t.summary['frames']:.0f}, "
              f"track {ms['track'] / t.summary['frames']:.0f})", flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f, indent=2)


if __name__ == "__main__":
    sys.exit(main())
