"""The synthesis options of a command line as the library's per-item settings.

``fcgrasp synth`` and ``fcgrasp batch`` run the same job on each input
(:func:`fcgrasp.batch.job.grasp_item`); this is where their options become its
:class:`~fcgrasp.batch.job.Settings`.
"""

from __future__ import annotations

from .objects import object_kwargs

__all__ = ["settings_from_args"]


def settings_from_args(args, constraints, gripper):
    """:class:`~fcgrasp.batch.job.Settings` from parsed ``synth``/``batch`` options, the
    ``constraints`` they give (:func:`fcgrasp.cli.synth.constraints_from_args`) and the
    ``gripper`` (:func:`fcgrasp.cli.gripper.gripper_from_args`)."""
    from ..batch.job import Settings

    return Settings(mu=args.mu, start=args.start, starts=args.starts, law=args.law,
                    target_quality=args.target_quality, max_iter=args.max_iter,
                    constraints=tuple(constraints), gripper=gripper,
                    rank=getattr(args, "rank", "auto"), harmonics=args.harmonics,
                    roi=args.roi, height_threshold=args.height_threshold,
                    colour_threshold=args.colour_threshold, choice=object_kwargs(args),
                    scale=getattr(args, "scale", None),
                    holes=bool(getattr(args, "holes", False)))
