"""Where a batch writes: its table and the parts beside it, a local file or an fsspec URL.

``OUT`` is a local path (or ``file://`` URL), written through :mod:`fcgrasp.io.atomic` (a
file appears whole or not at all), or a URL of any filesystem fsspec knows (``s3://``,
``gcs://``, ``memory://``, ...), whose objects are written whole by a single upload. The
parts are the files of the folder ``OUT.parts`` (:func:`parts_folder`): one per chunk, named
by its keys, and the resume ledger.
"""

from __future__ import annotations

import hashlib
import os

from .items import is_url
from .rows import schema

__all__ = ["Store", "parts_folder", "table_of"]


def parts_folder(out) -> str:
    """Where the parts of ``out`` are written."""
    return os.fspath(out) + ".parts"


def table_of(keys, rows):
    """The table of one row per key of ``keys``, in their order: the first of ``rows`` with
    that key (a chunk that ran twice, on a worker that died and on another, gives it twice)."""
    import pyarrow as pa

    found = {}
    for row in rows:
        found.setdefault(row["key"], row)
    return pa.Table.from_pylist([found[k] for k in keys if k in found], schema=schema())


class Store:
    """The table ``out`` and its parts.

    Raises
    ------
    ValueError
        Naming ``out``, for a URL whose filesystem fsspec does not know or cannot load.
    """

    def __init__(self, out):
        self.out = os.fspath(out)
        self.fs = None
        path = self.out
        if path.startswith("file://"):
            path = path[len("file://"):]
        elif is_url(path):
            import fsspec

            try:
                self.fs, path = fsspec.core.url_to_fs(path)
            except (ImportError, ValueError) as exc:
                raise ValueError(f"out: cannot write to {self.out!r} "
                                 f"({type(exc).__name__}: {exc})") from None
        self.path = path
        self.parts = parts_folder(path)

    def prepare(self) -> None:
        """Make the parts folder (the first write: a URL that cannot be written fails here,
        before any work).

        Raises
        ------
        ValueError
            Naming ``out``.
        """
        try:
            if self.fs is None:
                os.makedirs(self.parts, exist_ok=True)
            else:
                self.fs.makedirs(self.parts, exist_ok=True)
        except OSError as exc:
            raise ValueError(f"out: cannot write the parts folder of {self.out!r} "
                             f"({type(exc).__name__}: {exc})") from None

    def _names(self) -> list:
        if self.fs is None:
            names = os.listdir(self.parts) if os.path.isdir(self.parts) else []
        else:
            names = [p.rstrip("/").rsplit("/", 1)[-1]
                     for p in self.fs.ls(self.parts, detail=False)] \
                if self.fs.isdir(self.parts) else []
        return [os.path.join(self.parts, n) if self.fs is None else f"{self.parts}/{n}"
                for n in sorted(names) if n.endswith(".parquet") and not n.startswith(".")]

    def _read(self, path, columns=None):
        import pyarrow.parquet as pq

        if self.fs is None:
            return pq.read_table(path, columns=columns)
        with self.fs.open(path, "rb") as fh:
            return pq.read_table(fh, columns=columns)

    def _write(self, table, path) -> None:
        import pyarrow.parquet as pq

        if self.fs is None:
            from ..io.atomic import atomic_path

            with atomic_path(path, suffix=".parquet") as tmp:
                pq.write_table(table, tmp)
        else:
            with self.fs.open(path, "wb") as fh:
                pq.write_table(table, fh)

    def done_keys(self) -> set:
        """The keys of the rows the parts hold."""
        keys = set()
        for path in self._names():
            keys.update(self._read(path, columns=["key"]).column("key").to_pylist())
        return keys

    def write_part(self, rows) -> None:
        """The ``rows`` of one chunk as one part."""
        import pyarrow as pa

        name = hashlib.sha256("\0".join(r["key"] for r in rows).encode()).hexdigest()[:20]
        sep = os.sep if self.fs is None else "/"
        self._write(pa.Table.from_pylist(rows, schema=schema()),
                    f"{self.parts}{sep}part-{name}.parquet")

    def collect(self, keys, fresh=()):
        """One row per key of ``keys``, in their order, from the parts and ``fresh`` rows."""
        wanted = set(keys)

        def rows():
            for path in self._names():
                yield from (r for r in self._read(path).to_pylist() if r["key"] in wanted)
            yield from fresh
        return table_of(keys, rows())

    def write_table(self, table) -> None:
        """The whole table, to ``out``."""
        self._write(table, self.path)
