"""Pixel masks, compiled: the exact Euclidean distance transform, a convex hull's area, the
connected components and the longest outline.

Used by :mod:`fcgrasp.images` (strand pruning, the compactness of a candidate, every
labelling of a mask: :func:`fcgrasp.images.morphology.label`, the outline). The first two
are exact in integers: the squared distances are those of
:func:`scipy.ndimage.distance_transform_edt` squared (whose square roots they give bit
for bit, ``sqrt`` being correctly rounded), and the hull's doubled area is the integer
the shoelace formula gives on integer vertices; the components are SciPy's labels, the
same integers (:func:`label4`). They release the GIL (the frames of a video are segmented
in two threads). Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["squared_distance", "hull_area2", "label4", "squared_sobel", "watershed4",
           "longest_contour", "AGE_BITS"]


@numba.njit(cache=True, nogil=True)
def squared_distance(mask):
    """Squared Euclidean distance of each pixel to the nearest ``False`` pixel.

    Meijster, Roerdink and Hesselink's two-pass algorithm (2000): per column the
    distance to the nearest background pixel of the column, then per row the lower
    envelope of the parabolas ``(x - i)^2 + g(i)^2``, all in integers.

    Parameters
    ----------
    mask : ndarray of bool, shape (rows, cols)

    Returns
    -------
    ndarray of int64, shape (rows, cols)
        0 on the ``False`` pixels. Without any ``False`` pixel every entry is at
        least ``(rows + cols)^2`` (no background within the array).
    """
    m, n = mask.shape
    inf = m + n
    g = np.empty((m, n), dtype=np.int64)
    for x in range(n):
        g[0, x] = inf if mask[0, x] else 0
    for y in range(1, m):
        for x in range(n):
            g[y, x] = g[y - 1, x] + 1 if mask[y, x] else 0
    for y in range(m - 2, -1, -1):
        for x in range(n):
            if g[y + 1, x] < g[y, x]:
                g[y, x] = g[y + 1, x] + 1
    out = np.empty((m, n), dtype=np.int64)
    s = np.empty(n, dtype=np.int64)  # the envelope's parabolas (their columns) ...
    t = np.empty(n, dtype=np.int64)  # ... and where each starts to be the lowest
    f = np.empty(n, dtype=np.int64)  # the row's squared column distances
    for y in range(m):
        for x in range(n):
            f[x] = g[y, x] * g[y, x]
        q = 0
        s[0] = 0
        t[0] = 0
        for u in range(1, n):
            fu = f[u]
            while q >= 0:
                a = t[q] - s[q]
                b = t[q] - u
                if a * a + f[s[q]] <= b * b + fu:
                    break
                q -= 1
            if q < 0:
                q = 0
                s[0] = u
            else:
                i = s[q]
                # the first column where u's parabola is below i's (floor division)
                w = 1 + (u * u - i * i + fu - f[i]) // (2 * (u - i))
                if w < n:
                    q += 1
                    s[q] = u
                    t[q] = w
        for u in range(n - 1, -1, -1):
            d = u - s[q]
            out[y, u] = d * d + f[s[q]]
            if u == t[q]:
                q -= 1
    return out


@numba.njit(cache=True, nogil=True)
def hull_area2(points):
    """Twice the area of the convex hull of integer points (Andrew's monotone chain).

    Parameters
    ----------
    points : ndarray of int64, shape (N, 2)
        Sorted by ``x``, then ``y`` (``numpy.unique(..., axis=0)``'s order).

    Returns
    -------
    int
        0 for fewer than 3 points or collinear ones.
    """
    n = points.shape[0]
    if n < 3:
        return 0
    hull = np.empty((2 * n, 2), dtype=np.int64)
    k = 0
    for half in range(2):  # the lower chain left to right, then the upper right to left
        start = k
        for j in range(n):
            i = j if half == 0 else n - 1 - j
            px, py = points[i, 0], points[i, 1]
            while k - start >= 2 and ((hull[k - 1, 0] - hull[k - 2, 0]) * (py - hull[k - 2, 1])
                                      - (hull[k - 1, 1] - hull[k - 2, 1])
                                      * (px - hull[k - 2, 0])) <= 0:
                k -= 1
            hull[k, 0] = px
            hull[k, 1] = py
            k += 1
        k -= 1  # each chain's last point is the other's first
    area = 0
    for i in range(k):
        j = i + 1 if i + 1 < k else 0
        area += hull[i, 0] * hull[j, 1] - hull[i, 1] * hull[j, 0]
    return abs(area)


# marching squares on a binary mask at level 0.5, low values fully connected: per square
# case (ul + 2 ur + 4 ll + 8 lr, a corner counting when it is set) its segments, each
# (from, to) with the edge midpoints numbered 0 top, 1 left, 2 right, 3 bottom; -1: none.
# The table of scikit-image's _get_contour_segments (``tests/images/test_masks.py``)
_SEGMENTS = np.array([[-1, -1, -1, -1], [0, 1, -1, -1], [2, 0, -1, -1], [2, 1, -1, -1],
                      [1, 3, -1, -1], [0, 3, -1, -1], [2, 0, 1, 3], [2, 3, -1, -1],
                      [3, 2, -1, -1], [0, 1, 3, 2], [3, 0, -1, -1], [3, 1, -1, -1],
                      [1, 2, -1, -1], [0, 2, -1, -1], [1, 0, -1, -1], [-1, -1, -1, -1]],
                     dtype=np.int64)


@numba.njit(cache=True, nogil=True)
def _root(parent, k):
    while parent[k] != k:
        parent[k] = parent[parent[k]]
        k = parent[k]
    return k


@numba.njit(cache=True, nogil=True)
def label4(mask):
    """The 4-connected components of ``mask``, numbered 1, 2, ... in raster order.

    The labels of :func:`scipy.ndimage.label` with its default structure: a component's
    number is its rank in the order of its first pixel in a row-major scan (tested
    against SciPy on random masks).

    Parameters
    ----------
    mask : ndarray of bool, shape (rows, cols)

    Returns
    -------
    labels : ndarray of int32, shape (rows, cols)
        0 off the mask.
    n : int
        Number of components.
    """
    rows, cols = mask.shape
    out = np.zeros((rows, cols), dtype=np.int32)
    parent = np.empty(rows * cols // 2 + 2, dtype=np.int32)  # at most ceil(rows cols / 2)
    n = 0
    for y in range(rows):
        for x in range(cols):
            if not mask[y, x]:
                continue
            up = out[y - 1, x] if y > 0 else 0
            left = out[y, x - 1] if x > 0 else 0
            if up == 0 and left == 0:
                n += 1
                parent[n] = n
                out[y, x] = n
            elif up == 0 or left == 0 or up == left:
                out[y, x] = up if left == 0 else left
            else:
                a = _root(parent, up)
                b = _root(parent, left)
                if a < b:
                    parent[b] = a
                elif b < a:
                    parent[a] = b
                out[y, x] = left
    # provisional labels are numbered in raster order of their first pixel, and a root is
    # the smallest of its set: numbering the roots in increasing order numbers the
    # components in the order of their first pixels
    final = np.zeros(n + 1, dtype=np.int32)
    count = 0
    for k in range(1, n + 1):
        r = _root(parent, k)
        if r == k:
            count += 1
            final[k] = count
        else:
            final[k] = final[r]
    for y in range(rows):
        for x in range(cols):
            if out[y, x]:
                out[y, x] = final[out[y, x]]
    return out, count


@numba.njit(cache=True, nogil=True)
def squared_sobel(image):
    """The Sobel gradient's squared norm over the channels of an 8-bit image, in integers.

    ``sum_c sobel(image[..., c], axis=0)^2 + sobel(image[..., c], axis=1)^2`` with
    :func:`scipy.ndimage.sobel` (its ``reflect`` border: the edge pixel repeated), every
    response an integer (at most 4 x 255), so the same numbers as SciPy's in floating point.

    Parameters
    ----------
    image : ndarray of uint8, shape (rows, cols, channels)

    Returns
    -------
    ndarray of int64, shape (rows, cols)
    """
    rows, cols, channels = image.shape
    out = np.zeros((rows, cols), dtype=np.int64)
    for y in range(rows):
        ya = max(y - 1, 0)
        yb = min(y + 1, rows - 1)
        for x in range(cols):
            xa = max(x - 1, 0)
            xb = min(x + 1, cols - 1)
            total = 0
            for c in range(channels):
                # along the rows: the difference of the rows below and above, smoothed
                # (1, 2, 1) across the columns; along the columns the same, transposed
                gy = ((np.int64(image[yb, xa, c]) - np.int64(image[ya, xa, c]))
                      + 2 * (np.int64(image[yb, x, c]) - np.int64(image[ya, x, c]))
                      + (np.int64(image[yb, xb, c]) - np.int64(image[ya, xb, c])))
                gx = ((np.int64(image[ya, xb, c]) - np.int64(image[ya, xa, c]))
                      + 2 * (np.int64(image[y, xb, c]) - np.int64(image[y, xa, c]))
                      + (np.int64(image[yb, xb, c]) - np.int64(image[yb, xa, c])))
                total += gy * gy + gx * gx
            out[y, x] = total
    return out


#: :func:`watershed4`'s heap keys: the level above this many bits, the age below.
AGE_BITS = 40


@numba.njit(cache=True, nogil=True)
def watershed4(levels, markers):
    """The seeded watershed of integer ``levels`` from ``markers``, 4-connected.

    ``skimage.segmentation.watershed(f(levels), markers)`` (its defaults, scikit-image
    0.26) for any strictly increasing ``f`` (such as ``sqrt``: a gradient magnitude given
    by its integer square), the same labels: scikit-image's flooding step by step. Its
    binary heap is ordered by ``(value, age)``; every marker is pushed with age 0 in
    raster order, then each popped item labels its unlabelled neighbours (up, left,
    right, down: scikit-image's neighbour order) with its own label and pushes them, one
    age each, at their own value or the popped item's if that is higher (a flood never
    falls). The same pushes and pops, sifted by the same rules, give the same order to
    items of equal value -- whose winner depends on the heap's layout, so a shortcut that
    left out the markers with nothing to flood would change it. Here an item is one
    integer, ``level << AGE_BITS | age``, whose order is ``(f(level), age)``'s.

    Parameters
    ----------
    levels : ndarray of int64, shape (rows, cols)
        In ``[0, 2^(63 - AGE_BITS))``.
    markers : ndarray of int32, shape (rows, cols)
        Nonzero at the seeds.

    Returns
    -------
    ndarray of int32, shape (rows, cols)
        Every pixel connected to a seed labelled.
    """
    rows, cols = levels.shape
    out = markers.copy()
    key = np.empty(rows * cols, dtype=np.int64)  # each pixel is pushed once at most
    at = np.empty(rows * cols, dtype=np.int64)
    items = 0
    for y in range(rows):
        for x in range(cols):
            if out[y, x]:
                items = _push(key, at, items, levels[y, x] << AGE_BITS, y * cols + x)
    age = 1
    while items > 0:
        top = key[0] >> AGE_BITS
        k = at[0]
        items -= 1
        if items > 0:  # scikit-image's heappop: the last item to the root, sifted down
            key[0] = key[items]
            at[0] = at[items]
            i = 0
            while True:
                left = 2 * i + 1
                if left >= items:
                    break
                smallest = left if key[left] < key[i] else i
                right = left + 1
                if right < items and key[right] < key[smallest]:
                    smallest = right
                if smallest == i:
                    break
                key[i], key[smallest] = key[smallest], key[i]
                at[i], at[smallest] = at[smallest], at[i]
                i = smallest
        y = k // cols
        x = k - y * cols
        lab = out[y, x]
        for d in range(4):
            ny, nx = (y - 1, x) if d == 0 else (y, x - 1) if d == 1 else (
                (y, x + 1) if d == 2 else (y + 1, x))
            if ny < 0 or ny >= rows or nx < 0 or nx >= cols or out[ny, nx]:
                continue
            age += 1
            out[ny, nx] = lab
            items = _push(key, at, items, (max(levels[ny, nx], top) << AGE_BITS) | age,
                          ny * cols + nx)
    return out


@numba.njit(cache=True, nogil=True, inline="always")
def _push(key, at, items, k, index):
    """scikit-image's heappush: the item at the end, sifted up while strictly smaller."""
    child = items
    key[child] = k
    at[child] = index
    while child > 0:
        parent = (child + 1) // 2 - 1
        if key[child] < key[parent]:
            key[parent], key[child] = key[child], key[parent]
            at[parent], at[child] = at[child], at[parent]
            child = parent
        else:
            break
    return items + 1



@numba.njit(cache=True, inline="always")
def _midpoint(edge, r, c, rows, cols):
    """The key of an edge midpoint of square (r, c): horizontal edges first, then vertical."""
    if edge == 0:
        return r * cols + c            # (r, c + 1/2)
    if edge == 3:
        return (r + 1) * cols + c      # (r + 1, c + 1/2)
    if edge == 1:
        return rows * cols + r * cols + c          # (r + 1/2, c)
    return rows * cols + r * cols + c + 1          # (r + 1/2, c + 1)


@numba.njit(cache=True, nogil=True)
def longest_contour(mask):
    """The longest contour of a binary mask, as ``skimage.measure.find_contours`` gives it.

    ``find_contours(mask.astype(float), 0.5)`` (low values fully connected, their
    orientation) and its longest contour, the first of the longest in its order: the same
    segments, square by square in raster order, joined into contours by the same rules
    (scikit-image's ``_assemble_contours``: a segment extends, prepends to, closes or joins
    the contours whose ends it meets, the older one kept), so the same points in the same
    order from the same start.

    Parameters
    ----------
    mask : ndarray of bool, shape (rows, cols)
        At least 2 x 2.

    Returns
    -------
    ndarray of shape (N, 2)
        ``(row, col)`` of the contour's points (a closed contour repeats its first point
        at the end); empty when the mask has no edge.
    """
    rows, cols = mask.shape
    nseg = 0
    for r in range(rows - 1):
        for c in range(cols - 1):
            case = (mask[r, c] + 2 * mask[r, c + 1] + 4 * mask[r + 1, c]
                    + 8 * mask[r + 1, c + 1])
            if case != 0 and case != 15:
                nseg += 2 if case == 6 or case == 9 else 1
    keys = 2 * rows * cols
    starts = np.full(keys, -1, dtype=np.int64)   # contour starting at a point
    ends = np.full(keys, -1, dtype=np.int64)     # contour ending at a point
    node_key = np.empty(2 * nseg + 2, dtype=np.int64)
    node_next = np.full(2 * nseg + 2, -1, dtype=np.int64)
    first = np.empty(nseg + 1, dtype=np.int64)   # per contour: its first and last node,
    last = np.empty(nseg + 1, dtype=np.int64)
    size = np.zeros(nseg + 1, dtype=np.int64)    # its points (0: joined into another)
    nodes = 0
    count = 0
    for r in range(rows - 1):
        for c in range(cols - 1):
            case = (mask[r, c] + 2 * mask[r, c + 1] + 4 * mask[r + 1, c]
                    + 8 * mask[r + 1, c + 1])
            for s in range(2):
                if _SEGMENTS[case, 2 * s] < 0:
                    break
                a = _midpoint(_SEGMENTS[case, 2 * s], r, c, rows, cols)
                b = _midpoint(_SEGMENTS[case, 2 * s + 1], r, c, rows, cols)
                tail = starts[b]
                starts[b] = -1
                head = ends[a]
                ends[a] = -1
                if tail >= 0 and head >= 0:
                    if tail == head:  # closed: the end point again
                        node_key[nodes] = b
                        node_next[last[head]] = nodes
                        last[head] = nodes
                        nodes += 1
                        size[head] += 1
                    elif tail > head:  # the younger (tail) goes after the older
                        node_next[last[head]] = first[tail]
                        last[head] = last[tail]
                        size[head] += size[tail]
                        size[tail] = 0
                        starts[node_key[first[head]]] = head
                        ends[node_key[last[head]]] = head
                    else:  # the younger (head) goes before the older
                        node_next[last[head]] = first[tail]
                        starts[node_key[first[head]]] = -1
                        first[tail] = first[head]
                        size[tail] += size[head]
                        size[head] = 0
                        starts[node_key[first[tail]]] = tail
                        ends[node_key[last[tail]]] = tail
                elif tail < 0 and head < 0:  # a new contour
                    node_key[nodes] = a
                    node_key[nodes + 1] = b
                    node_next[nodes] = nodes + 1
                    first[count] = nodes
                    last[count] = nodes + 1
                    size[count] = 2
                    starts[a] = count
                    ends[b] = count
                    nodes += 2
                    count += 1
                elif head < 0:  # before the contour starting at b
                    node_key[nodes] = a
                    node_next[nodes] = first[tail]
                    first[tail] = nodes
                    size[tail] += 1
                    starts[a] = tail
                    nodes += 1
                else:  # after the contour ending at a
                    node_key[nodes] = b
                    node_next[last[head]] = nodes
                    last[head] = nodes
                    size[head] += 1
                    ends[b] = head
                    nodes += 1
    best = -1
    for k in range(count):
        if size[k] > 0 and (best < 0 or size[k] > size[best]):
            best = k
    if best < 0:
        return np.empty((0, 2))
    out = np.empty((size[best], 2))
    n = first[best]
    half = rows * cols
    for i in range(size[best]):
        key = node_key[n]
        if key < half:
            out[i, 0] = key // cols
            out[i, 1] = key % cols + 0.5
        else:
            out[i, 0] = (key - half) // cols + 0.5
            out[i, 1] = (key - half) % cols
        n = node_next[n]
    return out
