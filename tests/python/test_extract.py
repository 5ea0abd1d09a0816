# SPDX-License-Identifier: MIT
"""geotrack.extract on a short synthetic flight over a real Songdo scene: a Python detector
callback replaying the flight's detection files gives the same track file and homographies as
`geotrack extract --detections`; frames reach the callback as read-only views; exceptions from
the callback propagate with their traceback; Ctrl-C stops the run promptly; nothing partial is
written."""
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import geotrack
from conftest import CLIP_FRAMES, YoloReplay, gil_free_steps, interrupted, run_cli


@pytest.fixture(scope="module")
def cli_run(clip, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli")
    run_cli("extract", clip / "video.mp4", "--detections", clip / "detections", "-o", out, "--summary-json", out / "summary.json")
    return out


def test_python_detector_equals_the_program(clip, cli_run, tmp_path):
    det = YoloReplay(clip / "detections")
    t = geotrack.extract(clip / "video.mp4", detector=det, output=tmp_path, progress=False)
    assert det.calls == CLIP_FRAMES
    assert (tmp_path / "video.txt").read_bytes() == (cli_run / "video.txt").read_bytes()
    assert (tmp_path / "video_vid_transf.txt").read_bytes() == (cli_run / "video_vid_transf.txt").read_bytes()
    # The returned table is the file's table; its homographies are the file's.
    t.write(tmp_path / "again.txt")
    assert (tmp_path / "again.txt").read_bytes() == (cli_run / "video.txt").read_bytes()
    t.write_vid_transf(tmp_path / "again_vid_transf.txt")
    assert (tmp_path / "again_vid_transf.txt").read_bytes() == (cli_run / "video_vid_transf.txt").read_bytes()
    assert len(t.homographies) == CLIP_FRAMES - 1 and t.homographies[1].shape == (3, 3)
    assert t.video == {"width": 960, "height": 540, "fps": pytest.approx(29.97, abs=0.01)}
    assert t.summary["frames"] == CLIP_FRAMES and set(t.summary["ms_total"]) >= {"detect", "register", "track"}
    assert len(t) > 100 and len(np.unique(t.columns()["id"])) >= 5


def test_batched_detector_equals_frame_by_frame(clip, cli_run, tmp_path):
    """A detector taking lists of frames (batch_size=4) is called with 4 frames and their indices
    at a time, in order (the last call with the rest), and gives the program's files, with the
    detection thread ahead (the default) and in the loop (detect_ahead=0)."""
    replay = YoloReplay(clip / "detections")
    calls = []

    def batched(frames, ks):
        assert isinstance(frames, list) and isinstance(ks, list) and len(frames) == len(ks)
        assert all(f.shape == (540, 960, 3) and not f.flags.writeable for f in frames)
        calls.append(list(ks))
        return [replay.boxes(k, f.shape[1], f.shape[0]) for f, k in zip(frames, ks)]

    for ahead in (-1, 0):
        calls.clear()
        out = tmp_path / f"ahead{ahead}"
        geotrack.extract(clip / "video.mp4", detector=batched, batch_size=4, detect_ahead=ahead, output=out,
                         progress=False)
        assert [k for c in calls for k in c] == list(range(CLIP_FRAMES))
        assert [len(c) for c in calls] == [4] * (CLIP_FRAMES // 4) + [CLIP_FRAMES % 4]
        assert (out / "video.txt").read_bytes() == (cli_run / "video.txt").read_bytes()
        assert (out / "video_vid_transf.txt").read_bytes() == (cli_run / "video_vid_transf.txt").read_bytes()


def test_batched_detector_errors(clip, tmp_path):
    with pytest.raises(ValueError, match=r"returned 3 results for 4 frames"):
        geotrack.extract(clip / "video.mp4", detector=lambda frames, ks: [np.empty((0, 6))] * 3, batch_size=4,
                         progress=False, gmc="none")
    with pytest.raises(TypeError, match=r"expected a list of 2 \(N, 6\) arrays"):
        geotrack.extract(clip / "video.mp4", detector=lambda frames, ks: None, batch_size=2, progress=False, gmc="none")
    with pytest.raises(ValueError, match="batch_size: expected >= 1"):
        geotrack.extract(clip / "video.mp4", detector=lambda f, k: np.empty((0, 6)), batch_size=0)
    with pytest.raises(ValueError, match="detect_ahead: expected >= 0"):
        geotrack.extract(clip / "video.mp4", detector=lambda f, k: np.empty((0, 6)), detect_ahead=-2)


def test_replayed_files_and_no_output(clip, cli_run, tmp_path):
    t = geotrack.extract(clip / "video.mp4", detections=clip / "detections", progress=False)
    t.write(tmp_path / "video.txt")
    assert (tmp_path / "video.txt").read_bytes() == (cli_run / "video.txt").read_bytes()
    assert sorted(os.listdir(tmp_path)) == ["video.txt"]


def test_decoder_threads_do_not_change_the_rows(clip, cli_run, tmp_path):
    one = geotrack.extract(clip / "video.mp4", detections=clip / "detections", decode_threads=1, progress=False)
    one.write(tmp_path / "one.txt")  # the decoder's threads do not change the pixels
    assert (tmp_path / "one.txt").read_bytes() == (cli_run / "video.txt").read_bytes()
    with pytest.raises(ValueError, match="decode_threads: expected >= 0"):
        geotrack.extract(clip / "video.mp4", detections=clip / "detections", decode_threads=-1)


def test_frames_are_read_only_views(clip):
    seen = []

    def detector(frame, k):
        seen.append((frame.shape, frame.dtype, frame.flags.writeable, frame.flags.owndata, frame.flags.c_contiguous,
                     frame.base is not None, k))
        return np.empty((0, 6))

    geotrack.extract(clip / "video.mp4", detector=detector, progress=False, no_stabilize=True, gmc="none")
    assert [s[-1] for s in seen] == list(range(CLIP_FRAMES))
    assert all(s[:6] == ((540, 960, 3), np.uint8, False, False, True, True) for s in seen)


def test_detector_exceptions_propagate_with_their_traceback(clip, tmp_path):
    def failing_detector(frame, k):
        if k == 7:
            raise RuntimeError(f"model crashed on frame {k}")
        return np.empty((0, 6))

    with pytest.raises(RuntimeError, match="model crashed on frame 7") as e:
        geotrack.extract(clip / "video.mp4", detector=failing_detector, output=tmp_path / "out", progress=False, gmc="none")
    assert any(entry.name == "failing_detector" for entry in e.traceback)
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


@pytest.mark.parametrize("result,error,message", [
    (np.zeros((3, 5)), ValueError, r"detector\(frame, 0\) returned: expected an \(N, 6\) array x1, y1, x2, y2, score, class"),
    (None, TypeError, r"detector\(frame, 0\) returned None"),
    (np.array([["a", "b", "c", "d", "e", "f"]]), TypeError, r"detector\(frame, 0\) returned: expected a numeric array"),
    (np.array([[1, 2, 30, 40, 0.9, 1.5]]), ValueError, r"the class \(column 5\) must be an integer"),
])
def test_malformed_detector_output(clip, tmp_path, result, error, message):
    with pytest.raises(error, match=message):
        geotrack.extract(clip / "video.mp4", detector=lambda frame, k: result, output=tmp_path, progress=False, gmc="none")
    assert not any(tmp_path.iterdir())


def test_ctrl_c_stops_promptly_and_writes_nothing(clip, tmp_path):
    frames = []
    started = threading.Event()

    def progress(done, total):
        frames.append(done)
        if done == 3:
            started.set()

    sent = interrupted(lambda: geotrack.extract(clip / "video.mp4", detections=clip / "detections", output=tmp_path,
                                                progress=progress, registration_threads=2), started, frames)
    assert max(frames) < CLIP_FRAMES, "the run went to the end"
    # Promptly: the run stops at the next frame boundary, within the registration batch in flight
    # (2 frames per registration thread), however long those frames take.
    assert len(frames) - sent <= 4, f"{len(frames) - sent} frames delivered after the interrupt"
    assert not any(tmp_path.iterdir())


def test_a_python_detector_runs_on_the_calling_thread(clip, cli_run, tmp_path):
    """With the detection thread ahead (the default) the pipeline hands each detector call to the
    thread that called extract (the detector's allocator arena and thread state: docs/pipeline.md);
    in the loop (detect_ahead=0) it calls it there too. Both give the program's files."""
    for ahead in (-1, 0):
        replay = YoloReplay(clip / "detections")
        threads = set()

        def detector(frame, k):
            threads.add(threading.get_ident())
            return replay(frame, k)

        out = tmp_path / f"ahead{ahead}"
        geotrack.extract(clip / "video.mp4", detector=detector, detect_ahead=ahead, output=out, progress=False)
        assert threads == {threading.get_ident()}
        assert (out / "video.txt").read_bytes() == (cli_run / "video.txt").read_bytes()


def test_ctrl_c_stops_a_python_detector_run(clip, tmp_path):
    """Ctrl-C while the detection thread hands its calls to this thread: the KeyboardInterrupt
    leaves extract within a few frames and nothing is written."""
    frames = []
    started = threading.Event()
    replay = YoloReplay(clip / "detections")

    def detector(frame, k):
        time.sleep(0.02)  # a detector that takes a while
        return replay(frame, k)

    def progress(done, total):
        frames.append(done)
        if done == 3:
            started.set()

    sent = interrupted(lambda: geotrack.extract(clip / "video.mp4", detector=detector, output=tmp_path,
                                                progress=progress), started, frames)
    assert len(frames) - sent <= 4, f"{len(frames) - sent} frames delivered after the interrupt"
    assert not any(tmp_path.iterdir())


def test_the_gil_is_released_while_extracting(clip):
    steps = gil_free_steps(lambda: geotrack.extract(clip / "video.mp4", detections=clip / "detections", progress=False,
                                                    gmc="none"))
    assert steps > 100


def test_options_use_the_program_names(clip, tmp_path):
    run_cli("extract", clip / "video.mp4", "--detections", clip / "detections", "-o", tmp_path / "cli",
            "--tracker", "bytetrack", "--fast", "--cut-frame-left", "5", "--max-features", "1000")
    t = geotrack.extract(clip / "video.mp4", detections=clip / "detections", tracker="bytetrack", fast=True, cut_frame_left=5,
                         max_features=1000, progress=False)
    t.write(tmp_path / "py.txt")
    assert (tmp_path / "py.txt").read_bytes() == (tmp_path / "cli" / "video.txt").read_bytes()
    assert t.columns()["frame"].min() >= 5
    with pytest.raises(TypeError, match="unexpected keyword argument 'max_feature'"):
        geotrack.extract(clip / "video.mp4", detections=clip / "detections", max_feature=10)
    with pytest.raises(ValueError, match="tracker"):
        geotrack.extract(clip / "video.mp4", detections=clip / "detections", tracker="sort")
    with pytest.raises(geotrack.Error, match="extraction.min_track_lenght"):
        geotrack.extract(clip / "video.mp4", detections=clip / "detections", config={"extraction": {"min_track_lenght": 3}})
    with pytest.raises(geotrack.Error, match="nope.mp4"):
        geotrack.extract(tmp_path / "nope.mp4", detections=clip / "detections")


def test_checkpoints_resume_with_the_uninterrupted_files(clip, cli_run, tmp_path):
    """extract(checkpoint_every=4) in a process killed (SIGKILL) after frame 13, then the same
    call again: it resumes from the last checkpoint and writes the uninterrupted run's files."""
    out = tmp_path / "out"
    call = (f"import geotrack; geotrack.extract({str(clip / 'video.mp4')!r}, detections={str(clip / 'detections')!r}, "
            f"output={str(out)!r}, checkpoint_every=4, progress=False)")
    env = dict(os.environ, GEOTRACK_EXTRACT_KILL_AT_FRAME="13")
    r = subprocess.run([sys.executable, "-c", call], env=env, capture_output=True, text=True)
    assert r.returncode == -signal.SIGKILL, r.stderr
    assert (out / "video.checkpoint" / "state").exists() and not (out / "video.txt").exists()
    t = geotrack.extract(clip / "video.mp4", detections=clip / "detections", output=out, checkpoint_every=4, progress=False)
    assert t.summary["resumed_after"] >= 7 and t.summary["resumes"] >= 1
    assert (out / "video.txt").read_bytes() == (cli_run / "video.txt").read_bytes()
    assert (out / "video_vid_transf.txt").read_bytes() == (cli_run / "video_vid_transf.txt").read_bytes()
    assert not (out / "video.checkpoint").exists()
    # restart=True ignores a checkpoint; a checkpoint needs an output folder.
    subprocess.run([sys.executable, "-c", call], env=env, capture_output=True)
    t = geotrack.extract(clip / "video.mp4", detections=clip / "detections", output=out, checkpoint_every=4, restart=True,
                         progress=False)
    assert t.summary["resumed_after"] == -1
    assert (out / "video.txt").read_bytes() == (cli_run / "video.txt").read_bytes()
    with pytest.raises(ValueError, match="checkpoint_every needs output"):
        geotrack.extract(clip / "video.mp4", detections=clip / "detections", checkpoint_every=4)


def test_fast_mode_gives_a_python_detector_colour_frames(clip, tmp_path):
    """With fast=True the decoder hands the registration its luma plane (--decode grey); a Python
    detector still gets the BGR frame (converted on the detector's thread), the same pixels as in
    the paper mode, and the files equal `geotrack extract --fast --detections`."""
    run_cli("extract", clip / "video.mp4", "--detections", clip / "detections", "-o", tmp_path / "cli", "--fast")
    shapes, frames = [], {}

    class Recording(YoloReplay):
        def __call__(self, frame, k):
            shapes.append(frame.shape)
            if k in (0, 7):
                frames[k] = frame.copy()
            return super().__call__(frame, k)

    t = geotrack.extract(clip / "video.mp4", detector=Recording(clip / "detections"), output=tmp_path / "py", fast=True,
                         progress=False)
    assert shapes == [(540, 960, 3)] * CLIP_FRAMES
    assert t.summary["decode"]["luma_frames"] == CLIP_FRAMES
    assert (tmp_path / "py" / "video.txt").read_bytes() == (tmp_path / "cli" / "video.txt").read_bytes()
    assert (tmp_path / "py" / "video_vid_transf.txt").read_bytes() == (tmp_path / "cli" / "video_vid_transf.txt").read_bytes()
    paper = {}

    def keep(frame, k):
        if k in (0, 7):
            paper[k] = frame.copy()
        return np.empty((0, 6))

    geotrack.extract(clip / "video.mp4", detector=keep, progress=False, no_stabilize=True)
    for k in (0, 7):
        assert np.array_equal(frames[k], paper[k])
