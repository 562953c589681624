"""Surface charts: round trips, points on the surface, outward normals, validity, bad input."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from conftest import assert_close

from pinograsp.charts import (
    DirectionChart,
    DiscChart,
    ProjectionChart,
    distortion_report,
    make_chart,
)
from pinograsp.errors import ChartError, UnknownNameError
from pinograsp.objects import load_object


@pytest.fixture(scope="module", params=["parallelepiped", "duck"])
def obj(request):
    return load_object(request.param)


@pytest.fixture(scope="module")
def torus(tmp_path_factory):
    path = tmp_path_factory.mktemp("torus") / "torus.ply"
    trimesh.creation.torus(major_radius=0.04, minor_radius=0.015).export(path)
    return load_object(path)


@pytest.mark.parametrize("kind", ["disc", "direction", "projection"])
def test_points_on_surface_with_outward_face_normals(obj, kind):
    chart = make_chart(kind, obj)
    coords = chart.sample(np.random.default_rng(0), 2000)
    s = chart.map(coords)
    assert_close(obj.signed_distance(s.points), np.zeros(2000), 1e-9, "on the surface")
    assert_close(s.normals, obj.face_normals[s.faces], 0, "face normals")
    # the point lies in its face: barycentric coordinates within [0, 1]
    bary = trimesh.triangles.points_to_barycentric(obj.mesh.triangles[s.faces], s.points)
    assert bary.min() > -1e-9


@pytest.mark.parametrize("kind", ["disc", "direction"])
def test_coordinate_round_trips(obj, kind):
    chart = make_chart(kind, obj)
    coords = chart.sample(np.random.default_rng(1), 2000)
    if kind == "disc":
        coords = DiscChart.fold(coords)  # the invertible half of the square
    s = chart.map(coords)
    back = chart.inverse(s.points, s.faces)
    assert_close(back, coords, 1e-9, "coordinates -> point -> coordinates")
    again = chart.map(back)
    assert_close(again.points, s.points, 1e-9, "point -> coordinates -> point")


def test_disc_embedding_valid_on_builtins(obj):
    chart = DiscChart(obj)
    assert chart.n_flipped == 0
    assert chart.areas_2d.sum() == pytest.approx(0.5)
    tutte = DiscChart(obj, weights="tutte")
    assert tutte.n_flipped == 0


def test_disc_fold_is_continuous_on_the_diagonal(obj):
    chart = DiscChart(obj)
    u = np.linspace(0.05, 0.95, 50)
    below = np.column_stack([u, 1 - u - 1e-10])
    above = np.column_stack([u, 1 - u + 1e-10])
    assert_close(chart.map(below).points, chart.map(above).points, 1e-6, "across the fold")


def test_direction_chart_is_equal_area_on_the_sphere(tmp_path):
    """On a fine sphere mesh each face's domain share equals its area share."""
    path = tmp_path / "sphere.ply"
    trimesh.creation.icosphere(subdivisions=3, radius=0.05).export(path)
    sphere = load_object(path)
    report = distortion_report(DirectionChart(sphere))
    assert 0.9 < report["ratio_p01"] <= report["ratio_p99"] < 1.1
    assert report["worst_half_share"] > 0.45


def test_domain_shares_sum_to_one(obj):
    for kind in ("disc", "direction"):
        share = make_chart(kind, obj).domain_share()
        assert share.sum() == pytest.approx(1.0)
        assert share.min() >= 0
    disc = DiscChart(obj)
    assert disc.domain_share()[disc.removed_face] == 0.0


def test_distortion_disc_versus_direction(obj):
    disc = distortion_report(DiscChart(obj))
    direction = distortion_report(DirectionChart(obj))
    assert disc["max_over_min"] > 1e4  # the paper's map is extremely distorted
    assert direction["max_over_min"] < 100
    assert direction["worst_half_share"] > 50 * disc["worst_half_share"]


def test_projection_chart_on_a_torus(torus):
    chart = ProjectionChart(torus)
    s = chart.map(chart.sample(np.random.default_rng(2), 500))
    assert_close(torus.signed_distance(s.points), np.zeros(500), 1e-9, "on the torus")
    assert isinstance(make_chart("auto", torus), ProjectionChart)


def test_auto_prefers_direction(obj):
    assert isinstance(make_chart("auto", obj), DirectionChart)


def test_disc_needs_genus_zero(torus):
    with pytest.raises(
        ChartError, match="closed genus-0 mesh; torus has Euler characteristic 0 .genus 1."
    ):
        DiscChart(torus)


def test_direction_needs_star_shape(torus):
    with pytest.raises(ChartError, match="star-shaped about its COM"):
        DirectionChart(torus)


def test_open_mesh_rejected_by_closed_charts(tmp_path):
    mesh = trimesh.creation.box(extents=(0.05, 0.05, 0.05))
    mesh.update_faces(np.arange(len(mesh.faces)) > 1)
    path = tmp_path / "open.ply"
    mesh.export(path)
    with pytest.warns(UserWarning):
        obj = load_object(path)
    for kind in ("disc", "direction"):
        with pytest.raises(ChartError, match="needs a closed surface; open is not closed"):
            make_chart(kind, obj)
    assert isinstance(make_chart("auto", obj), ProjectionChart)


def test_unknown_chart_kind(obj):
    with pytest.raises(
        UnknownNameError, match="unknown chart 'uv'; available: auto, direction, disc, projection"
    ):
        make_chart("uv", obj)


@pytest.mark.parametrize("kind", ["disc", "direction", "projection"])
def test_a_chart_holds_every_face_but_a_discs_removed_triangle(kind):
    """Chart.holds: the faces a chart maps coordinates onto, as a mask of the faces given (any
    shape): every face but the disc's removed triangle, which its inverse refuses."""
    obj = load_object("parallelepiped")
    options = {"removed_face": 3} if kind == "disc" else {}
    chart = make_chart(kind, obj, **options)
    faces = np.arange(len(obj.faces)).reshape(2, -1)
    held = chart.holds(faces)
    assert held.shape == faces.shape and held.dtype == bool
    expected = faces != 3 if kind == "disc" else np.ones_like(faces, dtype=bool)
    np.testing.assert_array_equal(held, expected)
    if kind == "disc":
        points = obj.vertices[obj.faces[[3]]].mean(axis=1)
        with pytest.raises(ChartError):
            chart.inverse(points, np.array([3]))
