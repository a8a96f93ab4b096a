"""TriangleMesh ray queries from numpy arrays, against a brute-force Moller-Trumbore in numpy."""

from __future__ import annotations

import numpy as np
import pytest

import penumbra


def soup(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    centers = rng.random((n, 1, 3)) * 10
    v = (centers + rng.random((n, 3, 3)) - 0.5).reshape(-1, 3)
    return v, np.arange(3 * n).reshape(n, 3)


def brute_force(v, f, o, d, tmin=0.0, tmax=np.inf):
    """Nearest hit per ray over all triangles (float64 Moller-Trumbore)."""
    p0, p1, p2 = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    e1, e2 = p1 - p0, p2 - p0
    n = len(o)
    best_t = np.full(n, np.inf)
    best_i = np.full(n, -1)
    best_uv = np.zeros((n, 2))
    for k in range(len(f)):
        pvec = np.cross(d, e2[k])
        det = pvec @ e1[k]
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            s = o - p0[k]
            u = np.einsum("ij,ij->i", s, pvec) * inv
            q = np.cross(s, e1[k])
            w = np.einsum("ij,ij->i", d, q) * inv
            t = q @ e2[k] * inv
        ok = (det != 0) & (u >= 0) & (w >= 0) & (u + w <= 1) & (t > tmin) & (t < tmax) & (t < best_t)
        best_t[ok] = t[ok]
        best_i[ok] = k
        best_uv[ok, 0] = u[ok]
        best_uv[ok, 1] = w[ok]
    return best_t, best_i, best_uv


@pytest.fixture(scope="module")
def scene():
    rng = np.random.default_rng(7)
    v, f = soup(300, rng)
    o = rng.random((3000, 3)) * 12 - 1
    d = rng.random((3000, 3)) - 0.5
    # Half the rays aimed near a triangle's centre: many hits, some grazing misses.
    aim = v[f[rng.integers(0, 300, 1500)]].mean(axis=1) + (rng.random((1500, 3)) - 0.5) * 0.3
    d[:1500] = aim - o[:1500]
    return v, f, o, d


def test_intersect_agrees_with_brute_force(scene):
    v, f, o, d = scene
    mesh = penumbra.TriangleMesh(v.astype(np.float32), f.astype(np.int32))
    assert len(mesh) == 300 and mesh.vertex_count == 900
    hits = mesh.intersect(o.astype(np.float32), d.astype(np.float32))
    assert len(hits) == 3000
    assert hits.t.dtype == np.float32 and hits.prim.dtype == np.int32
    assert hits.uv.shape == (3000, 2) and hits.normal.shape == (3000, 3)

    def as32(a):
        return a.astype(np.float32).astype(np.float64)  # the same inputs, in f64

    want_t, want_i, want_uv = brute_force(as32(v), f, as32(o), as32(d))
    hit = want_i >= 0
    assert 600 < hit.sum() < 2500, "a mix of hits and misses"
    # Grazing rays may differ between f32 and f64 arithmetic: allow a handful.
    agree = (hits.prim >= 0) == hit
    assert agree.mean() > 0.998
    both = agree & hit & (hits.prim == want_i)
    assert both.sum() > 0.99 * hit.sum()
    np.testing.assert_allclose(hits.t[both], want_t[both], rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(hits.uv[both], want_uv[both], atol=1e-4)
    assert np.isinf(hits.t[hits.prim < 0]).all()
    assert (hits.uv[hits.prim < 0] == 0).all() and (hits.normal[hits.prim < 0] == 0).all()
    # Normals: unit, along (p1 - p0) x (p2 - p0) of the triangle hit.
    p = v[f[hits.prim[both]]]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    np.testing.assert_allclose(hits.normal[both], n, atol=1e-5)


def test_occluded_is_a_hit_within_range(scene):
    v, f, o, d = scene
    mesh = penumbra.TriangleMesh(v, f)
    hits = mesh.intersect(o, d)
    occ = mesh.occluded(o, d)
    assert occ.dtype == np.bool_ and occ.shape == (3000,)
    assert (occ == (hits.prim >= 0)).all()
    # Per-ray tmax: half way to the hit is unoccluded (for rays that hit), just beyond is.
    tmax = np.where(hits.prim >= 0, hits.t * 0.5, np.inf).astype(np.float32)
    assert not mesh.occluded(o, d, tmax=tmax)[hits.prim >= 0].any()
    beyond = np.where(hits.prim >= 0, hits.t * 1.001, np.inf)
    assert (mesh.occluded(o, d, tmax=beyond) == (hits.prim >= 0)).all()
    # tmin past the nearest hit finds a farther one or none.
    far = mesh.intersect(o, d, tmin=np.where(hits.prim >= 0, hits.t * 1.001, 0.0))
    assert (far.t[hits.prim >= 0] > hits.t[hits.prim >= 0]).all()


def test_zero_directions_miss_without_shifting_the_others(scene):
    v, f, o, d = scene
    mesh = penumbra.TriangleMesh(v, f)
    ref = mesh.intersect(o, d)
    d0 = d.copy()
    zero = [0, 5, 4095 % len(d), len(d) - 1]
    d0[zero] = 0.0
    h = mesh.intersect(o, d0)
    keep = np.ones(len(d), bool)
    keep[zero] = False
    assert (h.prim[keep] == ref.prim[keep]).all() and (h.t[keep] == ref.t[keep]).all()
    assert (h.prim[zero] == -1).all() and np.isinf(h.t[zero]).all()
    occ = mesh.occluded(o, d0)
    assert (occ[keep] == (ref.prim[keep] >= 0)).all() and not occ[zero].any()


def test_every_traversal_gives_the_same_answers(scene):
    v, f, o, d = scene
    mesh = penumbra.TriangleMesh(v, f)
    # Camera-like rays too (one origin, a grid of nearby directions), which go in packets.
    ys, xs = np.mgrid[0:64, 0:64]
    cam_d = np.stack([(xs - 32) / 64.0, (ys - 32) / 64.0, np.ones_like(xs, float)], -1).reshape(-1, 3)
    cam_o = np.tile([5.0, 5.0, -8.0], (len(cam_d), 1))
    for origins, directions in [(o, d), (cam_o, cam_d)]:
        ref = mesh.intersect(origins, directions, traversal="single")
        ref_occ = mesh.occluded(origins, directions, traversal="single")
        assert (ref.prim >= 0).sum() > 100
        for mode in ["auto", "interleaved", "packets", "exact"]:
            h = mesh.intersect(origins, directions, traversal=mode)
            assert ((h.prim >= 0) == (ref.prim >= 0)).all(), mode
            if mode in ("interleaved", "exact"):
                assert (h.t == ref.t).all() and (h.prim == ref.prim).all()
            else:
                # Packets may name the other triangle of a near tie (within a few ulps in t).
                np.testing.assert_allclose(h.t, ref.t, rtol=1e-5)
                assert (h.prim == ref.prim).mean() > 0.999, mode
            assert (mesh.occluded(origins, directions, traversal=mode) == ref_occ).all(), mode
    with pytest.raises(ValueError, match='unknown traversal "sideways"'):
        mesh.intersect(o, d, traversal="sideways")
    with pytest.raises(ValueError, match="use auto, single, interleaved, packets"):
        mesh.occluded(o, d, traversal="")


def test_dtypes_and_layouts_give_the_same_answers(scene):
    v, f, o, d = scene
    ref = penumbra.TriangleMesh(v.astype(np.float32), f).intersect(o.astype(np.float32), d.astype(np.float32))
    for fd in (np.int32, np.int64, np.uint32, np.uint16):
        mesh = penumbra.TriangleMesh(v, f.astype(fd))
        # float64 input, and strided views (a column slice of a wider array, reversed rows).
        wide = np.zeros((3000, 7))
        wide[:, 2:5] = o.astype(np.float32)
        rev = d.astype(np.float32)[::-1].copy()[::-1]
        h = mesh.intersect(wide[:, 2:5], rev)
        assert (h.prim == ref.prim).all()
        assert (h.t == ref.t).all()
    lists = penumbra.TriangleMesh(v.tolist(), f.tolist()).intersect(o[:5].tolist(), d[:5].tolist())
    assert (lists.prim == penumbra.TriangleMesh(v, f).intersect(o[:5], d[:5]).prim).all()


def test_wrong_shapes_and_dtypes_are_clear_errors():
    v = np.zeros((3, 3), np.float32)
    v[1, 0] = v[2, 1] = 1
    f = np.array([[0, 1, 2]])
    with pytest.raises(ValueError, match=r"vertices must have shape \(N, 3\), got \(3, 2\)"):
        penumbra.TriangleMesh(np.zeros((3, 2)), f)
    with pytest.raises(TypeError, match="vertices must be float32 or float64, got int64"):
        penumbra.TriangleMesh(np.zeros((3, 3), np.int64), f)
    with pytest.raises(TypeError, match="faces must be an integer array, got float64"):
        penumbra.TriangleMesh(v, f.astype(np.float64))
    with pytest.raises(ValueError, match=r"faces must have shape \(F, 3\)"):
        penumbra.TriangleMesh(v, np.array([0, 1, 2]))
    with pytest.raises(ValueError, match=r"faces\[0\].*index 3 out of range for 3 vertices"):
        penumbra.TriangleMesh(v, np.array([[0, 1, 3]]))
    with pytest.raises(ValueError, match="index -1"):
        penumbra.TriangleMesh(v, np.array([[0, 1, -1]]))
    with pytest.raises(ValueError, match="not finite"):
        penumbra.TriangleMesh(np.full((3, 3), np.nan), f)
    mesh = penumbra.TriangleMesh(v, f)
    o = np.array([[0.2, 0.2, 1.0]])
    dn = np.array([[0, 0, -1.0]])
    with pytest.raises(ValueError, match=r"origins must have shape \(N, 3\), got \(3,\)"):
        mesh.intersect(o[0], dn)
    with pytest.raises(ValueError, match="same length"):
        mesh.intersect(np.vstack([o, o]), dn)
    with pytest.raises(TypeError, match="directions must be float32 or float64"):
        mesh.intersect(o, dn.astype(np.int32))
    with pytest.raises(ValueError, match=r"tmax must be a number or have shape \(1,\)"):
        mesh.occluded(o, dn, tmax=np.ones(2))
    with pytest.raises(ValueError, match="ray 1 has a NaN"):
        mesh.intersect(np.vstack([o, [np.nan, 0, 0]]), np.vstack([dn, dn]))
    # A zero direction is a miss, not an error; the single good ray hits.
    h = mesh.intersect(np.vstack([o, o]), np.vstack([dn, [0, 0, 0]]))
    assert list(h.prim) == [0, -1] and h.t[0] == pytest.approx(1.0)
    assert repr(h) == "Hits(2 rays, 1 hit)"
    empty = mesh.intersect(np.zeros((0, 3)), np.zeros((0, 3)))
    assert len(empty) == 0 and empty.uv.shape == (0, 2)


def test_mesh_reports_itself():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 2, 0]], np.float64)
    m = penumbra.TriangleMesh(v, [[0, 1, 2]])
    assert m.bounds == ([0, 0, 0], [1, 2, 0])
    assert m.faces.tolist() == [[0, 1, 2]] and m.vertices.dtype == np.float32
    assert "1 triangles" in repr(m)


