"""Time of the whole image pipeline per image, by stage, on the shared data.

Run:  python3 benchmarks/bench_images.py [DATA_DIR]

DATA_DIR defaults to ../shared/data beside the repository (Cornell photos and
MPEG-7 silhouettes; not shipped with fcgrasp). Prints median and p90 per stage:
read (the photo and, for Cornell, its depth image), segmentation (colour and
depth cues, as ``fcgrasp eval cornell`` does), tracing, EFD fit (harmonics
chosen against the noise), synthesis (the evaluation's policy with
the cornell gripper for the photos). Target: under 100 ms per image.
"""

from __future__ import annotations

import os

# BLAS on one thread, as the command line runs it (fcgrasp.cli.main.BLAS_THREADS): set
# before numpy is imported
for _name in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import glob
import os
import sys
import time

import numpy as np

import fcgrasp
from fcgrasp.gripper import Gripper
from fcgrasp.synthesis.choice import grasp_for_gripper
from fcgrasp.images.photo import read_depth, segment_photo
from fcgrasp.io.images import read_color_image
from fcgrasp.images.pipeline import noise_tolerance
from fcgrasp.images.silhouette import outline_from_mask

STAGES = ("read", "segment", "trace", "fit", "synthesis")


def run(files, photo: bool):
    rows = []
    for f in files:
        t = [time.perf_counter()]
        img = read_color_image(f)
        depth_path = f[:-5] + "d.tiff"
        depth = (read_depth(depth_path, img.shape[:2])
                 if photo and os.path.isfile(depth_path) else None)
        t.append(time.perf_counter())
        seg = segment_photo(img, depth=depth)
        t.append(time.perf_counter())
        outline = outline_from_mask(seg.mask, box=seg.box)  # as contour_from_segmentation
        t.append(time.perf_counter())
        contour = fcgrasp.Contour.from_points(outline.points,
                                              tolerance=noise_tolerance(outline.points))
        t.append(time.perf_counter())
        if photo:
            grasp_for_gripper(contour, mu=0.364, gripper=Gripper.named("cornell"))
        else:
            fcgrasp.synthesize(contour, mu=0.364)
        t.append(time.perf_counter())
        rows.append(np.diff(t) * 1e3)
    return np.array(rows)


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "data")
    sets = {"Cornell photos": (sorted(glob.glob(os.path.join(root, "cornell", "pcd*r.png"))), True),
            "MPEG-7 silhouettes": (sorted(glob.glob(os.path.join(root, "mpeg7", "*.gif"))), False)}
    if not any(files for files, _ in sets.values()):
        print(f"no data under {root}: pass the folder holding cornell/ and mpeg7/")
        return
    run(sets["MPEG-7 silhouettes"][0][:3] or sets["Cornell photos"][0][:3],
        not sets["MPEG-7 silhouettes"][0])  # warm up the compiled kernels
    print(f"{'data':20s} {'images':>6s} " + " ".join(f"{s:>10s}" for s in STAGES)
          + f" {'total':>9s} {'p90':>7s}   (ms, median per image; target total < 100)")
    for name, (files, photo) in sets.items():
        if not files:
            continue
        ms = run(files, photo)
        total = ms.sum(axis=1)
        print(f"{name:20s} {len(files):6d} " + " ".join(f"{v:10.1f}" for v in np.median(ms, axis=0))
              + f" {np.median(total):9.1f} {np.percentile(total, 90):7.1f}")


if __name__ == "__main__":
    main()
