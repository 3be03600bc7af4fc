"""Speed of grasp tracking (Section VI): the control update per frame, and whole-video throughput.

Run:  python3 benchmarks/bench_tracking.py [--quick] [--pipeline] [--stages]

Prints two tables (three with ``--stages``).

1. The per-frame control update, in process -- what the paper calls tracking "without any extra
   computational effort": carrying both contacts to the new contour by world position and one
   (or three) control iterations. ``update`` is the whole ``Tracker.update`` call (validation,
   the compiled step, the frozen ``TrackFrame``) on a stream of contours built beforehand, as
   ``fcgrasp.tracking.track`` runs it; ``kernel`` is the compiled step alone, repeated right
   after (caches warm). Medians are the best of the runs, p90 over all. Target: <= 10 us.
2. The whole pipeline on 640x480 frames decoded from an MP4 (synthetic videos rendered first:
   two silhouettes, and an object on textured paper): decoding, segmentation, outline and EFD
   contour (``fcgrasp.tracking.frames.track_frames``: the pipeline of ``synth``, frames ahead in two
   threads), the tracker, and the JSON line; then the same with the overlay video written.
   ``search`` is ``follow`` (the default: each frame searched around the object of the frame
   two before, so that two followed segmentations run side by side; ``region`` the share of
   frames done so) or ``whole`` (every frame segmented whole, the old way, measured in the
   same run for comparison). ``image ms`` is per frame; ``control`` is the
   tracker's own time per frame there: the image processing around each update evicts the
   caches, so it is several times the back-to-back figure. Targets: >= 60 frames per second
   with JSON lines, >= 30 with the MP4 overlay. The wall time starts after ``open_frames`` (which
   probes the video) and includes ffmpeg's start for the frames and, with the overlay, the
   encoder's start and its flush at the end.
3. With ``--stages``: where a frame's time goes -- the CPU milliseconds of each stage (decode,
   segmentation whole and in the followed region, outline, EFD fit, the tracker, the JSON line,
   the overlay, the encoder) run one after another in one thread, and the fixed wall costs of
   a video (opening it, the first frame, the writer's close).

Timings are wall-clock medians on this machine (2 cores, shared); compiled kernels warmed up.
"""

from __future__ import annotations

import os

# BLAS on one thread, as the command line runs it (fcgrasp.cli.main.BLAS_THREADS): set
# before numpy is imported
for _name in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import argparse
import json
import math
import os
import resource
import sys
import tempfile
import time

import numpy as np

from fcgrasp import Contour
from fcgrasp.tracking.frames import track_frames
from fcgrasp.io.frames import open_frames
from fcgrasp.io.video import VideoWriter
from fcgrasp.plots.raster import draw_overlay
from fcgrasp.shapes import ellipse, rounded_rectangle_outline
from fcgrasp.tracking import Tracker, fig7_motion
from fcgrasp._kernels.track import track_step
from fcgrasp.tracking.carry import DEFAULT_CARRY_SAMPLES

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
from rendering import render_photo, render_silhouette  # noqa: E402  (test helpers, not library)

MU = 0.364
TARGET_US = 10.0
TARGET_FPS = {"jsonl": 60.0, "jsonl + mp4": 30.0}
SIZE = (480, 640)


def _ellipse_points(a, b, n, phase, angle, center):
    t = phase + 2 * np.pi * np.arange(n) / n
    p = np.column_stack([a * np.cos(t), b * np.sin(t)])
    c, s = math.cos(angle), math.sin(angle)
    return p @ np.array([[c, s], [-s, c]]) + center


def efd_sequence(harmonics, frames):
    """Fitted contours of a moving, deforming ellipse whose outline starts elsewhere each frame."""
    out = []
    for t in np.linspace(0.0, 1.0, frames):
        pts = _ellipse_points(150 + 30 * t, 150 - 100 * t, 1000, 1.7 * t, t * math.pi / 4,
                              (300 + 50 * t, 240))
        out.append(Contour.from_points(pts, harmonics=harmonics, nodes=512))
    return out


