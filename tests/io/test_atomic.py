"""Whole-file writes: a temporary file beside the target, renamed onto it on success."""

import os

import pytest

from fcgrasp.io.atomic import atomic_path, atomic_write_bytes, atomic_write_text


def _ordinary_mode():
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _leftovers(folder):
    return [p.name for p in folder.iterdir() if p.name.startswith(".fcgrasp-")]


def test_write_text_and_bytes_whole_with_ordinary_permissions(tmp_path):
    text_path, bytes_path = tmp_path / "a.json", tmp_path / "b.bin"
    atomic_write_text(text_path, "{\"m\": \"\u00b5\"}\n")
    atomic_write_bytes(bytes_path, b"\x00\x01\xff")
    assert text_path.read_bytes() == "{\"m\": \"\u00b5\"}\n".encode("utf-8")
    assert bytes_path.read_bytes() == b"\x00\x01\xff"
    for p in (text_path, bytes_path):
        assert p.stat().st_mode & 0o777 == _ordinary_mode()  # not mkstemp's 0o600
    assert _leftovers(tmp_path) == []


def test_write_replaces_an_existing_file(tmp_path):
    path = tmp_path / "out.txt"
    path.write_text("old")
    atomic_write_text(str(path), "new")  # str paths as well as path-likes
    assert path.read_text() == "new"
    assert _leftovers(tmp_path) == []


def test_temporary_file_is_beside_the_target_with_the_suffix(tmp_path):
    target = tmp_path / "fig.png"
    with atomic_path(target, suffix=".png") as tmp:
        assert os.path.dirname(tmp) == str(tmp_path)  # same folder: the rename is atomic
        assert os.path.basename(tmp).startswith(".fcgrasp-") and tmp.endswith(".png")
        assert not target.exists()  # nothing at the target until the end
        with open(tmp, "wb") as fh:
            fh.write(b"png")
    assert target.read_bytes() == b"png"
    assert not os.path.exists(tmp)


@pytest.mark.parametrize("error", [OSError("disk full"), KeyboardInterrupt()],
                         ids=["error", "interrupt"])
def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, error):
    path = tmp_path / "out.txt"
    path.write_text("old")
    before = path.stat().st_mode
    with pytest.raises(type(error)):
        with atomic_path(path) as tmp:
            with open(tmp, "w") as fh:
                fh.write("half a fi")
            raise error
    assert path.read_text() == "old" and path.stat().st_mode == before
    assert _leftovers(tmp_path) == []


def test_a_failed_write_of_a_new_file_leaves_nothing(tmp_path, monkeypatch):
    def fail(_fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", fail)
    with pytest.raises(OSError, match="No space left"):
        atomic_write_bytes(tmp_path / "new.bin", b"data")
    assert list(tmp_path.iterdir()) == []


def test_a_missing_folder_raises_and_creates_nothing(tmp_path):
    with pytest.raises(FileNotFoundError):
        atomic_write_text(tmp_path / "no" / "such" / "out.txt", "x")
    assert list(tmp_path.iterdir()) == []


class _Terminated(BaseException):
    """Like the command line's SIGTERM: a BaseException that is not an Exception."""


def test_any_base_exception_removes_the_temporary(tmp_path):
    with pytest.raises(_Terminated):
        with atomic_path(tmp_path / "out.json") as tmp:
            with open(tmp, "w") as fh:
                fh.write("{")
            raise _Terminated()
    assert list(tmp_path.iterdir()) == []


def test_errors_name_the_users_path_never_the_temporary(tmp_path):
    target = tmp_path / "fig.png"
    with pytest.raises(OSError) as info:
        with atomic_path(target, suffix=".png") as tmp:
            raise OSError(28, "No space left on device", tmp)
    assert info.value.filename == str(target)
    assert ".fcgrasp-" not in str(info.value)
    with pytest.raises(FileNotFoundError) as info:  # mkstemp itself fails
        with atomic_path(tmp_path / "no" / "out.txt"):
            pass
    assert info.value.filename == str(tmp_path / "no" / "out.txt")
    assert _leftovers(tmp_path) == []


def test_a_symbolic_link_is_written_through(tmp_path):
    real = tmp_path / "data" / "result.json"
    real.parent.mkdir()
    real.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    atomic_write_text(link, "new")
    assert link.is_symlink() and real.read_text() == "new"
    assert _leftovers(tmp_path) == [] and _leftovers(real.parent) == []
