"""The node protocol: checked, frozen nodes; children, walk, placements, cached; the registries."""

from __future__ import annotations

from dataclasses import dataclass

import manifold3d
import numpy as np
import pytest
from pytransform3d.transformations import concat, transform_from

import dqcad
import dqcad.bodies.nodes as nodes
from dqcad.bodies.tree import Body
from dqcad.dsl.planar import signed_area
from dqcad.errors import GeometryError, InputError, KernelError
from dqcad.kernels import brep, mesh
from dqcad.tolerances import Tolerance, as_tolerance, check_positive, check_segments

NODE_CLASSES = [
    nodes.Box,
    nodes.Cylinder,
    nodes.Sphere,
    nodes.Union,
    nodes.Difference,
    nodes.Intersection,
    nodes.Moved,
    nodes.MeshLeaf,
    nodes.ShapeLeaf,
    nodes.Sweep,
    nodes.Loft,
    nodes.Thicken,
]


def T(x, y, z):
    return dqcad.DualQuaternion.from_translation((x, y, z))


def straight(length, k=2):
    m = np.repeat(np.eye(4)[None], k, axis=0)
    m[:, 2, 3] = np.linspace(0.0, length, k)
    return m


# -- checked at construction ------------------------------------------------------------------
@pytest.mark.parametrize(
    ("build", "named"),
    [
        (lambda: nodes.Cylinder(r=-1, h=2), "radius r"),
        (lambda: nodes.Cylinder(r=1, h=0), "height h"),
        (lambda: nodes.Cylinder(r=1, h=1, segments=2), "segments"),
        (lambda: nodes.Box(size=(1, 2)), "size"),
        (lambda: nodes.Box(size=(1, -2, 3)), "size"),
        (lambda: nodes.Sphere(r=float("nan")), "radius r"),
        (lambda: nodes.Union(()), "child"),
        (lambda: nodes.Union((dqcad.box(1), 3)), "child 1"),
        (lambda: nodes.Moved(dqcad.box(1), np.diag([2.0, 1, 1, 1])), "rigid"),
        (lambda: nodes.Moved("box", np.eye(4)), "Moved"),
        (lambda: nodes.MeshLeaf(np.zeros((3, 3)), np.zeros((4, 3), int)), "vertices"),
        (lambda: nodes.ShapeLeaf(None, Tolerance()), "shape"),
    ],
)
def test_direct_construction_is_checked(build, named):
    with pytest.raises(InputError, match=named):
        build()


def test_direct_nodes_build_what_the_factories_build():
    assert nodes.Cylinder(r=2, h=3, segments=40).volume == pytest.approx(
        dqcad.cylinder(2, 3, segments=40).volume, rel=1e-12
    )
    assert nodes.Box(size=[1, 2, 3]).size == (1.0, 2.0, 3.0)
    assert nodes.Box(size=(1, 2, 3)).volume == pytest.approx(6.0, rel=1e-12)


def test_arrays_are_read_only_copies():
    source = np.eye(4)
    moved = dqcad.box(10).moved(source)
    with pytest.raises(ValueError, match="read-only"):
        moved.matrix[0, 3] = 100
    direct = nodes.Moved(dqcad.box(10), source)
    source[0, 3] = 5.0
    assert direct.matrix[0, 3] == 0.0
    assert direct.bounding_box[0][0] == 0.0

    path = straight(5.0, 4)
    body = dqcad.sweep(dqcad.circle(1.0), path)
    path[:, 0, 3] = 7.0  # the caller's array changes; the node's copy does not
    assert not body.path.flags.writeable and body.path[0, 0, 3] == 0.0
    grid = body.section_grid()
    for array in (grid.t, grid.matrices, *grid.loops, *grid.local):
        assert not array.flags.writeable


def test_mesh_leaf_keeps_its_own_arrays():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    leaf = dqcad.Body.from_mesh(v, f)
    v[3, 2] = 10.0
    assert not leaf.vertices.flags.writeable
    assert leaf.volume == pytest.approx(1.0 / 6.0, rel=1e-12)


# -- children, walk, placements, cached -------------------------------------------------------
def test_children_on_every_node():
    a, b = dqcad.box(1), dqcad.sphere(1)
    assert a.children == () and dqcad.sweep(dqcad.circle(1), straight(2)).children == ()
    moved = a.moved(T(1, 0, 0))
    assert moved.children == (a,)
    assert (a + b).children == (a, b)
    assert (a - b).children == (a, b) and (a & b).children == (a, b)