def time_updates(contours, repeats, **options):
    """Microseconds per frame of Tracker.update and of the compiled step alone: the median
    of the best of ``repeats`` runs (the machine is shared: the others are slowed by load),
    the 90th percentile over all; and the fraction of frames in force closure."""
    kernel, update, grasps = [], [], 0
    for _ in range(repeats):
        tracker = Tracker(contours[0], mu=MU, history=1, **options)
        k_run, u_run = [], []
        for c in contours[1:]:
            args = (np.array(tracker.frame.points), c.curve,  # carried from there
                    tracker.problem.kernel(c, max_iter=tracker.iterations_per_frame),
                    DEFAULT_CARRY_SAMPLES, np.empty((6, 2)))
            t0 = time.perf_counter()
            frame = tracker.update(c)
            t1 = time.perf_counter()
            t2 = time.perf_counter()
            track_step(*args)  # the same step again, alone
            t3 = time.perf_counter()
            u_run.append(t1 - t0)
            k_run.append(t3 - t2)
            grasps += frame.force_closure
        kernel.append(np.array(k_run) * 1e6)
        update.append(np.array(u_run) * 1e6)
    k, u = np.array(kernel), np.array(update)
    return (np.median(k, axis=1).min(), np.percentile(k, 90), np.median(u, axis=1).min(),
            np.percentile(u, 90), grasps / k.size)


def control_table(quick):
    frames = 100 if quick else 200
    repeats = 2 if quick else 5
    motion = fig7_motion()
    cases = [("Fig. 7 ellipse (exact, H=1)", [motion(t) for t in motion.times(frames)], {})]
    for h in (8, 16, 32, 64):
        cases.append((f"moving ellipse outline, EFD H={h}", efd_sequence(h, frames), {}))
    rows = []
    for name, contours, opts in cases:
        for ipf in (1, 3):
            rows.append((name, ipf, "-", *time_updates(contours, repeats,
                                                       iterations_per_frame=ipf, **opts)))
    contours = cases[2][1]
    rows.append((cases[2][0], 1, "max_opening 320",
                 *time_updates(contours, repeats, iterations_per_frame=1, max_opening=320.0)))
    print(f"\n1. Control update per frame, in process (target <= {TARGET_US:g} us); "
          f"{frames} frames x {repeats} runs")
    head = (f"{'contour':34s} {'it/frame':>8s} {'constraint':>15s} {'kernel us':>10s} "
            f"{'p90':>6s} {'update us':>10s} {'p90':>6s} {'FC frames':>9s} {'target':>8s}")
    print(head)
    print("-" * len(head))
    for name, ipf, cons, km, kp, um, up, fc in rows:
        ok = "ok" if um <= TARGET_US else "MISSED"
        print(f"{name:34s} {ipf:8d} {cons:>15s} {km:10.2f} {kp:6.2f} {um:10.2f} {up:6.2f} "
              f"{100 * fc:8.1f}% {ok:>8s}")


def make_videos(folder, frames):
    """Synthetic 640x480 MP4s: an ellipse and a phone-like outline (silhouettes), and an
    ellipse on textured paper, moving and deforming. Encoded with x264's ``medium`` preset,
    the writer's default until the overlays moved to a faster one: the same input frames
    as before."""
    phone = rounded_rectangle_outline(190.0, 360.0, 28.0, n=800)
    paths = {}
    with VideoWriter(os.path.join(folder, "ellipse.mp4"), fps=30, preset="medium") as w:
        for t in np.linspace(0.0, 1.0, frames):
            pts = _ellipse_points(170 - 30 * t, 110 - 40 * t, 720, 0.0, t * math.pi / 3,
                                  (260 + 120 * t, 240 + 20 * t))
            w.write(render_silhouette(Contour.from_points(pts, harmonics=1), SIZE,
                                      supersample=2))
        paths["ellipse"] = w.path
    with VideoWriter(os.path.join(folder, "phone.mp4"), fps=30, preset="medium") as w:
        for t in np.linspace(0.0, 1.0, frames):
            c, s = math.cos(t * math.pi / 2), math.sin(t * math.pi / 2)
            pts = phone * (1.0 - 0.15 * t) @ np.array([[c, s], [-s, c]]) + (300 + 40 * t, 240)
            w.write(render_silhouette(Contour.from_points(pts, harmonics=64), SIZE,
                                      supersample=2))
        paths["phone"] = w.path
    with VideoWriter(os.path.join(folder, "paper.mp4"), fps=30, preset="medium") as w:
        for k, t in enumerate(np.linspace(0.0, 1.0, frames)):
            c = ellipse(110 - 20 * t, 60 + 10 * t, center=(280 + 80 * t, 240), angle=t)
            w.write(render_photo(c, SIZE, colour=(60, 50, 140), seed=k, supersample=2))
        paths["paper"] = w.path
    return paths


