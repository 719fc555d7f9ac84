"""COLLADA reader (wbid.sim.collada) against coal's assimp loader and the STL collision meshes."""

import numpy as np
import pytest

from wbid.robots import example_robot_data_dir
from wbid.sim.collada import load_collada
from wbid.sim.spec import _coal_mesh


def _triangle_coords(v, f):
    return np.sort(np.round(v[f].reshape(-1, 9), 6), axis=0)


@pytest.mark.parametrize("mesh", ["trunk/trunk.dae", "leg/upperleg.dae", "leg/lowerleg.dae"])
def test_sim_collada_matches_coal_on_hyq(mesh):
    path = str(example_robot_data_dir() / "hyq_description/meshes" / mesh)
    v, f = load_collada(path)
    cv, cf = _coal_mesh(path)
    np.testing.assert_allclose(_triangle_coords(v, f), _triangle_coords(cv, cf), atol=2e-6)


def test_sim_collada_multi_material_go2_thigh():
    """Two <triangles> groups sharing one vertex source: every vertex used, same box as the
    STL collision hull (coal 3.0.3 garbles this file)."""
    d = example_robot_data_dir() / "go2_description"
    v, f = load_collada(d / "visuals/thigh.dae")
    assert f.max() + 1 == len(v) and len(np.unique(f)) == len(v)
    hull, _ = _coal_mesh(str(d / "collisions/thigh_convex.stl"))
    np.testing.assert_allclose(v.min(0), hull.min(0), atol=1e-3)
    np.testing.assert_allclose(v.max(0), hull.max(0), atol=1e-3)
