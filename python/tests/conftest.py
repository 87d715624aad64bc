"""Shared fixtures of the Python tests: the duet executable (for round trips against the command
line), the shared data folder, and small synthetic clips written as files."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import duet

FIXTURES = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data"


def data_dir():
    return pathlib.Path(os.environ.get("DUET_DATA", pathlib.Path(__file__).parents[3] / "shared" / "data"))


def require_data(relative):
    path = data_dir() / relative
    if not path.exists():
        pytest.skip(f"shared data {relative} not found (set DUET_DATA)")
    return path


@pytest.fixture(scope="session")
def duet_binary():
    binary = os.environ.get("DUET_BINARY")
    if not binary or not pathlib.Path(binary).exists():
        pytest.skip("DUET_BINARY (the duet executable) is not set; CTest sets it")
    return binary


@pytest.fixture(scope="session")
def run_duet(duet_binary):
    def run(*args, json_output=False):
        result = subprocess.run([duet_binary, *map(str, args)], capture_output=True, text=True)
        assert result.returncode == 0, f"duet {' '.join(map(str, args))}:\n{result.stderr}"
        return json.loads(result.stdout) if json_output else result.stdout

    return run


POINTS = ["pelvis", "left_hip", "right_hip", "chest", "hand"]


def moving_clip(frames=240, phase=0.0, seed=0, fps=30.0, points=POINTS):
    """A person-like periodic motion: every point circles its own centre at 0.5 Hz, with noise
    (mm). Seeded, so each call with the same arguments gives the same clip."""
    rng = np.random.default_rng(seed)
    t = np.arange(frames) / fps
    positions = np.empty((frames, len(points), 3))
    for p in range(len(points)):
        angle = 2 * np.pi * 0.5 * t + phase + 0.7 * p
        positions[:, p, 0] = 100.0 * p + 80.0 * np.cos(angle)
        positions[:, p, 1] = 900.0 + 150.0 * p + 60.0 * np.sin(angle)
        positions[:, p, 2] = 40.0 * np.sin(2 * angle)
    positions += rng.normal(scale=3.0, size=positions.shape)
    return duet.Clip(positions, points, fps)


@pytest.fixture
def clip_files(tmp_path):
    """Three synthetic clips written as pose CSV files and read back (so they know their path)."""
    paths = []
    for i in range(3):
        path = tmp_path / f"clip_{i}.csv"
        duet.write_motion(path, moving_clip(phase=0.4 * i, seed=i))
        paths.append(str(path))
    return paths


def follower(a, lag=5, offset=(800.0, 0.0, 300.0)):
    """B answers A: A's motion mirrored across x and delayed by `lag` frames, standing `offset`
    away (mm)."""
    positions = np.array(a.positions)
    positions = np.concatenate([np.repeat(positions[:1], lag, axis=0), positions[:-lag]])
    positions[:, :, 0] *= -1.0
    positions += np.asarray(offset)
    return duet.Clip(positions, [f"b_{n}" for n in a.point_names], a.fps)


@pytest.fixture
def pair_files(tmp_path):
    """Three (A, B) pairs as pose CSV files: [(a_path, b_path), ...]."""
    pairs = []
    for i in range(3):
        a = moving_clip(frames=200, phase=0.5 * i, seed=10 + i)
        a_path, b_path = tmp_path / f"a_{i}.csv", tmp_path / f"b_{i}.csv"
        duet.write_motion(a_path, a)
        duet.write_motion(b_path, follower(a))
        pairs.append((str(a_path), str(b_path)))
    return pairs
