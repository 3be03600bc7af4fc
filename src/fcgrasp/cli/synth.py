"""``fcgrasp synth`` and ``fcgrasp demo``: a force-closure grasp on an outline."""

from __future__ import annotations

import math
import os

from .common import (EXIT_GRASP, EXIT_NO_GRASP, UsageError, add_law_options,
                     add_segmentation_options, arc, check_output,
                     fractions, gain, number, positive_int, roi, write_json)

__all__ = ["register", "run_synth", "run_demo", "summary", "constraints_from_args"]


def register(sub, _options=None) -> None:
    from ..synthesis.synthesize import DEFAULT_STARTS

    synth = sub.add_parser("synth", help="find a force-closure grasp on an outline")
    synth.add_argument("input", metavar="INPUT",
                       help="contour file (.csv x,y rows or .npy (N, 2)) or image")
    synth.add_argument("--start", type=fractions, metavar="F1,F2",
                       help="one start pair, fractions of the perimeter in [0, 1)")
    synth.add_argument("--starts", type=positive_int, metavar="N",
                       help=f"number of spread starts (default {DEFAULT_STARTS})")
    synth.add_argument("--harmonics", type=positive_int, metavar="H",
                       help="EFD harmonics (default: chosen from the fit)")
    img = synth.add_argument_group("image inputs")
    img.add_argument("--roi", type=roi, metavar="X0,Y0,X1,Y1",
                     help="search the object in this region only (pixels)")
    img.add_argument("--depth", metavar="FILE",
                     help="depth image of the same size: what stands above the table plane")
    img.add_argument("--scale", type=number, metavar="MM_PER_PX",
                     help="also report lengths in millimetres")
    add_segmentation_options(img)
    add_constraint_options(synth)
    add_law_options(synth)
    synth.set_defaults(handler=run_synth)

    demo = sub.add_parser("demo", help="the phone example of the paper's Fig. 5")
    add_law_options(demo)
    demo.set_defaults(plot="fcgrasp-demo.png", handler=run_demo)


def add_constraint_options(p) -> None:
    """The constraint options of Section V (``synth``, and the commands built on it)."""
    cons = p.add_argument_group("constraints (Section V)")
    cons.add_argument("--max-opening", type=number, metavar="D",
                      help="maximal finger opening d_max (hard)")
    cons.add_argument("--opening-goal", type=number, metavar="D",
                      help="opening the d_max constraint drives to (default d_max / 2)")
    cons.add_argument("--min-opening", type=number, metavar="D",
                      help="minimal finger opening (hard)")
    cons.add_argument("--prefer-center", action="store_true",
                      help="rank grasps by how near their midpoint is to the centroid (soft)")
    cons.add_argument("--prefer-flat", action="store_true",
                      help="rank grasps by low curvature at the contacts (soft)")
    cons.add_argument("--avoid", type=arc, action="append", metavar="F1:F2",
                      help="keep the contacts out of this arc of perimeter fractions "
                      "(repeatable; F2 < F1 wraps through 0)")
    cons.add_argument("--gain", type=gain, action="append", metavar="NAME=G",
                      help="gain of a constraint as a multiple of the force-closure gain "
                      "(> 1, eq. (20)); NAME in max_opening, min_opening, avoid, center, flat")


def summary(grasp, title: str) -> str:
    lines = [f"{title}: {'force closure' if grasp.force_closure else 'NO force closure'} "
             f"({grasp.status}: {grasp.reason})",
             f"  quality m = {grasp.quality:.4f}   mu = {grasp.mu:g} "
             f"(alpha = {math.degrees(grasp.alpha):.2f} deg)   law = {grasp.law}",
             f"  iterations = {grasp.iterations} (all {grasp.n_starts} starts: "
             f"{grasp.total_iterations})   time = {1e3 * grasp.elapsed_s:.2f} ms",
             f"  opening = {grasp.opening:.6g}   contour: length {grasp.contour.length:.6g}, "
             f"{grasp.contour.harmonics} harmonics"]
    for c in grasp.constraints:
        limit = "" if c["limit"] is None else f" (limit {c['limit']})"
        value = c["value"]
        value = ", ".join(f"{v:.4g}" for v in value) if isinstance(value, list) else f"{value:.6g}"
        lines.append(f"  constraint {c['name']}: {value}{limit} "
                     f"{'holds' if c['holds'] else 'VIOLATED'}")
    for i in range(2):
        p, n = grasp.points[i], grasp.normals[i]
        lines.append(f"  contact {i + 1}: s/L = {grasp.fractions[i]:.4f}  point = "
                     f"({p[0]:.6g}, {p[1]:.6g})  normal = ({n[0]:.4f}, {n[1]:.4f})  "
                     f"theta = {math.degrees(grasp.theta[i]):.3f} deg")
    return "\n".join(lines)


