"""The items of a batch: files, folders, globs and manifests, local or through fsspec.

An input is a contour file or an image; a folder stands for its images and contour files
(``.csv``, ``.npy``; not ``.txt``, which data sets use for labels), a glob for the files it
matches (sorted), and a manifest for its rows. A manifest is a CSV file whose header has an
``input`` column (also spelled ``image``, ``contour`` or ``path``) and optionally ``depth``,
``roi`` (``x0 y0 x1 y1``, separated by spaces, ``;`` or ``,``) and ``gripper`` (a named
gripper or a gripper file); its relative paths are relative to the manifest. A path with a
protocol (``s3://bucket/photos/*.png``, ``file://...``) is read through fsspec, so that the
same command reads an object store where the cluster has one.
"""

from __future__ import annotations

import csv
import glob
import io
import os
from dataclasses import dataclass

__all__ = ["Item", "expand_items", "FOLDER_SUFFIXES", "MANIFEST_COLUMNS", "is_url"]

#: The files a folder stands for.
FOLDER_SUFFIXES = (".png", ".jpg", ".jpeg", ".gif", ".tif", ".tiff", ".bmp", ".csv", ".npy")
#: The names of a manifest's input column.
MANIFEST_COLUMNS = ("input", "image", "contour", "path")


@dataclass(frozen=True)
class Item:
    """One input of a batch.

    Attributes
    ----------
    input : str
        The contour file or image, as given (a local path or an fsspec URL).
    depth : str or None
        Its depth image.
    roi : (x0, y0, x1, y1) or None
        Its own region of interest (pixels), else the run's.
    gripper : Gripper or None
        Its own gripper (a manifest's ``gripper``), else the run's.
    error : str or None
        Why the item is bad before any work (a manifest cell that does not parse): its row
        is this error.
    """

    input: str
    depth: str | None = None
    roi: tuple | None = None
    gripper: object = None
    error: str | None = None


def is_url(path: str) -> bool:
    """Whether ``path`` names a protocol (``s3://...``): then fsspec reads it."""
    return "://" in str(path)


def _fs(path):
    import fsspec.core

    return fsspec.core.url_to_fs(path)


def _is_dir(path) -> bool:
    if not is_url(path):
        return os.path.isdir(path)
    fs, p = _fs(path)
    return fs.isdir(p)


def _glob(pattern) -> list:
    if not is_url(pattern):
        return [m for m in sorted(glob.glob(pattern)) if os.path.isfile(m)]
    fs, p = _fs(pattern)
    protocol = pattern.split("://", 1)[0]
    return [f"{protocol}://{m.lstrip('/') if protocol != 'file' else m}"
            for m in sorted(fs.glob(p)) if fs.isfile(m)]


def _folder(path) -> list:
    if not is_url(path):
        names = sorted(os.listdir(path))
        return [os.path.join(path, n) for n in names
                if os.path.splitext(n)[1].lower() in FOLDER_SUFFIXES
                and os.path.isfile(os.path.join(path, n))]
    return [m for m in _glob(path.rstrip("/") + "/*")
            if os.path.splitext(m)[1].lower() in FOLDER_SUFFIXES]


def _read_text(path) -> str:
    if not is_url(path):
        with open(path, encoding="utf-8") as fh:
            return fh.read()
    import fsspec

    with fsspec.open(path, "r", encoding="utf-8") as fh:
        return fh.read()


def _manifest_header(path):
    """The manifest's columns, or ``None`` when ``path`` is not a manifest (a contour file)."""
    if os.path.splitext(str(path))[1].lower() != ".csv":
        return None
    try:
        if is_url(path):
            text = _read_text(path)
        else:
            with open(path, encoding="utf-8") as fh:
                text = fh.readline()
    except (OSError, UnicodeDecodeError):
        return None  # the item's error, later
    first = next(csv.reader(io.StringIO(text)), [])
    names = [c.strip().lower() for c in first]
    return names if any(n in MANIFEST_COLUMNS for n in names) else None


