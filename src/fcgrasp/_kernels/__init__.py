"""The compiled core: numba kernels on plain arrays and named tuples.

This is the one layer of compiled code. The Python layer above it
(:mod:`fcgrasp.geometry`, :mod:`fcgrasp.closure`, :mod:`fcgrasp.synthesis`,
:mod:`fcgrasp.tracking`) validates arguments, builds the named tuples and
turns results into frozen values; nothing here validates or allocates more
than its outputs. Its names are public inside the package and private to
users (the package name starts with an underscore), as shapely's ``lib`` and
spatialmath's ``base`` sit under their classes.

Modules, from the bottom up:

``curve``        a contour in arc length (:data:`curve.Curve`): point, tangent, curvature
``polygon``      orientation, segment intersection, simple polygons
``pair``         a contact pair: signed errors, Jacobian, opening; the grasp test
``constraints``  the unilateral constraints of Section V and their hysteresis
``law``          the control loop: :data:`law.Problem`, fixed and LM steps, batches
``grasp``        the grasp test on a batch of pairs
``nearest``      the nearest point of a contour to a world point
``track``        one tracking frame: carry, then control
``brute``        the all-pairs baseline
``capsule``      segments against a polygon: the clearance of an arm-hand
``pads``         flat pads against a boundary: the pad fit of a parallel-jaw gripper
``twocurves``    a pair with each contact on its own curve: rims of holes
``multi``        n contacts: edge wrenches, Ferrari-Canny quality, the n-contact law
``polish``       n contacts: the exact end-game of the search (linear programs on the facets)
``outline``      the input polygon: nearest edges, its own normals, the input check
``masks``        pixel masks: the exact distance transform, a convex hull's area
``cache``        what numba has cached (the compile notice)
``layer``        the layer's cache stamp: a kernel recompiles when any kernel source changes

Conventions (shapes, orientation, units, the named tuples): ``docs/conventions.md``,
section "The compiled kernels".
"""

#: The environment variable that sets how many threads the parallel kernels start; read when
#: numba loads, so a process (a Dask worker) must have it in its environment from the start.
THREADS_VARIABLE = "NUMBA_NUM_THREADS"

from .layer import install as _install_layer_stamp  # noqa: E402  (before any kernel exists)

_install_layer_stamp()
