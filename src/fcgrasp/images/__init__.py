"""Image input: object outlines from silhouettes and photos, and the one image pipeline.

:mod:`~fcgrasp.io.images` decodes every image file, :mod:`~fcgrasp.images.photo`
and :mod:`~fcgrasp.images.silhouette` segment it, :mod:`~fcgrasp.images.pipeline`
fits the contour (the same for ``synth``, ``eval``, ``track`` and the API), and
:mod:`~fcgrasp.tracking.frames` runs the tracker over a stream of frames.

The names are loaded on first use (PEP 562): scikit-image and SciPy's image
functions load only when an image is read.
"""

__all__ = ["IMAGE_SUFFIXES", "Outline", "outline_from_array", "outline_from_image",
           "outline_from_mask", "read_image", "segment", "to_gray", "read_color_image",
           "ImageContour", "contour_from_array", "contour_from_image"]

#: Public name -> the module that defines it (relative to the package ``fcgrasp``).
_LAZY = {"IMAGE_SUFFIXES": "io.images", "read_color_image": "io.images",
         "ImageContour": "images.pipeline", "contour_from_array": "images.pipeline",
         "contour_from_image": "images.pipeline",
         **{name: "images.silhouette" for name in ("Outline", "outline_from_array",
                                                   "outline_from_image", "outline_from_mask",
                                                   "read_image", "segment", "to_gray")}}


def __getattr__(name):
    import importlib

    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"fcgrasp.{_LAZY[name]}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
