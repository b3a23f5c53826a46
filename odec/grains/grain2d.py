"""2D grains: one boolean mask per grain, from microscope images, ready masks or outlines.

An image becomes grains in the dissertation's order of steps (chapter 4.1): grey levels, a threshold (Otsu by
default), erosion then dilation to clean the edges, holes filled, grains labelled. Grains that touch the image border
(their outline is cut) and grains below a minimum pixel count are dropped and *reported*, never silently.
"""

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import ndimage

from ..errors import InputError
from ..validation import positive_integer
from .masks import SkippedGrain, binary_mask, crop_padded, grid_step
from ..geometry.outline import rasterize_polygon

#: Fewer pixels than this cannot carry a 256-sample radius signature or a perimeter worth the name.
MIN_GRAIN_PIXELS = 30

_EIGHT = np.ones((3, 3), dtype=bool)


def pixel_size(value, name):
    """``value`` as a pixel size in mm, refusing NaN, <= 0 and sizes no sand image has (a units mistake).

    Parameters
    ----------
    value : float or str
        The size (mm).
    name : str
        The image it belongs to, for the message.

    Returns
    -------
    float

    Raises
    ------
    InputError
        Naming ``name``.

    Examples
    --------
    >>> pixel_size("0.01", "grains.png")
    0.01
    """
    return grid_step(value, name, "pixel")


@dataclass(frozen=True, eq=False)
class Grain2D:
    """One grain in a plane.

    Attributes
    ----------
    mask : (rows, cols) bool array
        True inside the grain, with at least one background pixel all round.
    pixel_size_mm : float
        Side of a pixel (mm).
    origin : (int, int)
        Row and column of ``mask[0, 0]`` in the source image.
    source : str
        Where the grain came from (file name, or a caller's label).
    label : int
        The grain's label in its source image (1, 2, ...).
    outline_px : (M, 2) float array or None
        An exact outline (x = column, y = row, in pixel units of ``mask``) when the grain was given as one;
        otherwise None and descriptors trace the outline from the mask.
    """

    mask: np.ndarray
    pixel_size_mm: float
    origin: tuple = (0, 0)
    source: str = ""
    label: int = 1
    outline_px: np.ndarray | None = field(default=None, repr=False)

    @property
    def pixel_count(self):
        return int(self.mask.sum())

    @property
    def name(self):
        return f"{self.source}#{self.label}" if self.source else f"grain {self.label}"


@dataclass(frozen=True)
class SegmentedImage:
    """The grains found in one image, the regions skipped, and the threshold used."""

    source: str
    grains: list
    skipped: list
    threshold: float
    labels: np.ndarray = field(repr=False)  # (rows, cols) int: 0 background, k inside grains[k - 1]


def _as_mask(mask, name):
    return binary_mask(mask, name, 2, hint="threshold a grey image with grains_from_image")


def grain_from_mask(mask, pixel_size_mm, *, source="", label=1, min_pixels=MIN_GRAIN_PIXELS):
    """One grain from a boolean mask holding exactly one grain (holes are filled).

    Parameters
    ----------
    mask : (rows, cols) array_like of bool or 0/1
    pixel_size_mm : float
        Side of a pixel (mm).
    source : str, optional
        Where the mask came from, for names and messages.
    label : int, optional
        The grain's number in its source.
    min_pixels : int, optional
        Fewer pixels are refused: the outline descriptors need a resolved outline.

    Returns
    -------
    Grain2D
        Cropped to the grain plus a background margin; ``origin`` says where the crop sits in ``mask``.

    Raises
    ------
    InputError
        For an empty mask, several separate grains, a grain touching the array border, fewer than ``min_pixels``
        pixels, or a pixel size that is not a finite positive number.

    Examples
    --------
    >>> import numpy as np
    >>> from skimage.draw import disk
    >>> mask = np.zeros((40, 40), bool)
    >>> mask[disk((20, 20), 12)] = True
    >>> grain = grain_from_mask(mask, 0.01, source="disc")
    >>> grain.name, grain.pixel_count, grain.origin
    ('disc#1', 437, (7, 7))
    >>> mask[1:8, 1:8] = True
    >>> grain_from_mask(mask, 0.01, source="two")
    Traceback (most recent call last):
    ...
    odec.errors.InputError: mask 'two' holds 2 separate grains; use grains_from_mask to split them
    """
    name = f"mask {source!r}" if source else "mask"
    h = pixel_size(pixel_size_mm, name)
    array = _as_mask(mask, name)
    if not array.any():
        raise InputError(f"{name} is empty: no grain pixel")
    if array.all():
        raise InputError(f"{name} is all foreground: no background around a grain")
    filled = ndimage.binary_fill_holes(array)
    _, count = ndimage.label(filled, structure=_EIGHT)
    if count != 1:
        raise InputError(f"{name} holds {count} separate grains; use grains_from_mask to split them")
    if filled[0].any() or filled[-1].any() or filled[:, 0].any() or filled[:, -1].any():
        raise InputError(f"{name}: the grain touches the array border, so its outline is cut")
    minimum = positive_integer("min_pixels", min_pixels)
    pixels = int(filled.sum())
    if pixels < max(minimum, 1):
        raise InputError(f"{name}: the grain has {pixels} pixels, fewer than {minimum}; too small to describe")
    cropped, origin = crop_padded(filled)
    return Grain2D(cropped, h, origin=origin, source=str(source), label=int(label))


