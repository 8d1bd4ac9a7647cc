"""tubetree for Python: vessel centerlines and smooth watertight surfaces.

Pure Python over the C library libtubetree.so.0 (ctypes), numpy only.
Coordinates are LPS millimetres (DICOM patient space; 3D Slicer's RAS has
x and y negated).

    import numpy as np, tubetree
    points = np.array([[0, 0, 0], [0, 0, 10], [0, 0, 20], [5, 0, 30], [-5, 0, 30]], float)
    radii = np.array([2, 2, 2, 1, 1], float)
    parents = np.array([-1, 0, 1, 2, 2])
    vertices, faces = tubetree.surface(points, radii, parents, level=2)

    points, radii, parents = tubetree.extract(volume, spacing, origin, direction)
    report = tubetree.run("/data/cta/dicom", "/data/cta/tubetree", level=3)

Options are the command line's (`tubetree run --help`) with '_' for '-':
extract(..., radius_max=15, lumen_low=200); run(..., seg=False, space="RAS").
Errors raise tubetree.Error (its .status is the C status code, the exit
status of the command line); warnings are issued as tubetree.Warning.
"""
import ctypes
import json
import os
import warnings as _warnings

import numpy as np

from . import _lib

__all__ = ["Error", "Warning", "surface", "extract", "run", "phantom", "__version__"]
__license__ = "BSD-3-Clause"  # docs/LICENSE.md

_LIB, _LIB_PATH = _lib.load()

try:
    from ._build import VERSION as __version__
except ImportError:  # not installed through cmake --install
    __version__ = "0.1.0"


class Error(Exception):
    """A tubetree error: .status (int, the tt_status code), .name ("TT_ERR_PARSE")
    and .message (names the input and the problem)."""

    def __init__(self, status, message):
        self.status = int(status)
        self.name = (_LIB.tt_status_name(self.status) or b"?").decode()
        self.message = message
        super().__init__(f"{message} ({self.name}, status {self.status})")


class Warning(UserWarning):  # noqa: A001 - tubetree.Warning, as tubetree.Error
    """A non-fatal finding of the library ("repaired 3 duplicate points")."""


class _Context:
    """One tt_context (plus params and job when asked) for one call."""

    def __init__(self):
        self.ctx = _LIB.tt_context_create(None)
        if not self.ctx:
            raise MemoryError("tubetree: out of memory")
        self.params = None
        self.job = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.job:
            _LIB.tt_job_destroy(self.job)
        if self.params:
            _LIB.tt_params_destroy(self.params)
        _LIB.tt_context_destroy(self.ctx)
        return False

    def check(self, status):
        if status:
            msg = (_LIB.tt_context_message(self.ctx) or b"").decode("utf-8", "replace")
            raise Error(status, msg)

    def make_params(self, first, last, options):
        p = ctypes.c_void_p()
        self.check(_LIB.tt_params_create(self.ctx, ctypes.byref(p)))
        self.params = p
        self.check(_LIB.tt_params_add_stages(self.ctx, p, _b(first), _b(last)))
        for name, value in options.items():
            if value is None:
                continue
            self.check(_LIB.tt_params_set(self.ctx, p, name.replace("_", "-").encode(),
                                          _text(value).encode()))
        return p

    def make_job(self):
        j = ctypes.c_void_p()
        self.check(_LIB.tt_job_create(self.ctx, ctypes.byref(j)))
        self.job = j
        return j

    def warn(self):
        if self.job:
            for i in range(_LIB.tt_job_warning_count(self.job)):
                _warnings.warn(_LIB.tt_job_warning(self.job, i).decode("utf-8", "replace"),
                               Warning, stacklevel=3)


def _b(s):
    return None if s is None else s.encode()