def test_walk_and_placements_compose_moves():
    # Judged with pytransform3d: the placement of the inner box is the product of the moves.
    inner = dqcad.box(1)
    m1 = transform_from(np.eye(3), [1.0, 2.0, 3.0])
    angle = 0.3
    rz = np.array(
        [[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]]
    )
    m2 = transform_from(rz, [0.0, 0.0, 5.0])
    tree = (inner.moved(m1) + dqcad.sphere(1)).moved(m2)
    kinds = [type(n).__name__ for n in tree.walk()]
    assert kinds == ["Moved", "Union", "Moved", "Box", "Sphere"]
    placed = [p for _, p in tree.placements()]
    np.testing.assert_allclose(placed[0], np.eye(4))  # the root
    np.testing.assert_allclose(placed[1], m2, atol=1e-12)  # the union, under the outer move
    np.testing.assert_allclose(placed[3], concat(m1, m2), atol=1e-12)  # the box
    np.testing.assert_allclose(placed[4], m2, atol=1e-12)  # the sphere


def test_cached_computes_once_and_stays_out_of_the_fields():
    body = dqcad.box(2)
    calls = []

    def compute():
        calls.append(1)
        return 42

    assert body.cached(("test", 1), compute) == 42
    assert body.cached(("test", 1), compute) == 42
    assert calls == [1]
    assert "test" not in repr(body)
    assert body.volume == pytest.approx(8.0)  # the mesh kernel keeps its Manifold there too
    assert body.cached(("mesh", "manifold"), lambda: None) is body.mesh()


def test_public_names_are_factories_and_body_only():
    for cls in NODE_CLASSES:
        assert cls.__name__ not in dqcad.__all__
        assert getattr(dqcad.bodies, cls.__name__) is cls
    assert "Body" in dqcad.__all__ and "sweep" in dqcad.__all__


# -- the registries -----------------------------------------------------------------------------
def test_every_node_class_has_a_handler_in_both_kernels():
    default_mesh = mesh.mesh_handler.dispatch(object)
    default_brep = brep.brep_handler.dispatch(object)
    for cls in NODE_CLASSES:
        assert mesh.mesh_handler.dispatch(cls) is not default_mesh, cls
        assert brep.brep_handler.dispatch(cls) is not default_brep, cls


@dataclass(frozen=True, eq=False)
class Tetrahedron(Body):
    """A node type the kernels do not know, registered by the test."""

    edge: float


@dataclass(frozen=True, eq=False)
class Unknown(Body):
    """A node type nobody registers."""


def test_a_new_node_type_registers_a_mesh_handler():
    with pytest.raises(InputError, match="Unknown"):
        Unknown().mesh()
    with pytest.raises(KernelError, match="Unknown"):
        brep.brep_handler(Unknown(), 0.01, 5.0)

    @mesh.mesh_handler.register(Tetrahedron)
    def _(node):
        e = node.edge
        v = np.array([[0, 0, 0], [e, 0, 0], [0, e, 0], [0, 0, e]], dtype=float)
        f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
        return mesh.manifold_from_triangles(v, f, "the test tetrahedron")

    tet = Tetrahedron(3.0)
    assert tet.volume == pytest.approx(27.0 / 6.0, rel=1e-12)
    # Composes with the registered nodes: a moved copy and a union.
    both = tet + tet.moved(T(10, 0, 0))
    assert both.volume == pytest.approx(2 * 27.0 / 6.0, rel=1e-12)


def test_a_subclass_uses_its_base_handler():
    @dataclass(frozen=True, eq=False)
    class Crate(nodes.Box):
        pass

    assert mesh.mesh_handler.dispatch(Crate) is mesh.mesh_handler.dispatch(nodes.Box)
    assert Crate(size=(1, 2, 3)).volume == pytest.approx(6.0, rel=1e-12)


def test_from_manifold_checks_the_type_in_the_kernel():
    with pytest.raises(InputError, match="manifold3d.Manifold"):
        dqcad.Body.from_manifold("not a manifold")
    leaf = dqcad.Body.from_manifold(manifold3d.Manifold.cube((1, 2, 3)))
    assert leaf.volume == pytest.approx(6.0, rel=1e-12)


