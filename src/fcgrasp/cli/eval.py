"""``fcgrasp eval cornell DIR`` and ``fcgrasp eval silhouettes DIR``."""

from __future__ import annotations

import math

from .common import UsageError, add_segmentation_options, check_output, number, write_json

__all__ = ["register", "run"]


def register(sub, _options=None) -> None:
    ev = sub.add_parser("eval", help="evaluate the pipeline on a folder of real images")
    ev.add_argument("dataset", choices=["cornell", "silhouettes"],
                    help="cornell: photos scored against labelled grasp rectangles; "
                    "silhouettes: the fraction with a force-closure grasp")
    ev.add_argument("folder", metavar="DIR")
    ev.add_argument("--mu", type=number, default=0.364, help="friction coefficient")
    ev.add_argument("--max-opening", type=number, default=100.0, metavar="PX",
                    help="cornell: the gripper's maximal opening in pixels (default 100)")
    ev.add_argument("--center", type=number, default=0.5, metavar="K",
                    help="cornell: prefer grasps whose midpoint is within K R of the centroid "
                    "(default 0.5; 0: off)")
    ev.add_argument("--no-depth", action="store_true",
                    help="cornell: ignore the depth images (pcdNNNNd.tiff); by default they "
                    "are used where present")
    add_segmentation_options(ev, prefix="cornell: ")
    ev.add_argument("--figures", metavar="DIR", help="write an overlay per image here")
    ev.add_argument("--json", metavar="PATH", help="write the report as JSON ('-': stdout)")
    ev.set_defaults(handler=run)


def _fmt(v, spec):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def run(args) -> int:
    from ..evaluation import evaluate_cornell, evaluate_silhouettes

    check_output(args.json, "--json")
    if args.max_opening is not None and args.max_opening <= 0:
        raise UsageError(f"--max-opening: expected a positive number, got {args.max_opening:g}")
    if args.center < 0:
        raise UsageError(f"--center: expected a number >= 0, got {args.center:g}")
    if args.dataset != "cornell":
        for flag, value in (("--height-threshold", args.height_threshold),
                            ("--colour-threshold", args.colour_threshold)):
            if value is not None:
                raise UsageError(f"{flag}: applies to eval cornell only (silhouettes are "
                                 "binary images)")
    if args.dataset == "cornell":
        thresholds = {k: v for k, v in (("height_threshold", args.height_threshold),
                                        ("colour_threshold", args.colour_threshold))
                      if v is not None}
        rep = evaluate_cornell(args.folder, mu=args.mu, max_opening=args.max_opening,
                               center=args.center, use_depth=not args.no_depth,
                               figures=args.figures, **thresholds)
    else:
        rep = evaluate_silhouettes(args.folder, mu=args.mu, figures=args.figures)
    if args.json:
        write_json(args.json, rep.to_dict())
    if args.json == "-":
        return 0
    lines = []
    if args.dataset == "cornell":
        lines.append(f"{'image':10s} {'correct':>7s} {'FC':>3s} {'m':>6s} {'opening':>8s} "
                     f"{'IoU':>5s} {'angle':>6s} {'H':>4s} {'ms':>7s}  status")
        for r in rep.images:
            lines.append(f"{r.name:10s} {'yes' if r.correct else 'no':>7s} "
                         f"{'y' if r.force_closure else 'n':>3s} {_fmt(r.quality, '6.3f')} "
                         f"{_fmt(r.opening, '8.1f')} {_fmt(r.iou, '5.2f')} "
                         f"{_fmt(r.angle_deg, '6.1f')} {r.harmonics:4d} {r.elapsed_ms:7.1f}  "
                         f"{r.status}{': ' + r.error if r.error else ''}")
        lines.append(f"success (rectangle metric): {rep.success_rate:.1%} of {len(rep.images)} "
                     f"photos; force closure {rep.force_closure_rate:.1%}; time per image "
                     f"median {rep.median_ms:.1f} ms, max {rep.max_ms:.1f} ms "
                     f"(max opening {args.max_opening:g} px, centre {args.center:g} R, "
                     f"depth {'off' if args.no_depth else 'on'}, thresholds: height "
                     f"{rep.settings['height_threshold']:g}, colour "
                     f"{rep.settings['colour_threshold']:g})")
    else:
        lines.append(f"{'image':22s} {'FC':>3s} {'m':>6s} {'H':>4s} {'ms':>7s}  status")
        for r in rep.images:
            lines.append(f"{r.name:22s} {'y' if r.force_closure else 'n':>3s} "
                         f"{_fmt(r.quality, '6.3f')} {r.harmonics:4d} {r.elapsed_ms:7.1f}  "
                         f"{r.status}{': ' + r.error if r.error else ''}")
        fails = [r for r in rep.images if not r.force_closure]
        lines.append(f"force closure: {rep.force_closure_rate:.1%} of {len(rep.images)} "
                     f"silhouettes (mu = {args.mu:g}); {len(fails)} failed; time per image "
                     f"median {rep.median_ms:.1f} ms, max {rep.max_ms:.1f} ms")
    print("\n".join(lines))
    return 0
