"""Robot configurations, URDF cleaning and reference postures (wbid.robots)."""

import pathlib
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from wbid import robots
from wbid.robots import (
    available_configs,
    build_model,
    clean_urdf,
    example_robot_data_dir,
    load_config,
    reference_configuration,
)

ROBOTS = ["hyq", "solo12", "go2"]


def test_sim_bundled_configs():
    assert set(ROBOTS) <= set(available_configs())


def test_sim_example_robot_data_dir(monkeypatch):
    d = example_robot_data_dir()
    assert (d / "hyq_description").is_dir()
    monkeypatch.setattr(sys, "path", [])
    monkeypatch.setattr(sys, "prefix", "/nonexistent")
    with pytest.raises(FileNotFoundError):
        example_robot_data_dir()


@pytest.mark.parametrize("name", ROBOTS)
def test_sim_config_frames_and_reference(name):
    cfg = load_config(name)
    assert cfg.urdf_path.is_file() and cfg.srdf_path.is_file()
    model = build_model(cfg)
    assert model.nq == 19 and model.nv == 18
    for f in cfg.foot_frames:
        assert model.existFrame(f), f
    q = reference_configuration(cfg, model)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    z = np.array([data.oMf[model.getFrameId(f)].translation[2] for f in cfg.foot_frames])
    assert z.min() == pytest.approx(cfg.foot_radius, abs=1e-12)
    assert z.max() - z.min() < 1e-3  # all four feet on the ground
    assert np.linalg.norm(q[3:7]) == pytest.approx(1.0)
    gains = cfg.controller
    assert gains.kp_com > 0 and gains.kd_com > 0 and cfg.gait.swing_duration > 0


def _inertia(el):
    a = {k: float(el.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    return np.array([[a["ixx"], a["ixy"], a["ixz"]],
                     [a["ixy"], a["iyy"], a["iyz"]],
                     [a["ixz"], a["iyz"], a["izz"]]])


@pytest.mark.parametrize("name", ROBOTS)
def test_sim_clean_urdf(name):
    cfg = load_config(name)
    text = clean_urdf(cfg.urdf_path, cfg.robots_dir)
    assert "package://" not in text
    root = ET.fromstring(text)
    assert root.find("mujoco/compiler").get("discardvisual") == "false"
    for mesh in root.iter("mesh"):
        p = pathlib.Path(mesh.get("filename"))
        assert p.is_absolute() and p.is_file(), p
    for link in root.iter("link"):
        inertial = link.find("inertial")
        if inertial is None or float(inertial.find("mass").get("value")) == 0.0:
            continue
        ev = np.linalg.eigvalsh(_inertia(inertial.find("inertia")))
        assert ev[0] > 0 and ev[0] + ev[1] >= ev[2] * (1 - 1e-12), link.get("name")


def test_sim_clean_urdf_keeps_valid_inertias_and_fixes_singular_ones():
    cfg = load_config("hyq")
    root = ET.fromstring(cfg.urdf_text())
    links = {l.get("name"): l for l in root.iter("link")}
    trunk = _inertia(links["trunk"].find("inertial/inertia"))
    assert trunk[0, 2] == pytest.approx(-0.203139)  # valid: untouched
    foot = _inertia(links["lf_foot"].find("inertial/inertia"))  # all 1e-6: singular
    np.testing.assert_allclose(foot, 1e-6 * np.eye(3))


def test_sim_load_config_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_config("no_such_robot")
    bad = tmp_path / "bad.toml"
    src = (robots.CONFIG_DIR / "hyq.toml").read_text()
    bad.write_text("colour = 'red'\n" + src)
    with pytest.raises(ValueError):
        load_config(bad)
    good = tmp_path / "mine.toml"
    good.write_text(src.replace("friction = 0.8", "friction = 0.5"))
    assert load_config(good).friction == 0.5
