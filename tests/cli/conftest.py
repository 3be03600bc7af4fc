"""Fixtures of the command-line tests: input files, and a guard that no work starts."""

import numpy as np
import pytest

from common import blob_points


class WorkStarted(AssertionError):
    """A command began reading inputs or computing before refusing its options."""


@pytest.fixture
def no_work(monkeypatch):
    """Make every entry point of a command's work fail the test if it is called."""
    import fcgrasp.evaluation
    import fcgrasp.io.frames
    import fcgrasp.io.inputs
    import fcgrasp.manipulator
    import fcgrasp.synthesis

    def refuse(*args, **kwargs):
        raise WorkStarted("the command started working before refusing its options")

    for module, name in [(fcgrasp.io.inputs, "load_input"), (fcgrasp.io.inputs, "load_contour"),
                         (fcgrasp.synthesis, "synthesize"), (fcgrasp.io.frames, "open_frames"),
                         (fcgrasp.evaluation, "evaluate_cornell"),
                         (fcgrasp.evaluation, "evaluate_silhouettes"),
                         (fcgrasp.manipulator, "reach"), (fcgrasp.manipulator, "load_robot")]:
        monkeypatch.setattr(module, name, refuse)


def _write_csv(path, points):
    path.write_text("x,y\n" + "\n".join(f"{x},{y}" for x, y in points) + "\n")
    return path


@pytest.fixture
def write_csv():
    """``write_csv(path, points)``: a contour file with a header line."""
    return _write_csv


@pytest.fixture
def blob_csv(tmp_path):
    return _write_csv(tmp_path / "blob.csv", blob_points(300))


@pytest.fixture
def leftovers():
    """``leftovers(folder)``: the hidden temporary outputs left in ``folder`` and below."""
    return lambda folder: sorted(str(p) for p in folder.rglob(".fcgrasp-*"))


@pytest.fixture
def ellipse_png(tmp_path):
    from PIL import Image

    img = np.zeros((120, 160), dtype=np.uint8)
    yy, xx = np.mgrid[:120, :160]
    img[((xx - 80) / 50.0) ** 2 + ((yy - 60) / 30.0) ** 2 <= 1] = 255
    path = tmp_path / "ellipse.png"
    Image.fromarray(img).save(path)
    return path
