"""ctest python_*: the installed tubetree package with Debian's python3-numpy.

    python3 test_python.py NAME WORK_DIR     (PYTHONPATH = PREFIX/lib/python3/dist-packages)
Exit 0 passed, 1 failed, 77 skipped.
"""
import os
import shutil
import sys


def euler(vertices, faces):
    edges = set()
    for f in faces:
        for a, b in zip(f, list(f[1:]) + [f[0]]):
            edges.add((min(a, b), max(a, b)))
    used = len(set(faces.ravel().tolist()))
    return used - len(edges) + len(faces), len(edges)


def check_closed(faces):
    """Every directed edge once and its reverse once: closed, oriented."""
    directed = {}
    for f in faces:
        for a, b in zip(f, list(f[1:]) + [f[0]]):
            directed[(a, b)] = directed.get((a, b), 0) + 1
    for (a, b), n in directed.items():
        assert n == 1, f"edge {a}-{b} used {n} times in one direction"
        assert directed.get((b, a)) == 1, f"edge {a}-{b} has no opposite"


def y_tree():
    import numpy as np
    points = np.array([[0, 0, 0], [0, 0, 8], [0, 0, 16], [0, 0, 24],
                       [6, 0, 32], [12, 0, 40], [-6, 0, 32], [-12, 0, 40]], float)
    radii = np.array([3, 3, 3, 3, 2, 2, 1.5, 1.5])
    parents = np.array([-1, 0, 1, 2, 3, 4, 3, 6])
    return points, radii, parents


def test_surface_y_tree_closed(tt, work):
    import numpy as np
    points, radii, parents = y_tree()
    for level in (0, 1, 2):
        v, f = tt.surface(points, radii, parents, level=level, caps=True)
        assert v.dtype == np.float64 and v.ndim == 2 and v.shape[1] == 3, v.shape
        assert f.ndim == 2 and f.shape[1] == 4, f.shape
        assert f.min() >= 0 and f.max() < len(v)
        chi, e = euler(v, f)
        print(f"level {level}: V={len(v)} E={e} F={len(f)} chi={chi}")
        assert chi == 2, f"level {level}: Euler characteristic {chi}, not 2"
        check_closed(f)
    # the surface lies around the tree: the trunk's vertices at about its radius
    v, f = tt.surface(points, radii, parents, level=2)
    trunk = v[(v[:, 2] > 4) & (v[:, 2] < 18)]
    rad = np.hypot(trunk[:, 0], trunk[:, 1])
    print(f"trunk radius {rad.mean():.3f} mm (given 3)")
    assert abs(rad.mean() - 3) < 0.15, rad.mean()
    # without caps: open at the root and two leaves
    v, f = tt.surface(points, radii, parents, level=1, caps=False)
    chi, _ = euler(v, f)
    assert chi == 2 - 3, f"uncapped Y: Euler characteristic {chi}, not -1"
    # level 2 has 16 times the quads of level 0
    _, f0 = tt.surface(points, radii, parents, level=0)
    _, f2 = tt.surface(points, radii, parents, level=2, fit=False, prepare=False)
    _, f0p = tt.surface(points, radii, parents, level=0, prepare=False)
    assert len(f2) == 16 * len(f0p), (len(f2), len(f0p))


def test_errors(tt, work):
    import numpy as np
    points, radii, parents = y_tree()
    bad = parents.copy()
    bad[2] = 5  # 2 -> 5 -> 4 -> 3 -> 2: a cycle
    try:
        tt.surface(points, radii, bad)
        raise AssertionError("a cycle did not raise")
    except tt.Error as e:
        print(f"cycle: {e}")
        assert e.status == 5 and e.name == "TT_ERR_TOPOLOGY", (e.status, e.name)
        assert "cycle" in e.message
    r = radii.copy()
    r[4] = -1
    try:
        tt.surface(points, r, parents)
        raise AssertionError("a negative radius did not raise")
    except tt.Error as e:
        assert e.status == 4, e.status
    try:
        tt.surface(points, radii, parents, level=11)
        raise AssertionError("level 11 did not raise")
    except tt.Error as e:
        print(f"level 11: {e}")
        assert e.status == 1 and "level" in e.message, (e.status, e.message)
    try:
        tt.surface(points, radii, parents, no_such_option=1)
        raise AssertionError("an unknown option did not raise")
    except tt.Error as e:
        assert e.status == 1, e.status
    try:
        tt.run(os.path.join(work, "does-not-exist.nii.gz"), os.path.join(work, "out"))
        raise AssertionError("a missing input did not raise")
    except tt.Error as e:
        print(f"missing input: {e}")
        assert e.status != 0 and "does-not-exist" in e.message
        assert not os.path.exists(os.path.join(work, "out"))
    assert isinstance(tt.__version__, str) and tt.__version__.count(".") == 2


