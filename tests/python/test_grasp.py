"""The grasp analysis from numpy arrays equals the C++ library's (`coopmanip grasp --json`)."""

import json

import numpy
import pytest

import coopmanip
from conftest import coopmanip as cli


def test_the_three_person_table_equals_the_command_line(source):
    expected = json.loads(cli("grasp", "--json", source / "examples" / "three_person_table.yaml").stdout)
    points = [[1.0, 0.0, 0.0], [-1.0, 0.5, 0.0], [-1.0, -0.5, 0.0]]
    g = coopmanip.GraspMatrix(points, reference=[0, 0, 0], members=[[0, 1], [0, 2], [1, 2]])
    for block in ("G", "W", "E", "Ebar", "Itilde"):
        numpy.testing.assert_allclose(getattr(g, block), numpy.array(expected[block]), rtol=0, atol=1e-12,
                                      err_msg=block)
    f, m = g.solve([0, 0, 100, 0, 0, 0], tensions=[-5, -5, -5], moments=[0] * 9)
    numpy.testing.assert_allclose(f, [w["force"] for w in expected["wrenches"]], atol=1e-12)
    numpy.testing.assert_allclose(m, [w["moment"] for w in expected["wrenches"]], atol=1e-12)
    resultant, tensions, moments = g.decompose(f, m)
    numpy.testing.assert_allclose(resultant, [0, 0, 100, 0, 0, 0], atol=1e-12)
    numpy.testing.assert_allclose(tensions, [-5, -5, -5], atol=1e-12)
    numpy.testing.assert_allclose(moments, numpy.zeros(9), atol=1e-12)
    assert coopmanip.mobility([7, 7, 7]) == expected["mobility"]
    assert g.members.tolist() == [[0, 1], [0, 2], [1, 2]]


def test_default_members_and_a_random_layout_solve_back():
    rng = numpy.random.default_rng(3)
    points = rng.uniform(-1, 1, size=(5, 3))
    g = coopmanip.GraspMatrix(points)
    numpy.testing.assert_allclose(g.reference, points.mean(axis=0))
    assert g.G.shape == (30, 30) and g.members.shape == (9, 2)
    wrench, t, tau = rng.normal(size=6), rng.normal(size=9), rng.normal(size=15)
    f, m = g.solve(wrench, t, tau)
    back = g.G @ numpy.concatenate([f.ravel(), m.ravel()])
    numpy.testing.assert_allclose(back, numpy.concatenate([wrench, t, tau]), atol=1e-9)


def test_bad_layouts_raise_grasp_errors():
    with pytest.raises(coopmanip.GraspError, match="coincide|distinct"):
        coopmanip.GraspMatrix([[0, 0, 0], [0, 0, 0]])
    with pytest.raises(coopmanip.GraspError, match=r"an \(N, 3\) array"):
        coopmanip.GraspMatrix([[0, 0], [1, 1]])
    g = coopmanip.GraspMatrix([[0, 0, 0], [1, 0, 0]])
    with pytest.raises(coopmanip.GraspError, match="expected 1 tensions and 5 internal moments"):
        g.solve([0] * 6, [0, 0], [0] * 5)
    with pytest.raises(coopmanip.GraspError):
        coopmanip.mobility([6, 5])