# -- what nodes offer kernels ------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["sweep", "loft"])
def test_section_grid_resamples_the_same_node(kind):
    # A twisting path cuts the rect's straight edges; the node's denser grid reuses its own
    # cuts and must equal what a fresh call with that sample count builds.
    curve = dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, 30), rotate=(0, 20, 70))])
    if kind == "sweep":
        body = dqcad.sweep(dqcad.rect(4, 2), curve)
        again = dqcad.sweep(dqcad.rect(4, 2), curve, samples=17).section_grid()
    else:
        body = dqcad.loft([dqcad.rect(4, 2), dqcad.rect(3, 3)], curve)
        again = dqcad.loft([dqcad.rect(4, 2), dqcad.rect(3, 3)], curve, samples=17).grid
    assert body.section_grid() is body.grid
    assert any((p > 1).any() for p in body.grid.pieces)
    dense = body.section_grid(samples=17)
    assert len(dense.t) == 17
    np.testing.assert_allclose(dense.matrices, again.matrices, atol=1e-12)
    for a, b in zip(dense.loops, again.loops, strict=True):
        np.testing.assert_allclose(a, b, atol=1e-12)
    assert body.frame_curve is curve
    assert dqcad.sweep(dqcad.circle(1), straight(3)).frame_curve is None


def test_thickened_grid_resamples_and_describes_its_rim():
    net = dqcad.FrameNet(
        [[dqcad.frame((x, y, 0.0)) for y in (0.0, 10.0, 20.0)] for x in (0.0, 10.0, 20.0)]
    )
    body = dqcad.thicken(net, 1.0)
    assert body.frame_net is net
    grid = body.section_grid(samples=(5, 7))
    assert grid.points.shape[:2] == (5, 7)
    ring = dqcad.thicken(dqcad.FrameNet(
        [[dqcad.frame((10 * np.cos(a), 10 * np.sin(a), z), rotate=(0, 0, 0)) for z in (0, 5, 10)]
         for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)],
        kind="bspline", closed=(True, False),
    ), 1.0, bottom=True)  # fmt: skip
    rim = ring.grid.bottom_rim()
    assert rim.flatness() < 1e-9
    np.testing.assert_allclose(np.abs(rim.axis), [0.0, 0.0, 1.0], atol=1e-9)
    assert float(np.dot(rim.axis, [0, 0, 1])) > 0.0  # into the tube


def test_node_frames_for_the_renderer():
    curve = dqcad.FrameCurve([dqcad.frame(), dqcad.frame((0, 0, 20)), dqcad.frame((5, 0, 40))])
    body = dqcad.sweep(dqcad.circle(1), curve)
    frames = body.node_frames()
    assert frames.control.shape == (3, 4, 4) and frames.samples.shape == body.grid.matrices.shape
    assert dqcad.box(1).node_frames() is None


# -- one home per helper -----------------------------------------------------------------------
def test_as_tolerance_and_checkers():
    assert as_tolerance(None) == dqcad.get_tolerance()
    t = Tolerance(0.1, 3.0)
    assert as_tolerance(t) is t
    with dqcad.tolerance(angular=7.0):
        assert as_tolerance(0.05) == Tolerance(0.05, 7.0)
    with pytest.raises(InputError, match="B-rep tolerance"):
        as_tolerance(-1.0, "B-rep tolerance")
    assert check_segments(None, "x") is None and check_segments(np.int64(5), "x") == 5
    for bad in (True, 2, 3.0):
        with pytest.raises(InputError, match="segments >= 3 for x"):
            check_segments(bad, "x")
    assert check_positive("2.5", "size") == 2.5
    with pytest.raises(InputError, match="for size"):
        check_positive(0, "size")


def test_signed_area_against_closed_forms():
    square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    assert signed_area(square) == pytest.approx(2.0)
    assert signed_area(square[::-1]) == pytest.approx(-2.0)
    n = 720
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    circle = np.column_stack([3 * np.cos(a), 3 * np.sin(a)])
    assert signed_area(circle) == pytest.approx(0.5 * n * 9 * np.sin(2 * np.pi / n), rel=1e-12)


def test_from_build123d_refuses_a_bare_face_at_once():
    build123d = pytest.importorskip("build123d")
    face = build123d.Face.make_rect(2, 3)
    with pytest.raises(GeometryError, match="solid"):
        dqcad.Body.from_build123d(face)