def _join(base, path):
    if not path or is_url(path) or os.path.isabs(path):
        return path
    if is_url(base):
        return base.rsplit("/", 1)[0] + "/" + path
    return os.path.join(os.path.dirname(base), path)


def _roi(text):
    parts = text.replace(";", " ").replace(",", " ").split()
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 4:
        raise ValueError(f"roi: expected four numbers x0 y0 x1 y1, got {text!r}")
    return values


def _gripper(text, base):
    from ..gripper import NAMED_GRIPPERS, Gripper

    if text in NAMED_GRIPPERS:
        return Gripper.named(text)
    path = _join(base, text)
    if not os.path.isfile(path):
        raise ValueError(f"gripper: no named gripper or file {text!r} (named: "
                         f"{', '.join(NAMED_GRIPPERS)})")
    return Gripper.from_file(path)


def _manifest(path, names) -> list:
    try:
        rows = list(csv.DictReader(io.StringIO(_read_text(path))))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ValueError(f"input: cannot read the manifest {path!r} ({exc})") from None
    column = next(n for n in MANIFEST_COLUMNS if n in names)
    out = []
    for k, raw in enumerate(rows):
        row = {(key or "").strip().lower(): (value or "").strip() for key, value in raw.items()}
        name = row.get(column, "")
        if not name:
            raise ValueError(f"input: row {k + 2} of the manifest {path!r} has no {column}")
        fields = {"input": _join(path, name), "depth": _join(path, row.get("depth")) or None}
        try:
            if row.get("roi"):
                fields["roi"] = _roi(row["roi"])
            if row.get("gripper"):
                fields["gripper"] = _gripper(row["gripper"], path)
        except ValueError as exc:
            fields["error"] = f"{exc} (manifest {os.path.basename(str(path))} row {k + 2})"
        out.append(Item(**fields))
    return out


def expand_items(inputs, *, depth_for=None) -> list:
    """The items of a batch's ``inputs`` (module docstring), in order, each input once.

    Parameters
    ----------
    inputs : sequence of str or Item
    depth_for : callable, optional
        ``depth_for(path) -> depth path`` for the items without a depth of their own (the
        command line's ``--depth-pattern``); a ``ValueError`` it raises is that item's error.
        Files that are another item's depth image are not items themselves.

    Raises
    ------
    ValueError
        Naming ``input``: a pattern that matches nothing, a folder with no inputs, a
        manifest that cannot be read.
    """
    items = []
    for entry in inputs:
        if isinstance(entry, Item):
            items.append(entry)
            continue
        entry = os.fspath(entry)
        if _is_dir(entry):
            found = _folder(entry)
            if not found:
                raise ValueError(f"input: no image or contour file in the folder {entry!r}")
            items += [Item(p) for p in found]
        elif any(c in entry for c in "*?[") and not (not is_url(entry) and os.path.exists(entry)):
            found = _glob(entry)
            if not found:
                raise ValueError(f"input: no file matches {entry!r}")
            items += [Item(p) for p in found]
        else:
            names = _manifest_header(entry)
            items += _manifest(entry, names) if names else [Item(entry)]
    if depth_for is not None:
        items = _with_depths(items, depth_for)
    out, seen = [], set()
    for item in items:
        key = item.input if is_url(item.input) else os.path.normpath(item.input)
        if key not in seen:
            seen.add(key)
            out.append(item)
    return out


def _with_depths(items, depth_for) -> list:
    out = []
    for item in items:
        if item.depth is not None or item.error is not None:
            out.append(item)
            continue
        try:
            out.append(Item(item.input, depth_for(item.input), item.roi, item.gripper))
        except ValueError as exc:
            out.append(Item(item.input, None, item.roi, item.gripper, error=str(exc)))
    depths = {os.path.normpath(i.depth) for i in out if i.depth and not is_url(i.depth)}
    depths |= {i.depth for i in out if i.depth and is_url(i.depth)}
    return [i for i in out if (i.input if is_url(i.input) else os.path.normpath(i.input))
            not in depths]
