"""ctypes declarations of the part of libtubetree.so.0 the package uses.

Mirrors of public structs (tt_mesh, tt_volume, tt_phantom_options) follow
the public headers field for field; everything else is reached through
functions.  Internal: use the functions of the tubetree package.
"""
import ctypes
import ctypes.util
import os

from ctypes import (POINTER, Structure, c_char_p, c_double, c_float, c_int, c_int32, c_int64,
                    c_size_t, c_uint, c_uint32, c_uint64, c_void_p)


def _library_path():
    env = os.environ.get("TUBETREE_LIBRARY")
    if env:
        return env
    try:
        from . import _build  # written by cmake --install
        return os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                             _build.LIBDIR, _build.LIBRARY))
    except ImportError:
        return ctypes.util.find_library("tubetree") or "libtubetree.so.0"


class Mesh(Structure):  # tt_mesh
    _fields_ = [("point_count", c_size_t), ("face_count", c_size_t), ("face_size", c_uint),
                ("points", POINTER(c_double)), ("faces", POINTER(c_uint32)),
                ("normals", POINTER(c_float)), ("face_segment", POINTER(c_int32)),
                ("point_capacity", c_size_t), ("face_capacity", c_size_t),
                ("ctx_", c_void_p)]


class Volume(Structure):  # tt_volume
    _fields_ = [("dim", c_size_t * 3), ("origin", c_double * 3), ("spacing", c_double * 3),
                ("direction", c_double * 9), ("data", POINTER(c_float)), ("meta", c_void_p),
                ("ctx_", c_void_p)]


class PhantomOptions(Structure):  # tt_phantom_options
    _fields_ = [("seed", c_uint64), ("dim", c_size_t * 3), ("spacing", c_double * 3),
                ("direction", c_double * 9), ("noise_sigma", c_double), ("vessel_hu", c_double),
                ("tissue_hu", c_double), ("blur_mm", c_double), ("bone", c_int),
                ("bone_hu", c_double), ("r_max", c_double), ("r_min", c_double),
                ("max_segments", c_size_t), ("kind", c_int), ("bias", c_double),
                ("fat_value", c_double), ("vein", c_int)]


_P = c_void_p  # opaque pointers: tt_context*, tt_params*, tt_job*, tt_tree*
_S = c_int     # tt_status

_SIGNATURES = {
    "tt_status_name": (c_char_p, [c_int]),
    "tt_context_create": (_P, [c_void_p]),
    "tt_context_destroy": (None, [_P]),
    "tt_context_message": (c_char_p, [_P]),
    "tt_context_status": (_S, [_P]),
    "tt_warning_count": (c_size_t, [_P]),
    "tt_warning": (c_char_p, [_P, c_size_t]),
    "tt_free": (None, [_P, c_void_p]),
    "tt_tree_from_points": (_S, [_P, c_size_t, POINTER(c_double), POINTER(c_double),
                                 POINTER(c_int64), POINTER(c_int64), POINTER(_P)]),
    "tt_tree_to_points": (_S, [_P, _P, POINTER(c_size_t), POINTER(POINTER(c_double)),
                               POINTER(POINTER(c_double)), POINTER(POINTER(c_int64))]),
    "tt_tree_destroy": (None, [_P]),
    "tt_tree_segment_count": (c_size_t, [_P]),
    "tt_volume_alloc": (_S, [_P, POINTER(Volume), POINTER(c_size_t), POINTER(c_double),
                             POINTER(c_double), POINTER(c_double)]),
    "tt_volume_init": (None, [POINTER(Volume)]),
    "tt_volume_free": (None, [POINTER(Volume)]),
    "tt_phantom_options_default": (None, [POINTER(PhantomOptions)]),
    "tt_phantom_tree": (_S, [_P, POINTER(PhantomOptions), POINTER(_P)]),
    "tt_phantom_volume": (_S, [_P, POINTER(PhantomOptions), _P, POINTER(Volume)]),
    "tt_params_create": (_S, [_P, POINTER(_P)]),
    "tt_params_destroy": (None, [_P]),
    "tt_params_add_stages": (_S, [_P, _P, c_char_p, c_char_p]),
    "tt_params_set": (_S, [_P, _P, c_char_p, c_char_p]),
    "tt_job_create": (_S, [_P, POINTER(_P)]),
    "tt_job_destroy": (None, [_P]),
    "tt_job_volume": (POINTER(Volume), [_P]),
    "tt_job_set_raw_tree": (None, [_P, _P]),
    "tt_job_raw_tree": (_P, [_P]),
    "tt_job_final_mesh": (POINTER(Mesh), [_P]),
    "tt_job_warning_count": (c_size_t, [_P]),
    "tt_job_warning": (c_char_p, [_P, c_size_t]),
    "tt_pipeline_run": (_S, [_P, _P, c_char_p, c_char_p, _P]),
    "tt_run": (_S, [_P, _P, c_char_p, c_char_p, c_int, _P]),
}


def load():
    path = _library_path()
    lib = ctypes.CDLL(path)
    for name, (res, args) in _SIGNATURES.items():
        f = getattr(lib, name)
        f.restype = res
        f.argtypes = args
    return lib, path