def self_intersection(x, y, *, chunk=256):
    """The first pair of edges (i, j) of the closed polygon (x, y) that cross, touch or overlap, or None.

    Edge i runs from point i to point i + 1. Adjacent edges may only share their common point: an edge that doubles
    back along the previous one counts as an overlap.

    Parameters
    ----------
    x, y : (M,) ndarray
        The polygon's points, not repeating the first.
    chunk : int, optional
        Edges compared at once (memory: chunk x M).

    Returns
    -------
    tuple of 2 ints, or None

    Examples
    --------
    >>> import numpy as np
    >>> print(self_intersection(np.array([0, 1, 1, 0.]), np.array([0, 0, 1, 1.])))
    None
    >>> self_intersection(np.array([0, 1, 0, 1.]), np.array([0, 0, 1, 1.]))  # a bow tie
    (1, 3)
    """
    p = np.column_stack([x, y]).astype(float)
    q = np.roll(p, -1, axis=0)
    n = len(p)
    scale = float(np.ptp(p, axis=0).max()) or 1.0
    eps = 1e-12 * scale * scale

    def orient(a, b, c):
        return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])

    def on_segment(a, b, c):  # c collinear with a-b lies within its bounding box
        return ((np.minimum(a[..., 0], b[..., 0]) - 1e-12 * scale <= c[..., 0])
                & (c[..., 0] <= np.maximum(a[..., 0], b[..., 0]) + 1e-12 * scale)
                & (np.minimum(a[..., 1], b[..., 1]) - 1e-12 * scale <= c[..., 1])
                & (c[..., 1] <= np.maximum(a[..., 1], b[..., 1]) + 1e-12 * scale))

    # adjacent edges: doubling back
    nxt = np.roll(q, -1, axis=0)
    back = (np.abs(orient(p, q, nxt)) <= eps) & (np.einsum("ij,ij->i", q - p, nxt - q) < 0)
    if back.any():
        i = int(np.argmax(back))
        return i, (i + 1) % n
    lo, hi = np.minimum(p, q) - 1e-12 * scale, np.maximum(p, q) + 1e-12 * scale
    for start in range(0, n, chunk):
        rows = np.arange(start, min(start + chunk, n))
        i, j = rows[:, None], np.arange(n)[None, :]
        # only pairs of non-adjacent edges whose bounding boxes overlap can meet
        near = ((j > i + 1) & ~((i == 0) & (j == n - 1))
                & (lo[i, 0] <= hi[j, 0]) & (lo[j, 0] <= hi[i, 0]) & (lo[i, 1] <= hi[j, 1]) & (lo[j, 1] <= hi[i, 1]))
        ii, jj = np.nonzero(near)
        if ii.size == 0:
            continue
        ii = rows[ii]
        a, b, c, d = p[ii], q[ii], p[jj], q[jj]
        o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
        proper = (o1 * o2 < 0) & (o3 * o4 < 0)
        touch = ((np.abs(o1) <= eps) & on_segment(a, b, c)) | ((np.abs(o2) <= eps) & on_segment(a, b, d)) | (
            (np.abs(o3) <= eps) & on_segment(c, d, a)) | ((np.abs(o4) <= eps) & on_segment(c, d, b))
        hit = np.nonzero(proper | touch)[0]
        if hit.size:
            return int(ii[hit[0]]), int(jj[hit[0]])
    return None


