"""duet.track against duet track: the same silhouettes, camera, model and seed give the same
poses, with a given start and with the start found from the first frames; a progress callback
sees every frame."""

import json

import numpy as np
import pytest

import duet
from conftest import require_data


def look_at_camera(path, width, height, focal_px, centre, target):
    """A pinhole camera file at `centre` looking at `target` (mm), OpenCV axes (x right, y down,
    z forward), written in duet's camera JSON."""
    centre, target = np.asarray(centre, float), np.asarray(target, float)
    forward = (target - centre) / np.linalg.norm(target - centre)
    right = np.cross(forward, [0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    rotation = np.stack([right, down, forward])
    camera = {
        "width": width,
        "height": height,
        "K": [focal_px, 0.0, 0.5 * (width - 1), 0.0, focal_px, 0.5 * (height - 1), 0.0, 0.0, 1.0],
        "dist": [0.0] * 5,
        "R": rotation.reshape(-1).tolist(),
        "t": (-rotation @ centre).tolist(),
    }
    path.write_text(json.dumps(camera))


def test_track_equals_duet_track(tmp_path, run_duet):
    bvh = require_data("cmu/18_01.bvh")
    clips = [duet.read_motion(require_data(n), "cmu").slice(1).resample(30.0)
             for n in ("cmu/18_01.bvh", "cmu/19_01.bvh")]
    model = duet.GaussianHmm.fit(clips, 8, iterations=20)
    model.save(tmp_path / "model.json")
    look_at_camera(tmp_path / "cam.json", 320, 240, 300.0, (2830.0, 1500.0, 2830.0), (0.0, 900.0, 0.0))
    run_duet("synth", "--motion", bvh, "--unit", "cmu", "--drop-first", "1", "--camera",
             tmp_path / "cam.json", "--place", "0,0,0", "--frames", "8", "--out", tmp_path / "synth")
    silhouettes = tmp_path / "synth" / "silhouettes"
    run_duet("track", "--silhouettes", silhouettes, "--camera", tmp_path / "cam.json", "--model",
             tmp_path / "model.json", "--layers", "4", "--particles", "64", "--seed", "2",
             "--init", "0,0,0", "--out", tmp_path / "a.csv")
    seen = []
    # The model as duet track reads it: from its file.
    loaded = duet.GaussianHmm.load(tmp_path / "model.json")
    points, vertices = duet.track(silhouettes, tmp_path / "cam.json", loaded, silhouettes=True,
                                  layers=4, particles=64, seed=2, init=(0.0, 0.0, 0.0),
                                  vertices=True, progress=lambda done, total: seen.append(done))
    assert seen == list(range(1, 9))
    assert points.point_names == model.point_names and points.frames == 8
    duet.write_motion(tmp_path / "py.points.csv", points)
    duet.write_motion(tmp_path / "py.csv", vertices)
    assert (tmp_path / "py.points.csv").read_bytes() == (tmp_path / "a.points.csv").read_bytes()
    assert (tmp_path / "py.csv").read_bytes() == (tmp_path / "a.csv").read_bytes()
    # A model file works as well as the object.
    again = duet.track(silhouettes, tmp_path / "cam.json", tmp_path / "model.json",
                       silhouettes=True, layers=4, particles=64, seed=2, init=(0.0, 0.0, 0.0),
                       max_frames=3)
    np.testing.assert_array_equal(again.positions, points.positions[:3])
    # Without init both find the start from the first frames (the same library call).
    run_duet("track", "--silhouettes", silhouettes, "--camera", tmp_path / "cam.json", "--model",
             tmp_path / "model.json", "--layers", "4", "--particles", "64", "--seed", "2",
             "--out", tmp_path / "auto.csv")
    found = duet.track(silhouettes, tmp_path / "cam.json", loaded, silhouettes=True, layers=4,
                       particles=64, seed=2)
    duet.write_motion(tmp_path / "py_auto.points.csv", found)
    assert (tmp_path / "py_auto.points.csv").read_bytes() == \
        (tmp_path / "auto.points.csv").read_bytes()


def test_track_rejects_bad_options_and_files(tmp_path):
    with pytest.raises(ValueError, match="method"):
        duet.track(tmp_path, tmp_path / "cam.json", tmp_path / "m.json", method="magic")
    (tmp_path / "cam.json").write_text("{ not json")
    with pytest.raises(duet.ParseError) as caught:
        duet.track(tmp_path, tmp_path / "cam.json", tmp_path / "m.json")
    assert caught.value.path == str(tmp_path / "cam.json")
    assert caught.value.offset is not None