def _text(value):
    """An option value as the command line's text."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (list, tuple, np.ndarray)):
        return ",".join(repr(float(v)) for v in np.ravel(value))
    return str(value)


def _ptr(a, ctype):
    return a.ctypes.data_as(ctypes.POINTER(ctype))


def _tree_from_arrays(c, points, radii, parents):
    pts = np.ascontiguousarray(points, dtype=np.float64)
    r = np.ascontiguousarray(radii, dtype=np.float64).ravel()
    par = np.ascontiguousarray(parents, dtype=np.int64).ravel()
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"points must be (N, 3), not {pts.shape}")
    if not (len(r) == len(par) == len(pts)):
        raise ValueError(f"points ({len(pts)}), radii ({len(r)}) and parents ({len(par)}) "
                         "must have the same length")
    tree = ctypes.c_void_p()
    c.check(_LIB.tt_tree_from_points(c.ctx, len(pts), _ptr(pts, ctypes.c_double),
                                     _ptr(r, ctypes.c_double), _ptr(par, ctypes.c_int64),
                                     None, ctypes.byref(tree)))
    return tree


def _tree_to_arrays(c, tree):
    n = ctypes.c_size_t()
    xyz = ctypes.POINTER(ctypes.c_double)()
    rad = ctypes.POINTER(ctypes.c_double)()
    par = ctypes.POINTER(ctypes.c_int64)()
    c.check(_LIB.tt_tree_to_points(c.ctx, tree, ctypes.byref(n), ctypes.byref(xyz),
                                   ctypes.byref(rad), ctypes.byref(par)))
    try:
        k = n.value
        if k == 0:
            return np.zeros((0, 3)), np.zeros(0), np.zeros(0, dtype=np.int64)
        points = np.ctypeslib.as_array(xyz, shape=(k, 3)).copy()
        radii = np.ctypeslib.as_array(rad, shape=(k,)).copy()
        parents = np.ctypeslib.as_array(par, shape=(k,)).copy()
        return points, radii, parents
    finally:
        for a in (xyz, rad, par):
            if a:
                _LIB.tt_free(c.ctx, a)


def surface(points, radii, parents, level=2, caps=True, fit=True, prepare=True, **options):
    """The smooth surface of a centerline tree.

    points (N, 3) LPS mm, radii (N,) mm, parents (N,) the index of each
    point's parent, -1 for a root (an SWC file's columns; any order).
    level: Catmull-Clark levels (0 = the quad base mesh of the tiling);
    caps: close the root and the leaves (a closed surface); fit: fit the
    surface to the radii; prepare: down-sample and clean the joints first
    (False tiles the cross-sections exactly as given).  Other options as the
    command line's prepare, tile and subdivide options (straightest=...,
    limit=True, spacing_factor=...).
    Returns (vertices (V, 3) float64, faces (F, 4) int64), faces counter-
    clockwise seen from outside.
    """
    opts = dict(options, level=int(level), caps=bool(caps), fit="ideal" if fit else "none",
                prepare=bool(prepare))
    with _Context() as c:
        c.make_params(None, None, opts)
        job = c.make_job()
        tree = _tree_from_arrays(c, points, radii, parents)
        _LIB.tt_job_set_raw_tree(job, tree)  # the job owns it now
        c.check(_LIB.tt_pipeline_run(c.ctx, c.params, b"prepare", b"subdivide", job))
        c.warn()
        m = _LIB.tt_job_final_mesh(job)
        if not m or m.contents.face_count == 0:
            raise Error(12, "surface: the pipeline made no mesh")
        m = m.contents
        vertices = np.ctypeslib.as_array(m.points, shape=(m.point_count, 3)).copy()
        faces = np.ctypeslib.as_array(m.faces, shape=(m.face_count, m.face_size))
        return vertices, faces.astype(np.int64)


def extract(volume, spacing, origin, direction, seed=None, **options):
    """The vessel centerline tree of a CT volume.

    volume: a 3-D array indexed volume[i, j, k] (i along the first axis of
    the image, as nibabel's get_fdata() and ITK's index order; a pydicom
    stack [k, j, i] is volume.transpose(2, 1, 0)), values in HU.
    spacing (3,) mm, origin (3,) the LPS position of voxel (0, 0, 0),
    direction (3, 3) whose column c is the LPS direction of index axis c
    (voxel (i,j,k) lies at origin + direction @ (spacing * (i,j,k))).
    From a NIfTI affine A (RAS): direction = diag(-1,-1,1) @ A[:3,:3] / spacing,
    origin = diag(-1,-1,1) @ A[:3, 3].
    seed: a point (LPS mm) inside the vessel to start from; None = the
    widest bright tubular structure.  Other options as the command line's
    extract options (radius_min, radius_max, lumen_low, lumen_high,
    max_trees, roi_min, roi_max, ...).
    Returns (points (N, 3) LPS mm, radii (N,) mm, parents (N,) int64, -1 for
    roots), parents before children.
    """
    vol = np.asarray(volume)
    if vol.ndim != 3:
        raise ValueError(f"volume must be 3-D, not {vol.ndim}-D")
    data = np.asfortranarray(vol, dtype=np.float32)  # i fastest, as tt_volume
    sp = np.ascontiguousarray(spacing, dtype=np.float64).ravel()
    org = np.ascontiguousarray(origin, dtype=np.float64).ravel()
    d = np.ascontiguousarray(np.asarray(direction, dtype=np.float64).reshape(3, 3))
    if sp.size != 3 or org.size != 3:
        raise ValueError("spacing and origin must have 3 values each")
    if seed is not None:
        options = dict(options, seed=seed)
    with _Context() as c:
        c.make_params("extract", "extract", options)
        job = c.make_job()
        v = _LIB.tt_job_volume(job)
        dim = (ctypes.c_size_t * 3)(*data.shape)
        c.check(_LIB.tt_volume_alloc(c.ctx, v, dim, _ptr(org, ctypes.c_double),
                                     _ptr(sp, ctypes.c_double), _ptr(d, ctypes.c_double)))
        ctypes.memmove(v.contents.data, data.ctypes.data, data.nbytes)
        c.check(_LIB.tt_pipeline_run(c.ctx, c.params, b"extract", b"extract", job))
        c.warn()
        return _tree_to_arrays(c, _LIB.tt_job_raw_tree(job))


def run(input_path, outdir, force=False, **options):
    """The whole pipeline, as `tubetree run INPUT -o OUTDIR`: a DICOM directory,
    a volume file (.nii .nii.gz .nrrd .mha) or a centerline file (.swc .vtp
    .tre) in; outdir gets surface.vtp, surface.stl, centerlines, the DICOM
    segmentations, report.json and preview.png.  outdir must not exist unless
    force.  Options as the command line's (level=3, seed=(x, y, z),
    space="RAS", preview=False, ...).  Returns report.json as a dict."""
    with _Context() as c:
        c.make_params(None, None, options)
        job = c.make_job()
        c.check(_LIB.tt_run(c.ctx, c.params, os.fsencode(input_path), os.fsencode(outdir),
                            1 if force else 0, job))
        c.warn()
    with open(os.path.join(outdir, "report.json"), encoding="utf-8") as f:
        return json.load(f)


def phantom(random_seed=1, size=(160, 160, 128), spacing=(0.8, 0.8, 0.8), noise=20.0,
            bone=True):
    """The CTA-like phantom of `tubetree phantom`: a liver-like portal tree
    (vessels 350 HU in 60 HU tissue, partial volume, blur, noise, a bone
    block), centred on LPS (0, 0, 0), deterministic in random_seed.
    Returns (volume [i, j, k] float32 HU, spacing, origin, direction,
    (points, radii, parents) of the true tree)."""
    opt = _lib.PhantomOptions()
    _LIB.tt_phantom_options_default(ctypes.byref(opt))
    opt.seed = int(random_seed)
    opt.dim[:] = [int(x) for x in size]
    opt.spacing[:] = [float(x) for x in spacing]
    opt.noise_sigma = float(noise)
    opt.bone = 1 if bone else 0
    with _Context() as c:
        tree = ctypes.c_void_p()
        c.check(_LIB.tt_phantom_tree(c.ctx, ctypes.byref(opt), ctypes.byref(tree)))
        vol = _lib.Volume()
        _LIB.tt_volume_init(ctypes.byref(vol))
        try:
            c.check(_LIB.tt_phantom_volume(c.ctx, ctypes.byref(opt), tree, ctypes.byref(vol)))
            n = vol.dim[0] * vol.dim[1] * vol.dim[2]
            flat = np.ctypeslib.as_array(vol.data, shape=(n,))
            volume = flat.reshape(tuple(vol.dim), order="F").copy()
            geometry = (np.array(vol.spacing[:]), np.array(vol.origin[:]),
                        np.array(vol.direction[:]).reshape(3, 3))
            truth = _tree_to_arrays(c, tree)
        finally:
            _LIB.tt_volume_free(ctypes.byref(vol))
            _LIB.tt_tree_destroy(tree)
    return (volume,) + geometry + (truth,)
