"""Reading outlines: contour files (.csv, .txt, .npy) and images."""

import numpy as np
import pytest
from PIL import Image

from fcgrasp import Contour
from fcgrasp.io.inputs import CONTOUR_SUFFIXES, load_contour, load_input, read_points
from common import ellipse_points

POINTS = ellipse_points(3.0, 2.0, 40) + [10.0, -5.0]


def _csv(path, rows, header=None, sep=","):
    lines = ([header] if header else []) + [sep.join(repr(float(v)) for v in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("header", [None, "x,y", "X , Y"])
def test_csv_with_or_without_a_header(tmp_path, header):
    pts = read_points(_csv(tmp_path / "c.csv", POINTS, header))
    assert pts.shape == (40, 2) and pts.dtype == float
    np.testing.assert_array_equal(pts, POINTS)  # repr round-trips the floats


def test_txt_with_white_space_comments_and_blank_lines(tmp_path):
    path = tmp_path / "c.TXT"  # the suffix in any case
    body = "\n".join(f"{float(x)!r}\t {float(y)!r}" for x, y in POINTS)
    path.write_text("# traced by hand\n\n" + body + "\n\n  # end\n")
    np.testing.assert_array_equal(read_points(path), POINTS)


def test_npy(tmp_path):
    np.save(tmp_path / "c.npy", POINTS)
    np.testing.assert_array_equal(read_points(tmp_path / "c.npy"), POINTS)
    np.testing.assert_array_equal(read_points(str(tmp_path / "c.npy")), POINTS)


def test_an_empty_csv_gives_no_points(tmp_path):
    (tmp_path / "c.csv").write_text("x,y\n")
    assert read_points(tmp_path / "c.csv").shape == (0, 2)


@pytest.mark.parametrize("name,content,match", [
    ("missing.csv", None, r"^input: no such file '.*missing\.csv'"),
    ("shape.xyz", "1 2\n", r"^input: unsupported file type '\.xyz', expected one of "
                           r"\.csv, \.txt, \.npy, .*\.png"),
    ("text.csv", "x,y\n1,2\nfoo,bar\n", r"^input: line 3 of '.*text\.csv' is not two numbers: "
                                        r"'foo,bar'"),
    ("three.csv", "1,2\n3,4,5\n", r"^input: line 2 of '.*three\.csv' has 3 values, expected 2"),
    ("one.txt", "1 2\n3\n", r"^input: line 2 of .* has 1 values, expected 2"),
    ("latin1.csv", "x,y\n1,2\n\xb5,3\n".encode("latin-1"), r"^input: cannot read '.*latin1\.csv' "
                                                          r"\(UnicodeDecodeError\)"),
    ("junk.npy", b"not an npy file", r"^input: cannot read '.*junk\.npy' as \.npy"),
])
def test_bad_files_raise_value_error_naming_the_input(tmp_path, name, content, match):
    path = tmp_path / name
    if isinstance(content, str):
        path.write_text(content)
    elif content is not None:
        path.write_bytes(content)
    with pytest.raises(ValueError, match=match):
        read_points(path)


def test_a_pickled_npy_is_refused(tmp_path):
    np.save(tmp_path / "obj.npy", np.array([{"x": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(ValueError, match=r"^input: cannot read .*obj\.npy' as \.npy"):
        read_points(tmp_path / "obj.npy")


def test_contour_suffixes_are_the_ones_read():
    assert CONTOUR_SUFFIXES == (".csv", ".txt", ".npy")


def test_load_contour_from_a_file_in_its_coordinates(tmp_path):
    contour = load_contour(_csv(tmp_path / "c.csv", ellipse_points(3.0, 2.0, 200) + [10, -5]),
                           harmonics=4)
    assert isinstance(contour, Contour) and contour.harmonics == 4
    np.testing.assert_allclose(contour.centroid, [10.0, -5.0], atol=1e-6)


def test_load_contour_errors_name_the_input(tmp_path):
    few = _csv(tmp_path / "few.csv", ellipse_points(2, 1, 7))
    with pytest.raises(ValueError, match=r"^input: .*at least 8 distinct points"):
        load_contour(few)
    with pytest.raises(ValueError, match=r"^input: no such file '.*gone\.png'"):
        load_contour(tmp_path / "gone.png")


def _silhouette(path):
    yy, xx = np.mgrid[:60, :80]
    Image.fromarray(255 * ((((xx - 40) / 25.0) ** 2 + ((yy - 30) / 12.0) ** 2) <= 1)
                    .astype(np.uint8)).save(path)
    return path


def test_load_input_of_an_image_gives_its_tracing(tmp_path):
    contour, traced = load_input(_silhouette(tmp_path / "s.png"))
    assert traced is not None and traced.contour is contour
    assert traced.image_shape == (60, 80) and traced.n_objects == 1
    np.testing.assert_allclose(contour.centroid, [40.0, 30.0], atol=0.5)  # x = col, y = row


def test_load_input_of_a_contour_file_has_no_tracing(tmp_path):
    contour, traced = load_input(_csv(tmp_path / "c.csv", POINTS))
    assert traced is None and isinstance(contour, Contour)


@pytest.mark.parametrize("kwargs,match", [
    ({"depth": "d.tiff"}, r"^depth: --depth and --roi apply to image inputs only"),
    ({"roi": (0, 0, 5, 5)}, r"^depth: --depth and --roi apply to image inputs only"),
    ({"height_threshold": 5.0}, r"^height_threshold: applies to image inputs only"),
    ({"colour_threshold": 5.0}, r"^colour_threshold: applies to image inputs only"),
])
def test_image_options_on_a_contour_file_are_refused(tmp_path, kwargs, match):
    with pytest.raises(ValueError, match=match):
        load_input(_csv(tmp_path / "c.csv", POINTS), **kwargs)


def test_load_input_missing_image_or_depth(tmp_path):
    with pytest.raises(ValueError, match=r"^input: no such file '.*gone\.png'"):
        load_input(tmp_path / "gone.png")
    image = _silhouette(tmp_path / "s.png")
    with pytest.raises(ValueError, match=r"^depth: no such file '.*gone\.tiff'"):
        load_input(image, depth=tmp_path / "gone.tiff")
