"""An input named by an fsspec URL, as a local file for the readers (on the worker).

The readers of :mod:`fcgrasp.io.inputs` take local paths; an input ``s3://...`` (any
protocol fsspec knows) is copied to a temporary file with the same suffix for the time of its
job. ``file://`` URLs and plain paths are read where they are.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile

from .items import is_url

__all__ = ["fetch_local"]


def _local_name(url: str) -> str | None:
    if url.startswith("file://"):
        return url[len("file://"):]
    return None


@contextlib.contextmanager
def fetch_local(*paths):
    """Yield the local paths of ``paths`` (``None`` stays ``None``), copying URLs to a
    temporary folder removed afterwards.

    Raises
    ------
    ValueError
        Naming ``input``, for a URL that cannot be read.
    """
    if not any(p is not None and is_url(p) and _local_name(p) is None for p in paths):
        yield tuple(_local_name(p) or p if p is not None else None for p in paths)
        return
    import fsspec

    folder = tempfile.mkdtemp(prefix="fcgrasp-batch-")
    try:
        out = []
        for k, p in enumerate(paths):
            if p is None or not is_url(p) or _local_name(p) is not None:
                out.append(_local_name(p) or p if p is not None else None)
                continue
            local = os.path.join(folder, f"{k}{os.path.splitext(p)[1]}")
            try:
                with fsspec.open(p, "rb") as src, open(local, "wb") as dst:
                    shutil.copyfileobj(src, dst)
            except (OSError, ValueError) as exc:
                raise ValueError(f"input: cannot read {p!r} ({type(exc).__name__}: "
                                 f"{exc})") from None
            out.append(local)
        yield tuple(out)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
