"""``dqcad.measures`` against meshes whose answer is known by hand: the third mutation round.

Written for the survivors of the seeded sample of ``measures.py`` (docs/testing.md). Each test
builds a mesh whose every count or crossing is worked out here (cubes written out corner by
corner, triangles placed on known planes) and asserts the whole answer.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from dqcad import measures
from dqcad.measures import check_exportable, edge_defects, measure_mesh, self_intersections
from tests.test_mutation_kills_mesh import CUBE_FACES

UNIT = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], dtype=float)


def cubes(*corners, sizes=None, inverted=()):
    """Axis-aligned cubes at ``corners`` (edges ``sizes``, default 1), those numbered in
    ``inverted`` wound inward (a cavity's orientation)."""
    vertices, faces = [], []
    for index, corner in enumerate(corners):
        size = 1.0 if sizes is None else sizes[index]
        vertices.append(UNIT * size + np.asarray(corner, float))
        f = CUBE_FACES + 8 * index
        faces.append(f[:, ::-1] if index in inverted else f)
    return np.concatenate(vertices), np.concatenate(faces)


@pytest.mark.parametrize("labels", list(itertools.permutations(range(4))))
def test_three_faces_of_a_tetrahedron_leave_exactly_its_three_base_edges_open(labels):
    # The three faces around the apex: every edge to the apex is shared by two of them in
    # opposite directions, the three base edges are used once. Every numbering of the corners
    # (odd triangle counts included, where the edge keys cannot all come in twins).
    apex, a, b, c = labels
    faces = np.array([[apex, a, b], [apex, b, c], [apex, c, a]])
    assert edge_defects(faces, 4) == {
        "boundary_edges": 3,
        "non_manifold_edges": 0,
        "misoriented_edges": 0,
        "degenerate_triangles": 0,
    }


def test_an_open_mesh_is_not_judged_for_self_intersection():
    # The self-check needs a closed, oriented mesh: for an open one the count is None (not
    # judged), not 0 (judged and found clean).
    v, f = cubes((0, 0, 0))
    m = measure_mesh(v, f[1:], self_check=True)
    assert m["boundary_edges"] == 3
    assert m["self_intersections"] is None
    closed = measure_mesh(v, f, self_check=True)
    assert closed["self_intersections"] == 0 and closed["valid"]


def test_the_self_check_limit_is_a_triangle_count(monkeypatch):
    # Above SELF_CHECK_TRIANGLES the mesh is not judged (None), at the limit it is.
    v, f = cubes((0, 0, 0), (0.5, 0.5, 0.5))  # two crossing cubes: 24 triangles
    monkeypatch.setattr(measures, "SELF_CHECK_TRIANGLES", 24)
    assert measure_mesh(v, f, self_check=True)["self_intersections"] > 0
    monkeypatch.setattr(measures, "SELF_CHECK_TRIANGLES", 23)
    assert measure_mesh(v, f, self_check=True)["self_intersections"] is None


def test_each_crossing_pair_of_shells_is_counted():
    # Three unit cubes along the diagonal, 0.3 apart: every pair's insides overlap (each axis
    # overlaps by 0.7 or 0.4), so three crossing pairs; all outward at depth 0, no nesting.
    v, f = cubes((0, 0, 0), (0.3, 0.3, 0.3), (0.6, 0.6, 0.6))
    m = measure_mesh(v, f)
    assert (m["shells"], m["overlapping_shells"], m["valid"]) == (3, 3, False)


def test_the_pair_budget_checks_exactly_that_many_pairs(monkeypatch):
    # Two crossing cubes make one pair with overlapping boxes: a budget of one pair judges it.
    v, f = cubes((0, 0, 0), (0.5, 0.5, 0.5))
    monkeypatch.setattr(measures, "_MAX_PAIRS", 1)
    assert measure_mesh(v, f)["overlapping_shells"] == 1
    monkeypatch.setattr(measures, "_MAX_PAIRS", 0)
    assert measure_mesh(v, f)["overlapping_shells"] == 0  # not judged beyond the budget


def test_crossing_shells_far_from_the_origin_are_found():
    # At x = 1e7, float32 (what manifold3d takes) resolves 1 mm; the shells are judged around
    # their common centre, where it resolves 1e-7 mm. Two unit cubes half overlapping there
    # cross, and a cube in a cube's cavity (three shells) nests rightly.
    far = np.array([1e7, -3e7, 2e7])
    v, f = cubes(far, far + 0.5)
    assert measure_mesh(v, f)["overlapping_shells"] == 1
    v, f = cubes(far, far + 0.25, far + 0.375, sizes=(1, 0.5, 0.25), inverted=(1,))
    m = measure_mesh(v, f)
    assert (m["shells"], m["overlapping_shells"], m["valid"]) == (3, 0, True)
    assert m["volume"] == pytest.approx(1 - 0.125 + 0.015625, rel=1e-6)


def test_float32_input_with_a_signed_zero_duplicate_is_welded():
    # A float32 mesh (as read from an STL) whose corner (0, 0, 0) is repeated as (-0, 0, 0) by
    # the faces of x = 0: readers weld the two, so the stored mesh is the closed unit cube.
    v, f = cubes((0, 0, 0))
    v = np.concatenate([v, [[-0.0, 0.0, 0.0]]]).astype(np.float32)
    f = f.copy()
    f[:2][f[:2] == 0] = 8
    m = check_exportable(v, f, True, "cube.stl")
    assert (m["vertices"], m["triangles"], m["valid"]) == (8, 12, True)
    assert m["volume"] == pytest.approx(1.0, rel=1e-15)


# -- self_intersections: triangle pairs on known planes ----------------------------------------
def _pair(p, q):
    v = np.array([*p, *q], dtype=float)
    return v, np.array([[0, 1, 2], [3, 4, 5]])


#: A right triangle in the plane z = 0, legs 4 along x and y.
FLOOR = [(0, 0, 0), (4, 0, 0), (0, 4, 0)]


@pytest.mark.parametrize(
    ("other", "crossing"),
    [
        # a vertical triangle through the floor's inside, across its plane: crosses
        ([(1, 1, -1), (1, 1, 1), (2, 1, 1)], True),
        # the same standing beside the floor (x from 5): plane crossed, triangles apart
        ([(5, 1, -1), (5, 1, 1), (6, 1, 1)], False),
        # above the plane: every corner on one side
        ([(1, 1, 0.5), (1, 1, 1), (2, 1, 1)], False),
        # touching the floor's plane at one corner only (z = 0 at (1, 1, 0))
        ([(1, 1, 0), (1, 1, 1), (2, 1, 1)], False),
        # lying in the floor's plane, overlapping it: flat against it, not crossing
        ([(1, 1, 0), (3, 1, 0), (1, 2, 0)], False),
        # crossing the plane along a line that meets the floor only beyond its hypotenuse
        ([(3, 3, -1), (3, 3, 1), (4, 3, 1)], False),
        # the same line moved inside (x + y < 4 at (1.5, 1.5)): crosses
        ([(1.5, 1.5, -1), (1.5, 1.5, 1), (2.5, 1.5, 1)], True),
        # a slanted triangle, corners on both sides, through the inside
        ([(0.5, 0.5, -2), (3, 0.5, 2), (0.5, 3, 2)], True),
    ],
)
def test_two_triangles_cross_exactly_when_their_plane_pieces_overlap(other, crossing):
    v, f = _pair(FLOOR, other)
    assert self_intersections(v, f) == int(crossing)
    assert self_intersections(v, f[::-1]) == int(crossing)  # the pair in either order
    # corners in another order describe the same triangles
    assert self_intersections(v, f[:, [1, 2, 0]]) == int(crossing)


def test_crossing_pairs_are_counted_one_by_one():
    # k vertical triangles through the floor, each crossing it once and missing the others
    # (parallel planes x = const): k crossing pairs.
    k = 5
    stand = [[(0.5 + 0.5 * i, 0.5, -1), (0.5 + 0.5 * i, 0.5, 1), (0.5 + 0.5 * i, 1.5, 1)]
             for i in range(k)]  # fmt: skip
    v = np.array([*FLOOR, *[p for tri in stand for p in tri]], dtype=float)
    f = np.arange(3 * (k + 1)).reshape(-1, 3)
    assert self_intersections(v, f) == k


def test_far_apart_triangles_of_very_different_sizes_are_judged_in_one_grid():
    # A mesh whose triangles span six orders of magnitude: the broad-phase grid coarsens until
    # it fits; a small triangle through a large one still crosses, a far one does not.
    big = [(0, 0, 0), (4000, 0, 0), (0, 4000, 0)]
    small = [(10, 10, -0.001), (10, 10, 0.001), (10.002, 10, 0.001)]
    far = [(3000, 3000, -1), (3000, 3000, 1), (3001, 3000, 1)]  # beyond the hypotenuse
    v = np.array([*big, *small, *far], dtype=float)
    f = np.arange(9).reshape(-1, 3)
    assert self_intersections(v, f) == 1
    assert self_intersections(v, f[[0, 2]]) == 0


def test_each_wrongly_nested_shell_is_counted():
    # Two outward unit cubes inside an outward 4 mm cube (not cavities): both are at depth 1
    # with the outward orientation, so two shells are wrongly nested; no pair crosses.
    v, f = cubes((0, 0, 0), (0.5, 0.5, 0.5), (2.5, 2.5, 2.5), sizes=(4, 1, 1))
    m = measure_mesh(v, f)
    assert (m["shells"], m["overlapping_shells"], m["valid"]) == (3, 2, False)
    v, f = cubes((0, 0, 0), (0.5, 0.5, 0.5), (2.5, 2.5, 2.5), sizes=(4, 1, 1), inverted=(1, 2))
    m = measure_mesh(v, f)  # as cavities they are right
    assert (m["shells"], m["overlapping_shells"], m["valid"]) == (3, 0, True)
    assert m["volume"] == pytest.approx(64.0 - 2.0, rel=1e-12)


def _stands(xs, depth=1.0, low=0.5):
    """Vertical triangles in the planes x = xs, from ``depth`` below z = 0 to 1 above; their
    piece of z = 0 runs along y from ``low`` for a length of about ``depth``/(1 + depth)."""
    return [[(x, low, -depth), (x, low, 1.0), (x, low + 1.0, 1.0)] for x in xs]


#: Ten triangles crossing FLOOR squarely (their planes x = const, normals across the floor's).
SQUARE = _stands(0.2 + 0.25 * np.arange(10))


@pytest.mark.parametrize(
    ("special", "why"),
    [
        # across the plane by a whole millimetre, overlapping the floor along 1e-8 mm only:
        # from y = 3 - 1e-8 at x = 1, where the floor ends at its hypotenuse y = 3
        ([(1.0, 3.0 - 1e-8, -1.0), (1.0, 3.0 - 1e-8, 1.0), (1.0, 4.0, 1.0)], "short overlap"),
        # 1e-8 mm below the plane (2.5 times "on the plane" at this size, 4e-9 mm)
        (_stands([1.0], depth=1e-8)[0], "shallow"),
    ],
)
def test_a_crossing_just_beyond_the_tolerance_counts_among_many(special, why):
    # Each of the eleven pairs is judged on its own scale: one short or shallow crossing among
    # ten square ones is still a crossing (per-pair unit normals and lines, not batch-wide).
    v = np.array([*FLOOR, *[p for tri in [*SQUARE, special] for p in tri]], dtype=float)
    f = np.arange(len(v)).reshape(-1, 3)
    assert self_intersections(v, f) == 11, why


@pytest.mark.parametrize("shift", [(0.0, 0.0, 0.0), (100.0, -50.0, 30.0), (-1e3, 0.0, 0.0)])
def test_on_the_plane_means_within_1e_9_of_the_mesh_size_wherever_it_sits(shift):
    # The mesh spans 4 mm, so "on the plane" is within 4e-9 mm: a corner 2e-9 below the floor
    # only touches it, one 1e-8 below crosses; the same wherever the pair is placed.
    for depth, crossing in ((2e-9, 0), (1e-8, 1)):
        v = np.array([*FLOOR, *_stands([1.0], depth=depth)[0]], dtype=float) + shift
        assert self_intersections(v, np.array([[0, 1, 2], [3, 4, 5]])) == crossing, depth