def grain_from_outline(x_mm, y_mm, pixel_size_mm, *, source="", label=1):
    """One grain from a closed outline (x, y in mm, either direction; the last point need not repeat the first).

    The outline is kept exact for the outline descriptors; it is also rasterised at ``pixel_size_mm`` for the
    area-based ones (inscribed circle, erosion-dilation texture).

    Parameters
    ----------
    x_mm, y_mm : (M,) array_like
        The outline's points (mm).
    pixel_size_mm : float
        Pixel side (mm) of the rasterised mask.
    source : str, optional
    label : int, optional

    Returns
    -------
    Grain2D
        With ``outline_px`` set.

    Raises
    ------
    InputError
        For x and y of different lengths, NaN, fewer than 3 distinct points, no enclosed area, an outline that
        crosses itself, or one that covers too few pixels at ``pixel_size_mm``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    >>> grain = grain_from_outline(0.5 * np.cos(t), 0.25 * np.sin(t), 0.01, source="ellipse")
    >>> grain.pixel_count, grain.outline_px is not None
    (3895, True)
    """

    name = f"outline {source!r}" if source else "outline"
    h = pixel_size(pixel_size_mm, name)
    x = np.asarray(x_mm, dtype=float).ravel()
    y = np.asarray(y_mm, dtype=float).ravel()
    if x.shape != y.shape:
        raise InputError(f"{name}: x and y differ in length ({x.size} and {y.size})")
    if x.size and not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise InputError(f"{name} holds NaN or infinite coordinates")
    if x.size > 1:  # repeated consecutive points (and a last point repeating the first) carry no edge
        keep = (x != np.roll(x, 1)) | (y != np.roll(y, 1))
        x, y = x[keep], y[keep]
    if x.size < 3:
        raise InputError(f"{name} needs at least 3 distinct points, got {x.size}")
    signed_area = 0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    if not abs(signed_area) > 0:
        raise InputError(f"{name} encloses no area")
    crossing = self_intersection(x, y)
    if crossing is not None:
        raise InputError(f"{name} crosses itself (edges {crossing[0] + 1} and {crossing[1] + 1}): a grain outline "
                         f"is a simple closed curve")
    px, py = x / h, y / h
    pad = 3
    x0, y0 = np.floor(px.min()) - pad, np.floor(py.min()) - pad
    cols = px - x0
    rows = py - y0  # image row grows with y here: the mask is the outline seen with y pointing down the rows
    shape = (int(np.ceil(rows.max())) + pad + 1, int(np.ceil(cols.max())) + pad + 1)
    mask = rasterize_polygon(rows, cols, shape)  # pixel (r, c) is grain when the polygon holds its centre
    if mask.sum() < MIN_GRAIN_PIXELS:
        raise InputError(f"{name}: at {h} mm per pixel the grain covers {int(mask.sum())} pixels, fewer than "
                         f"{MIN_GRAIN_PIXELS}; choose a smaller pixel size")
    outline = np.column_stack([cols, rows])  # pixel units of the mask: x = column, y = row
    return Grain2D(mask, h, origin=(int(y0), int(x0)), source=str(source), label=int(label), outline_px=outline)