def test_extract_phantom(tt, work):
    import numpy as np
    vol, spacing, origin, direction, truth = tt.phantom(size=(96, 96, 80), spacing=(1, 1, 1))
    assert vol.shape == (96, 96, 80) and vol.dtype == np.float32
    # the phantom's vessels are bright: the volume holds HU, not zeros
    assert vol.max() > 300 and abs(np.median(vol) - 60) < 20, (vol.max(), np.median(vol))
    # a scanner's CT has air around the patient, which is how tubetree tells HU
    # from other units in an array without a modality; the phantom has none
    vol[:3, :, :] = vol[-3:, :, :] = vol[:, :3, :] = vol[:, -3:, :] = -1000.0
    points, radii, parents = tt.extract(vol, spacing, origin, direction)
    print(f"extracted {len(points)} points, {int((parents < 0).sum())} roots; "
          f"truth {len(truth[0])} points")
    assert len(points) > 20 and (parents < 0).sum() == 1
    assert points.shape == (len(radii), 3) and parents.dtype == np.int64
    assert all(0 <= p < i for i, p in enumerate(parents) if p >= 0)
    # every extracted point near the true tree (LPS geometry carried through)
    tp = truth[0]
    d = np.sqrt(((points[:, None, :] - tp[None, :, :]) ** 2).sum(-1)).min(1)
    print(f"distance to the true tree: median {np.median(d):.2f} mm, max {d.max():.2f} mm")
    assert np.median(d) < 1.0, np.median(d)
    # the same volume in a pydicom-like [k, j, i] array, transposed back, is the same
    p2, r2, _ = tt.extract(np.ascontiguousarray(vol.transpose(2, 1, 0)).transpose(2, 1, 0),
                           spacing, origin, direction)
    assert np.array_equal(p2, points) and np.array_equal(r2, radii)
    # geometry matters: an origin moved by 10 mm moves the tree by 10 mm
    p3, _, _ = tt.extract(vol, spacing, origin + np.array([10.0, 0, 0]), direction)
    assert len(p3) == len(points) and np.allclose(p3 - points, [10, 0, 0], atol=1e-6)
    # a seed outside the volume, and a volume without vessels: TT_ERR_NOT_FOUND (9)
    for v, seed in ((vol, origin - 50.0), (np.full((40, 40, 40), 60, np.float32), None)):
        try:
            tt.extract(v, spacing, origin, direction, seed=seed)
            raise AssertionError("no vessel to find did not raise")
        except tt.Error as e:
            print(f"nothing to find: {e}")
            assert e.status == 9, e.status


def test_run_report(tt, work):
    import subprocess
    prefix = os.environ["TT_PREFIX"]
    phantom = os.path.join(work, "phantom")
    out = os.path.join(work, "result")
    subprocess.run([os.path.join(prefix, "bin", "tubetree"), "phantom", "-o", phantom,
                    "--size", "96,96,80", "--spacing", "1,1,1"], check=True)
    report = tt.run(os.path.join(phantom, "dicom"), out, level=1, preview=False)
    assert isinstance(report, dict)
    files = sorted(os.listdir(out))
    print("files:", files)
    for f in ("surface.vtp", "surface.stl", "centerlines.swc", "report.json", "labelmap.nii.gz",
              "labelmap-seg.dcm"):
        assert f in files, f
    assert "preview.png" not in files
    text = str(report)
    assert "0.1.0" in text or tt.__version__ in text
    # an existing outdir is TT_ERR_EXISTS (11) unless force
    try:
        tt.run(os.path.join(phantom, "dicom"), out)
        raise AssertionError("an existing outdir did not raise")
    except tt.Error as e:
        assert e.status == 11, e.status
    report2 = tt.run(os.path.join(phantom, "truth.swc"), out, force=True, level=0, seg=False)
    assert isinstance(report2, dict) and "surface-seg.dcm" not in os.listdir(out)


def main():
    name, work = sys.argv[1], sys.argv[2]
    try:
        import numpy  # noqa: F401
    except ImportError:
        print("numpy missing: install python3-numpy (apps/install-deps.sh)")
        return 77
    import tubetree as tt
    print(f"tubetree {tt.__version__} from {tt.__file__}, library {tt._LIB_PATH}")
    prefix = os.environ.get("TT_PREFIX")
    assert prefix and os.path.realpath(tt.__file__).startswith(os.path.realpath(prefix)), \
        "not the installed package"
    # the installed distribution's metadata (importlib.metadata, as pip show reads it)
    from importlib import metadata
    assert metadata.version("tubetree") == tt.__version__, metadata.version("tubetree")
    assert metadata.metadata("tubetree")["License"] == tt.__license__ == "BSD-3-Clause"
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    globals()["test_" + name](tt, work)
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