def pipeline(path, overlay_to=None, follow=True):
    """Frames per second of read + outline + contour + track + JSON (+ overlay video)."""
    source = open_frames(path)
    t0 = time.perf_counter()
    results = []
    if overlay_to is None:
        for r in track_frames(source, mu=MU, follow=follow):
            json.dumps(r.to_dict())
            results.append(r)
    else:
        with VideoWriter(overlay_to, fps=source.fps or 30) as w:
            for r in track_frames(source, mu=MU, follow=follow):
                json.dumps(r.to_dict())
                w.write(draw_overlay(r.image, r))
                results.append(r)
    wall = time.perf_counter() - t0
    good = [r for r in results if r.ok]
    whole = (0, 0) + tuple(results[0].image.shape[1::-1])
    return {"fps": len(results) / wall, "read": np.median([r.read_s for r in results]) * 1e3,
            "region": float(np.mean([r.searched not in (None, whole) for r in results])),
            "image": np.median([r.image_s for r in results]) * 1e3,
            "control": np.median([r.track.elapsed_s for r in good[1:]]) * 1e6,
            "fc": sum(r.track.force_closure for r in good) / len(results),
            "harmonics": int(np.median([r.track.contour.harmonics for r in good])),
            "frames": len(results)}


def pipeline_table(quick):
    frames = 60 if quick else 150
    print(f"\n2. Whole pipeline on {SIZE[1]}x{SIZE[0]} frames (targets >= "
          f"{TARGET_FPS['jsonl']:g} fps with JSON lines, >= {TARGET_FPS['jsonl + mp4']:g} with the "
          f"MP4 overlay); {frames} frames per video")
    head = (f"{'video':10s} {'output':14s} {'search':>7s} {'region':>7s} {'H':>3s} "
            f"{'read ms':>8s} {'image ms':>9s} {'control us':>11s} {'FC frames':>9s} "
            f"{'fps':>7s} {'target':>7s}")
    print(head)
    print("-" * len(head))
    with tempfile.TemporaryDirectory() as folder:
        videos = make_videos(folder, frames)
        for name, path in videos.items():
            pipeline(path)  # warm up (compilation, caches)
            for label, out in (("jsonl", None), ("jsonl + mp4", os.path.join(folder, "o.mp4"))):
                for follow in (True, False):
                    r = pipeline(path, out, follow=follow)
                    ok = "ok" if r["fps"] >= TARGET_FPS[label] else "MISSED"
                    print(f"{name:10s} {label:14s} {'follow' if follow else 'whole':>7s} "
                          f"{100 * r['region']:6.0f}% {r['harmonics']:3d} {r['read']:8.2f} "
                          f"{r['image']:9.2f} {r['control']:11.1f} {100 * r['fc']:8.1f}% "
                          f"{r['fps']:7.1f} {ok:>7s}")