def read_grey_image(path):
    """An image file (PNG, TIFF, JPEG, ...) as a 2D float array of grey levels.

    Parameters
    ----------
    path : str or path

    Returns
    -------
    (rows, cols) ndarray of float

    Raises
    ------
    InputError
        Naming the file: unreadable, not an image, a colour image or a stack of several, or NaN values.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from skimage.io import imsave
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "grey.png"
    >>> imsave(path, np.tile(np.arange(6, dtype=np.uint8) * 40, (8, 1)))
    >>> image = read_grey_image(path)
    >>> image.shape, image.dtype, float(image.max())
    ((8, 6), dtype('float64'), 200.0)
    """
    import imageio.v3 as iio

    path = Path(path)
    try:
        image = iio.imread(path)
    except FileNotFoundError:
        raise InputError(f"image {str(path)!r} does not exist") from None
    except Exception as exc:  # imageio raises many types for unreadable files
        raise InputError(f"cannot read image {str(path)!r}: {exc}") from None
    image = np.asarray(image)
    if image.ndim == 3 and image.shape[-1] in (3, 4):
        from skimage.color import rgb2gray

        image = rgb2gray(image[..., :3])
    elif image.ndim == 3 and image.shape[-1] == 2:  # grey + alpha
        image = image[..., 0]
    if image.ndim != 2:
        raise InputError(f"image {str(path)!r} has shape {image.shape}; expected one 2D picture "
                         f"(a CT stack is read with the 3D loaders)")
    image = image.astype(float)
    if not np.all(np.isfinite(image)):
        raise InputError(f"image {str(path)!r} holds NaN or infinite grey levels")
    return image


def segment_grains(image, pixel_size_mm, *, source="image", threshold=None, polarity="auto", clean_radius=1,
                   min_pixels=MIN_GRAIN_PIXELS, keep_border=False):
    """Threshold, clean, fill and label a grey image.

    Parameters
    ----------
    image : (rows, cols) array_like
        Grey levels, or booleans (already thresholded).
    pixel_size_mm : float
        Pixel side (mm).
    source : str, optional
        Where the image came from, for names and messages.
    threshold : float, optional
        Grey level between grains and background; Otsu's when omitted.
    polarity : {"auto", "light", "dark"}
        Whether grains are lighter or darker than the background; "auto" takes the background to be the class that
        holds most of the image border.
    clean_radius : int
        Radius (pixels) of the disc used to erode then dilate (an opening, then a closing); 0 skips cleaning.
    min_pixels : int
        Grains with fewer pixels are skipped (and reported).
    keep_border : bool
        Keep grains touching the image border (their outline is cut); default False.

    Returns
    -------
    SegmentedImage
        The grains, the skipped regions with their reason, the threshold used and the label image.

    Raises
    ------
    InputError
        Naming ``source``: not 2D, empty, NaN, uniform, nothing on one side of the threshold, or a bad
        ``polarity``, ``threshold`` or ``min_pixels``.

    Examples
    --------
    >>> import numpy as np
    >>> from skimage.draw import disk
    >>> image = np.full((60, 60), 0.1)
    >>> image[disk((30, 30), 15)] = 0.9
    >>> image[disk((10, 45), 6)] = 0.8
    >>> segmented = segment_grains(image, 0.01, source="grey")
    >>> [grain.name for grain in segmented.grains], segmented.skipped
    (['grey#1', 'grey#2'], [])
    """
    from skimage.filters import threshold_otsu
    from skimage.morphology import disk

    h = pixel_size(pixel_size_mm, repr(source))
    image = np.asarray(image)
    if image.ndim != 2:
        raise InputError(f"{source!r}: expected a 2D image, got shape {image.shape}")
    if image.size == 0:
        raise InputError(f"{source!r} is an empty image")
    if polarity not in ("auto", "light", "dark"):
        raise InputError(f"polarity must be 'auto', 'light' or 'dark', got {polarity!r}")
    minimum = positive_integer("min_pixels", min_pixels)
    if minimum < MIN_GRAIN_PIXELS:
        raise InputError(f"min_pixels must be at least {MIN_GRAIN_PIXELS}, got {min_pixels}")
    if image.dtype == bool:
        foreground, level = image.copy(), 0.5
    else:
        grey = image.astype(float)
        if not np.all(np.isfinite(grey)):
            raise InputError(f"{source!r} holds NaN or infinite grey levels")
        if grey.min() == grey.max():
            raise InputError(f"{source!r} is uniform (every pixel {grey.min():g}): no grain to find")
        level = threshold_otsu(grey) if threshold is None else float(threshold)
        if not np.isfinite(level):
            raise InputError(f"threshold must be finite, got {threshold!r}")
        light = grey > level
        if polarity == "auto":
            border = np.concatenate([light[0], light[-1], light[:, 0], light[:, -1]])
            polarity = "dark" if border.mean() > 0.5 else "light"
        foreground = light if polarity == "light" else ~light
    if not foreground.any():
        raise InputError(f"{source!r}: no pixel on the grain side of the threshold {level:g}")
    if foreground.all():
        raise InputError(f"{source!r} is all foreground at threshold {level:g}: no background around grains")
    if clean_radius:
        radius = positive_integer("clean_radius", clean_radius)
        footprint = disk(radius)
        pad = radius + 1  # replicate the edge so cleaning neither grows nor cuts grains at the border
        padded = np.pad(foreground, pad, mode="edge")
        padded = ndimage.binary_closing(ndimage.binary_opening(padded, footprint), footprint)
        foreground = padded[pad:-pad, pad:-pad]
    foreground = ndimage.binary_fill_holes(foreground)
    labels, count = ndimage.label(foreground, structure=_EIGHT)
    grains, skipped = [], []
    rows, cols = labels.shape
    kept = np.zeros_like(labels)
    for index, box in enumerate(ndimage.find_objects(labels), start=1):
        if box is None:
            continue
        region = labels[box] == index
        pixels = int(region.sum())
        bbox = (box[0].start, box[1].start, box[0].stop, box[1].stop)
        touches = bbox[0] == 0 or bbox[1] == 0 or bbox[2] == rows or bbox[3] == cols
        if touches and not keep_border:
            skipped.append(SkippedGrain(str(source), index, pixels, "touches the image border", bbox))
            continue
        if pixels < minimum:
            skipped.append(SkippedGrain(str(source), index, pixels, f"fewer than {minimum} pixels", bbox))
            continue
        padded = np.pad(region, 2)
        origin = (bbox[0] - 2, bbox[1] - 2)
        grains.append(Grain2D(padded, h, origin=origin, source=str(source), label=len(grains) + 1))
        kept[box][region] = len(grains)
    return SegmentedImage(str(source), grains, skipped, float(level), kept)


