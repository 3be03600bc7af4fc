"""JSON without ``NaN``: the one place that turns non-finite numbers into ``null``."""

from __future__ import annotations

import math

__all__ = ["finite_json"]


def finite_json(value):
    """``value`` with every NaN and infinity replaced by ``None`` (JSON has no token for them;
    ``null`` means "no value"), through dicts, lists and tuples."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_json(v) for v in value]
    return value
