"""The one progress line."""

import io

import pytest

from fcgrasp.io.progress import Progress


def test_progress_line():
    stream = io.StringIO()
    p = Progress(10, stream=stream, interval=0.0)
    for _ in range(3):
        p.update()
    p.close()
    text = stream.getvalue()
    assert text.startswith("\r") and "3/10 frames" in text and text.endswith("\n")
    quiet = io.StringIO()
    q = Progress(None, enabled=False, stream=quiet)
    q.update()
    q.close()
    assert quiet.getvalue() == ""
    unknown = io.StringIO()
    u = Progress(None, stream=unknown, interval=0.0)
    u.update(4)
    u.close()
    assert "4 frames" in unknown.getvalue()


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_enabled_on_a_terminal_only_by_default():
    for stream, shown in ((io.StringIO(), False), (_Terminal(), True)):
        p = Progress(2, enabled=None, stream=stream, interval=0.0, label="eval", unit="photos")
        p.update(note="pcd0100")
        p.update(note="pcd0101")
        p.close()
        assert ("2/2 photos" in stream.getvalue()) is shown


def test_notes_and_redraws():
    stream = io.StringIO()
    p = Progress(3, stream=stream, interval=0.0, label="cornell", unit="photos")
    p.update(note="a-long-image-name")
    p.update(note="b")
    p.close()
    lines = stream.getvalue().split("\r")[1:]
    assert "a-long-image-name" in lines[0] and "b" in lines[1]
    assert len(lines[1]) == len(lines[0])  # a shorter line covers the longer one
    assert "a-long" not in lines[-1] and lines[-1].rstrip().endswith("/s")
    slow = io.StringIO()
    s = Progress(100, stream=slow, interval=3600.0)
    for _ in range(100):
        s.update()
    assert slow.getvalue().count("\r") == 1  # at most one redraw per interval
    with pytest.raises(ValueError, match="interval"):
        Progress(interval=-1.0)


def test_docstring_examples():
    import doctest

    import fcgrasp.io.progress

    result = doctest.testmod(fcgrasp.io.progress)
    assert result.attempted > 0 and result.failed == 0
