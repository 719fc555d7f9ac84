"""foot_shape = "urdf": the simulated feet are the foot links' own URDF collision geometry (issue
12's "feet of any shape"): HyQ's URDF sphere gives the same crawl as the generated sphere of the
same radius; Go2's mesh feet crawl; a foot link without one collision geom is refused."""

import pathlib
import re

import mujoco
import pytest

from wbid.robots import CONFIG_DIR, load_config
from wbid.sim import MujocoSim
from wbid.walk import run_walk


def urdf_feet_config(tmp_path, name):
    text = (CONFIG_DIR / f"{name}.toml").read_text()
    path = tmp_path / f"{name}_urdf.toml"
    path.write_text(re.sub(r"^foot_radius", 'foot_shape = "urdf"\nfoot_radius', text, count=1, flags=re.M))
    return load_config(path)


def foot_geom(sim):
    g = sim._foot_geom[sim.config.foot_frames[0]]
    return mujoco.mjtGeom(sim.model.geom_type[g]), sim.model.geom_size[g]


def test_hyq_urdf_sphere_feet_crawl_as_the_generated_spheres(tmp_path):
    cfg = urdf_feet_config(tmp_path, "hyq")
    kind, size = foot_geom(MujocoSim(cfg))
    urdf = pathlib.Path(cfg.urdf_path).read_text()
    radius = float(re.search(r'<link name="lh_foot">.*?<sphere radius="([0-9.]+)"', urdf, re.S).group(1))
    assert kind == mujoco.mjtGeom.mjGEOM_SPHERE and size[0] == pytest.approx(radius, rel=1e-12)
    # the first 2.5 s (a swing and its touchdown; the whole walk is CI time)
    own, generated = (run_walk(c, steps=4, progress=False, max_time=2.5).summary for c in (cfg, load_config("hyq")))
    for key in ("distance", "com_err_xy_rms", "contact_slip_max", "foot_slip_max"):
        assert own[key] == pytest.approx(generated[key], rel=1e-6, abs=1e-9), key
    assert not own["fell"] and own["qp_failures"] == 0


def test_go2_mesh_feet_crawl(tmp_path):
    cfg = urdf_feet_config(tmp_path, "go2")
    kind, _ = foot_geom(MujocoSim(cfg))
    assert kind == mujoco.mjtGeom.mjGEOM_MESH
    result = run_walk(cfg, steps=4, progress=False)
    assert result.ok, result.failed_checks
    assert result.summary["distance"] > 0.09


def test_a_foot_link_without_its_collision_geom_is_refused(tmp_path):
    text = (CONFIG_DIR / "g1.toml").read_text()  # its sole frames are added links: no geometry
    text = text.replace('foot_shape = "sole"', 'foot_shape = "urdf"\nfoot_radius = 0.0')
    text = re.sub(r"^sole_size = .*$", "", text, flags=re.M)
    path = tmp_path / "g1_urdf.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match="collision geoms"):
        MujocoSim(load_config(path))