def grains_from_image(path, pixel_size_mm, **options):
    """Read an image file and segment it (`read_grey_image`, then `segment_grains`).

    Parameters
    ----------
    path : str or path
        PNG, TIFF, JPEG, ... of grains on a contrasting background.
    pixel_size_mm : float
        Pixel side (mm).
    **options
        Passed to `segment_grains` (threshold, polarity, clean_radius, min_pixels, keep_border).

    Returns
    -------
    SegmentedImage
        Its ``source`` is the file's name.

    Raises
    ------
    InputError
        Naming the file, as `read_grey_image` and `segment_grains` do.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from skimage.draw import disk
    >>> from skimage.io import imsave
    >>> image = np.full((60, 60), 25, np.uint8)
    >>> image[disk((30, 30), 15)] = 230
    >>> image[disk((10, 45), 6)] = 200
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "grains.png"
    >>> imsave(path, image)
    >>> segmented = grains_from_image(path, 0.01)
    >>> segmented.source, len(segmented.grains)
    ('grains.png', 2)
    """
    image = read_grey_image(path)
    return segment_grains(image, pixel_size_mm, source=Path(path).name, **options)


def grains_from_mask(mask, pixel_size_mm, *, source="mask", min_pixels=MIN_GRAIN_PIXELS, keep_border=False):
    """Every grain of a boolean mask that may hold many (no threshold, no cleaning).

    Parameters
    ----------
    mask : (rows, cols) array_like of bool or 0/1
    pixel_size_mm : float
        Pixel side (mm).
    source : str, optional
    min_pixels : int, optional
        Smaller regions are skipped (and listed in ``skipped``).
    keep_border : bool, optional
        Keep grains that touch the border (their outline is cut).

    Returns
    -------
    SegmentedImage

    Examples
    --------
    >>> import numpy as np
    >>> from skimage.draw import disk
    >>> mask = np.zeros((40, 40), bool)
    >>> mask[disk((20, 20), 12)] = True
    >>> mask[1:8, 1:8] = True
    >>> [grain.pixel_count for grain in grains_from_mask(mask, 0.01).grains]
    [49, 437]
    """
    array = _as_mask(mask, f"mask {source!r}")
    return segment_grains(array, pixel_size_mm, source=source, clean_radius=0, min_pixels=min_pixels,
                          keep_border=keep_border)