def _cpu_ms(fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` and the CPU milliseconds of the calling thread it took."""
    t0 = time.thread_time()
    out = fn(*args, **kwargs)
    return out, 1e3 * (time.thread_time() - t0)


def _children_cpu():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def stage_times(path):
    """Milliseconds of CPU of each stage of one frame, one stage after another in this thread
    (medians over the frames), and the video's fixed costs (wall): where a frame's time goes."""
    from fcgrasp.images.photo import segment_photo
    from fcgrasp.images.silhouette import PIXEL_TOLERANCE, outline_from_mask
    from fcgrasp.tracking.frames import FOLLOW_STRIDE, FRAME_NODES, Followed, search_region

    t0, k0 = time.perf_counter(), _children_cpu()
    source = open_frames(path)
    t1 = time.perf_counter()
    stream = iter(source)
    first = next(stream)[1]
    t2 = time.perf_counter()
    frames, decode = [first], []
    while True:
        c0 = time.thread_time()
        try:
            item = next(stream)
        except StopIteration:
            break
        decode.append(1e3 * (time.thread_time() - c0))
        frames.append(item[1])
    ffmpeg_in = 1e3 * (_children_cpu() - k0) / len(frames)
    fixed = {"open": 1e3 * (t1 - t0), "first frame": 1e3 * (t2 - t1)}
    results = list(track_frames(frames, mu=MU, workers=1))
    harmonics = results[0].track.contour.harmonics
    st = {k: [] for k in ("segment whole", "segment region", "outline", "EFD fit", "Followed",
                          "tracker", "JSON line", "overlay")}
    chain = [None] * FOLLOW_STRIDE
    for k, image in enumerate(frames):
        seg, ms = _cpu_ms(segment_photo, image)
        st["segment whole"].append(ms)
        last = chain[k % FOLLOW_STRIDE]
        if last is not None:
            region = search_region(last, image.shape)
            if region is not None:
                st["segment region"].append(_cpu_ms(segment_photo, image, roi=region,
                                                    silhouette=last.silhouette)[1])
        now, ms = _cpu_ms(Followed.of, seg, last)
        st["Followed"].append(ms)
        chain[k % FOLLOW_STRIDE] = now
        outline, ms = _cpu_ms(outline_from_mask, seg.mask, box=seg.box)  # as the pipeline
        st["outline"].append(ms)
        st["EFD fit"].append(_cpu_ms(Contour.from_points, outline.points, harmonics=harmonics,
                                     tolerance=PIXEL_TOLERANCE, nodes=FRAME_NODES)[1])
    for r in results:
        st["JSON line"].append(_cpu_ms(lambda: json.dumps(r.to_dict()))[1])
        st["overlay"].append(_cpu_ms(draw_overlay, r.image, r)[1])
        if r.track.index > 0:
            st["tracker"].append(1e3 * r.track.elapsed_s)
    overlays = [draw_overlay(r.image, r) for r in results]
    k0 = _children_cpu()
    with tempfile.TemporaryDirectory() as folder:
        w = VideoWriter(os.path.join(folder, "o.mp4"), fps=30)
        with w:
            write = [_cpu_ms(w.write, o)[1] for o in overlays[:-1]]
            t0 = time.perf_counter()
            w.write(overlays[-1])
        fixed["writer close"] = 1e3 * (time.perf_counter() - t0)
    ffmpeg_out = 1e3 * (_children_cpu() - k0) / len(overlays)
    out = {"decode (Python)": float(np.median(decode)), "decode (ffmpeg)": ffmpeg_in}
    out.update({k: float(np.median(v)) for k, v in st.items() if v})
    out.update({"write (Python)": float(np.median(write)), "encode (ffmpeg)": ffmpeg_out})
    return out, fixed


def stage_table(quick):
    """Table 3: where a frame's milliseconds go, stage by stage (CPU, one thread)."""
    frames = 60 if quick else 150
    print(f"\n3. Where a frame's time goes: CPU ms of each stage, run one after another in one "
          f"thread (medians over {frames} frames; 'segment region' is a followed frame's "
          "segmentation, around the object of the frame a stride before); then the video's "
          "fixed wall ms")
    with tempfile.TemporaryDirectory() as folder:
        videos = make_videos(folder, frames)
        rows = {name: stage_times(path) for name, path in videos.items()}
    names = list(rows)
    print(f"{'stage':22s}" + "".join(f"{n:>10s}" for n in names))
    print("-" * (22 + 10 * len(names)))
    for key in rows[names[0]][0]:
        print(f"{key:22s}" + "".join(f"{rows[n][0].get(key, float('nan')):10.2f}" for n in names))
    for key in rows[names[0]][1]:
        print(f"{key + ' (wall)':22s}" + "".join(f"{rows[n][1][key]:10.1f}" for n in names))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer frames and repeats")
    parser.add_argument("--pipeline", action="store_true", help="only the whole-pipeline table")
    parser.add_argument("--stages", action="store_true",
                        help="also table 3: where a frame's time goes, stage by stage")
    args = parser.parse_args()
    print(__doc__.split("\n\n")[0])
    if not args.pipeline:
        control_table(args.quick)
    pipeline_table(args.quick)
    if args.stages:
        stage_table(args.quick)


if __name__ == "__main__":
    main()