def cube_lattice() -> tuple[np.ndarray, np.ndarray]:
    """27 axis-aligned cubes of side 0.5 at the points of a 3x3x3 lattice of spacing 1."""
    corners = np.array([[(k >> a) & 1 for a in range(3)] for k in range(8)], float) * 0.5
    quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    tris = np.array([[q[0], q[1], q[2]] for q in quads] + [[q[0], q[2], q[3]] for q in quads])
    cells = np.stack(np.meshgrid(*[np.arange(3.0)] * 3, indexing="ij"), -1).reshape(-1, 3)
    v = (cells[:, None, :] + corners[None]).reshape(-1, 3)
    f = (np.arange(len(cells))[:, None, None] * 8 + tris[None]).reshape(-1, 3)
    return v, f


def test_rays_in_the_planes_of_faces_hit_what_they_touch():
    # Axis-aligned rays and diagonals within the cubes' face planes (a zero direction
    # component, the origin on a box face): they meet other cubes on edges and faces, which
    # a slab test taking 0 for 0 times infinity would pass by.
    v, f = cube_lattice()
    steps = np.array([-0.5, 0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0])
    dirs = np.array(
        [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1], [1, 1, 0], [0, -1, 1], [-1, 0, -1]], float
    )
    o = np.array(
        [[x, y, steps[(i * 5 + j * 3) % 9]] for i, x in enumerate(steps) for j, y in enumerate(steps) for _ in dirs]
    )
    d = np.tile(dirs, (81, 1))
    with np.errstate(invalid="ignore"):  # rays parallel to a triangle: NaN barycentrics
        want_t, want_i, _ = brute_force(v, f, o, d)
    assert (want_i >= 0).sum() > len(o) / 3
    mesh = penumbra.TriangleMesh(v, f)
    for mode in ["auto", "single", "interleaved", "packets", "exact"]:
        h = mesh.intersect(o, d, traversal=mode)
        assert ((h.prim >= 0) == (want_i >= 0)).all(), mode
        hit = want_i >= 0
        np.testing.assert_allclose(h.t[hit], want_t[hit], rtol=1e-6, err_msg=mode)
        assert (mesh.occluded(o, d, traversal=mode) == hit).all(), mode