def image_report(traced, grasp, scale=None) -> dict:
    """The JSON fields of an image input: objects found, segmentation, millimetres."""
    rows, cols = traced.image_shape
    out = {"image": {"width": int(cols), "height": int(rows), "n_objects": int(traced.n_objects),
                     "segmentation": traced.method,
                     "fit_rms_px": float(grasp.contour.fit_residual or 0.0)}}
    if scale is not None:
        out["scale_mm_per_px"] = float(scale)
        out["opening_mm"] = grasp.opening * scale
        out["contour_length_mm"] = grasp.contour.length * scale
    return out


def _report(grasp, args, title: str, traced=None) -> int:
    payload = grasp.to_dict()
    scale = getattr(args, "scale", None)
    if traced is not None:
        payload.update(image_report(traced, grasp, scale))
    elif scale is not None:
        payload["scale_mm_per_px"] = float(scale)
        payload["opening_mm"] = grasp.opening * scale
    if args.json:
        write_json(args.json, payload)
    if args.plot:
        from ..plots import plot_overlay, plot_synthesis, save_figure

        if traced is not None:
            from matplotlib.figure import Figure

            from ..images.pipeline import read_color_image

            fig = Figure(figsize=(9, 7), layout="constrained")
            plot_overlay(read_color_image(args.input), grasp, outline=traced.outline,
                         ax=fig.subplots())
        else:
            fig = plot_synthesis(grasp)
        save_figure(fig, args.plot)
    if args.json != "-":
        print(summary(grasp, title))
        if traced is not None:
            print(f"  image: {traced.n_objects} object(s) found, segmentation {traced.method}, "
                  f"fit RMS {grasp.contour.fit_residual:.2f} px")
        if scale is not None:
            print(f"  opening = {grasp.opening * scale:.4g} mm at {scale:g} mm/px")
        if args.plot:
            print(f"  figure: {args.plot}")
    return EXIT_GRASP if grasp.force_closure else EXIT_NO_GRASP


def run_synth(args) -> int:
    from ..io.inputs import load_input
    from ..synthesis import synthesize

    check_output(args.json, "--json")
    check_output(args.plot, "--plot")
    if args.start is not None and args.starts is not None:
        raise UsageError("--start: give either --start or --starts, not both")
    if args.scale is not None and args.scale <= 0:
        raise UsageError(f"--scale: expected a positive number of mm per pixel, got {args.scale:g}")
    constraints = constraints_from_args(args)
    contour, traced = load_input(args.input, harmonics=args.harmonics, depth=args.depth,
                                 roi=args.roi, height_threshold=args.height_threshold,
                                 colour_threshold=args.colour_threshold)
    grasp = synthesize(contour, mu=args.mu, start=args.start, starts=args.starts,
                       law=args.law, target_quality=args.target_quality,
                       max_iter=args.max_iter, constraints=constraints)
    return _report(grasp, args, os.path.basename(args.input), traced)


def constraints_from_args(args) -> list:
    from ..closure import constraints as c

    gains = {}
    for name, value in args.gain or []:
        if name not in c.GAIN_NAMES:
            raise UsageError(f"--gain: unknown constraint {name!r}, expected one of "
                             f"{', '.join(c.GAIN_NAMES)}")
        gains[name] = value

    def kw(name):
        return {"gain": gains[name]} if name in gains else {}

    out = []
    if args.opening_goal is not None and args.max_opening is None:
        raise UsageError("--opening-goal: needs --max-opening")
    if args.max_opening is not None:
        out.append(c.MaxOpening(args.max_opening, goal=args.opening_goal, **kw("max_opening")))
    if args.min_opening is not None:
        out.append(c.MinOpening(args.min_opening, **kw("min_opening")))
    for f0, f1 in args.avoid or []:
        out.append(c.AvoidArc(f0, f1, **kw("avoid")))
    if args.prefer_center:
        out.append(c.NearCenter(**kw("center")))
    if args.prefer_flat:
        out.append(c.LowCurvature(**kw("flat")))
    unused = set(gains) - {x.name for x in out}
    if unused:
        raise UsageError(f"--gain: no {sorted(unused)[0]} constraint was given")
    return out


def run_demo(args) -> int:
    from ..geometry.contour import Contour
    from ..geometry.shapes import phone_outline
    from ..synthesis import synthesize

    check_output(args.json, "--json")
    check_output(args.plot, "--plot")
    contour = Contour.from_points(phone_outline(), harmonics=32)
    grasp = synthesize(contour, mu=args.mu, start=(0.12, 0.55), law=args.law,
                       target_quality=args.target_quality, max_iter=args.max_iter)
    return _report(grasp, args, "demo (phone-like outline, 32 harmonics)")


