"""One table row per item: the Parquet schema of ``fcgrasp batch`` and the rows of its JSON.

A row is flat where a data-set user filters (``status``, ``force_closure``, ``quality``,
``executable``) and nested where a grasp has structure (contacts, the gripper's rectangle,
constraints). ``json`` holds the item's whole ``fcgrasp synth --json`` payload (image objects,
fit, gripper score), so nothing the single-input command reports is lost. Points and normals
are ``(x, y)`` in the input's coordinates (pixels for images), angles in degrees
(``docs/conventions.md``). A bad item has ``status = "error"``, its ``error`` and nulls.
"""

from __future__ import annotations

import json

from ..io.jsonsafe import finite_json

__all__ = ["SCHEMA_FIELDS", "schema", "grasp_row", "error_row", "ERROR"]

#: The status of an item that could not be read, fitted or grasped.
ERROR = "error"

#: Column name -> pyarrow type (as text, so this module does not import pyarrow).
SCHEMA_FIELDS = {
    "input": "string", "key": "string", "settings": "string", "depth": "string",
    "status": "string", "reason": "string", "error": "string",
    "force_closure": "bool", "quality": "float64", "opening": "float64", "mu": "float64",
    "law": "string", "iterations": "int64", "harmonics": "int64", "contour_length": "float64",
    "s": "list<float64>", "fraction": "list<float64>", "points": "list<list<float64>>",
    "normals": "list<list<float64>>", "theta_deg": "list<float64>",
    "violated": "list<string>", "constraints": "list<constraint>",
    "gripper": "string", "executable": "bool", "lift_force": "float64",
    "pregrasp_opening": "float64", "rectangle": "list<list<float64>>",
    "n_objects": "int64", "segmentation": "string",
    "load_s": "float64", "synth_s": "float64", "total_s": "float64", "cpu_s": "float64",
    "worker": "string",
    "epsilon": "float64", "kind": "string", "json": "string",
}


def schema():
    """The pyarrow schema of the rows."""
    import pyarrow as pa

    vec = pa.list_(pa.float64())
    constraint = pa.struct([("name", pa.string()), ("holds", pa.bool_()), ("value", vec),
                            ("limit", pa.float64())])
    types = {"string": pa.string(), "bool": pa.bool_(), "float64": pa.float64(),
             "int64": pa.int64(), "list<float64>": vec, "list<list<float64>>": pa.list_(vec),
             "list<string>": pa.list_(pa.string()), "list<constraint>": pa.list_(constraint)}
    return pa.schema([(name, types[t]) for name, t in SCHEMA_FIELDS.items()])


def _base(item, key, settings_hash) -> dict:
    row = dict.fromkeys(SCHEMA_FIELDS)
    row.update(input=item.input, key=key, settings=settings_hash, depth=item.depth)
    return row


def error_row(item, key, settings_hash, message: str, *, load_s=0.0, worker=None) -> dict:
    """The row of an item that gave no grasp value: its ``error``."""
    row = _base(item, key, settings_hash)
    row.update(status=ERROR, error=str(message), force_closure=False, load_s=float(load_s),
               total_s=float(load_s), worker=worker)
    return row


def _constraint(c: dict) -> dict:
    value = c.get("value")
    value = [float(v) for v in value] if isinstance(value, list) else \
        ([] if value is None else [float(value)])
    limit = c.get("limit")
    return {"name": c["name"], "holds": bool(c["holds"]), "value": value,
            "limit": None if limit is None else float(limit)}


def grasp_row(item, key, settings_hash, payload: dict, *, load_s: float, synth_s: float,
              worker=None) -> dict:
    """The row of a grasp from its JSON ``payload`` (:func:`fcgrasp.batch.job.item_payload`)."""
    row = _base(item, key, settings_hash)
    contacts = payload["contacts"]
    contour = payload.get("contour") or {}  # a grasp across a rim or in a hole has none
    row.update(status=payload["status"], reason=payload["reason"],
               force_closure=bool(payload["force_closure"]), quality=payload["quality"],
               opening=payload["opening"], mu=payload["mu"], law=payload.get("law"),
               iterations=payload.get("iterations"), harmonics=contour.get("harmonics"),
               contour_length=contour.get("length"),
               s=[c["s"] for c in contacts], fraction=[c["fraction"] for c in contacts],
               points=[c["point"] for c in contacts], normals=[c["normal"] for c in contacts],
               theta_deg=[c["theta_deg"] for c in contacts],
               violated=list(payload.get("violated", [])),
               constraints=[_constraint(c) for c in payload.get("constraints", [])],
               load_s=float(load_s), synth_s=float(synth_s),
               total_s=float(load_s) + float(synth_s), worker=worker,
               json=json.dumps(finite_json(payload), allow_nan=False, sort_keys=True))
    g = payload.get("gripper")
    if g is not None:
        described = {k: g.get(k) for k in ("name", "kind", "max_opening", "jaw", "clearance",
                                           "jaw_depth", "finger_radius")}
        score = g.get("score") or {}
        row.update(gripper=json.dumps(described, sort_keys=True),
                   executable=g.get("executable", bool(payload["force_closure"])),
                   lift_force=score.get("lift_force"), pregrasp_opening=g["opening"],
                   rectangle=g["rectangle"])
    row.update(epsilon=payload.get("epsilon"), kind=payload.get("kind", "external"))
    image = payload.get("image")
    if image is not None:
        row.update(n_objects=image["n_objects"], segmentation=image["segmentation"])
    return row
