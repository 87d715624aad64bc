"""GaussianHmm, the motion model of duet train hmm: a fit in Python writes the command line's
file byte for byte, scores and paths equal duet score's, parameters are read-only arrays, and
long fits can be interrupted."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import duet
from conftest import moving_clip


def fit_like_cli(paths, **options):
    return duet.GaussianHmm.fit([duet.read_motion(p) for p in paths], 3, frame="room", seed=7, **options)


def test_a_python_fit_writes_the_file_duet_train_hmm_writes(tmp_path, clip_files, run_duet):
    args = ["train", "hmm", "--states", "3", "--frame", "room", "--seed", "7"]
    for p in clip_files:
        args += ["--input", p]
    run_duet(*args, "--out", tmp_path / "cli.model")
    fit_like_cli(clip_files).save(tmp_path / "py.model")
    assert (tmp_path / "py.model").read_bytes() == (tmp_path / "cli.model").read_bytes()


def test_the_default_body_frame_fit_equals_the_cli_too(tmp_path, clip_files, run_duet):
    run_duet("train", "hmm", "--states", "4", "--input", clip_files[0], "--input", clip_files[2],
             "--out", tmp_path / "cli.model")
    clips = [duet.read_motion(clip_files[0]), duet.read_motion(clip_files[2])]
    model = duet.GaussianHmm.fit(clips, 4)
    assert model.frame == "body"
    model.save(tmp_path / "py.model")
    assert (tmp_path / "py.model").read_bytes() == (tmp_path / "cli.model").read_bytes()


def test_options_change_the_file_like_the_cli_flags(tmp_path, clip_files, run_duet):
    args = ["train", "hmm", "--states", "3", "--frame", "room", "--seed", "7", "--dims", "2",
            "--covariance", "diag", "--iterations", "5"]
    for p in clip_files:
        args += ["--input", p]
    run_duet(*args, "--out", tmp_path / "cli.model")
    fit_like_cli(clip_files, dims=2, covariance="diag", iterations=5).save(tmp_path / "py.model")
    assert (tmp_path / "py.model").read_bytes() == (tmp_path / "cli.model").read_bytes()


def test_score_and_decode_equal_duet_score(tmp_path, clip_files, run_duet):
    model = fit_like_cli(clip_files)
    model.save(tmp_path / "m.model")
    report = run_duet("score", "--model", tmp_path / "m.model", "--input", clip_files[1], "--json",
                      json_output=True)["inputs"][0]
    clip = duet.read_motion(clip_files[1])
    assert model.score(clip) == report["log_likelihood"]
    np.testing.assert_array_equal(model.score(clip, per_frame=True), report["frame_log_likelihood"])
    log_score, states = model.decode(clip)
    assert log_score == report["viterbi"]["log_score"]
    np.testing.assert_array_equal(states, report["viterbi"]["states"])
    # An array of the model's points in order is the same input.
    assert model.score(np.array(clip.positions)) == report["log_likelihood"]


def test_parameters_are_read_only_arrays_of_the_documented_shapes(clip_files):
    model = fit_like_cli(clip_files)
    n, k = model.states, model.dims
    assert (n, model.point_names, model.frame, model.covariance) == (3, moving_clip().point_names, "room", "full")
    assert model.initial.shape == (n,)
    assert model.transition.shape == (n, n)
    np.testing.assert_allclose(model.transition.sum(axis=1), 1.0)
    assert model.means.shape == (n, k)
    assert model.covariances.shape == (n, k, k)
    assert model.pca_basis.shape == (15, k)
    np.testing.assert_allclose(model.pca_basis.T @ model.pca_basis, np.eye(k), atol=1e-12)
    for array in (model.initial, model.transition, model.means, model.pca_mean):
        with pytest.raises(ValueError):
            array[0] = 0.0
    # The projection is U^T (x - mu) of the room-frame poses.
    clip = duet.read_motion(clip_files[0])
    flat = clip.positions.reshape(clip.frames, -1)
    np.testing.assert_allclose(model.project(clip), (flat - model.pca_mean) @ model.pca_basis, atol=1e-9)
    gamma = model.posteriors(clip)
    assert gamma.shape == (clip.frames, n)
    np.testing.assert_allclose(gamma.sum(axis=1), 1.0)
    assert model.training["seed"] == 7 and model.training["inputs"] == clip_files
    assert model.report["iterations"] >= 1


def test_load_reads_the_cli_file(tmp_path, clip_files, run_duet):
    run_duet("train", "hmm", "--states", "3", "--input", clip_files[0], "--frame", "room",
             "--out", tmp_path / "cli.model")
    model = duet.GaussianHmm.load(tmp_path / "cli.model")
    assert model.states == 3
    model.save(tmp_path / "again.model")
    assert (tmp_path / "again.model").read_bytes() == (tmp_path / "cli.model").read_bytes()


def test_a_corrupted_model_file_is_a_parse_error(tmp_path, clip_files):
    fit_like_cli(clip_files[:1]).save(tmp_path / "m.model")
    text = (tmp_path / "m.model").read_text().replace('"states": 3', '"states": 4')
    (tmp_path / "m.model").write_text(text)
    with pytest.raises(duet.ParseError) as caught:
        duet.GaussianHmm.load(tmp_path / "m.model")
    assert caught.value.path == str(tmp_path / "m.model")


def test_bad_arguments_raise_value_errors_naming_them(clip_files):
    clips = [duet.read_motion(p) for p in clip_files]
    with pytest.raises(ValueError, match="states"):
        duet.GaussianHmm.fit(clips, 0, frame="room")
    with pytest.raises(ValueError, match="covariance"):
        duet.GaussianHmm.fit(clips, 3, covariance="spherical")
    with pytest.raises(ValueError, match="clips: no clips"):
        duet.GaussianHmm.fit([], 3)
    with pytest.raises(TypeError, match=r"clips\[0\]: expected a duet.Clip"):
        duet.GaussianHmm.fit([np.zeros((10, 5, 3))], 3)
    positions = np.array(clips[1].positions)
    positions[3, 2, 1] = np.nan
    with pytest.raises(ValueError, match=r"clips\[1\]: frame 3 point 'right_hip' is NaN"):
        duet.GaussianHmm.fit([clips[0], clips[1].with_positions(positions)], 3, frame="room")
    model = fit_like_cli(clip_files[:1])
    with pytest.raises(ValueError, match=r"clip: expected shape \(frames, 5, 3\)"):
        model.score(np.zeros((10, 4, 3)))
    with pytest.raises(TypeError, match="clip: expected an array of floats"):
        model.score(np.zeros((10, 5, 3), dtype=np.int32))
    with pytest.raises(ValueError, match="clip: frame 0 point 'pelvis' is NaN"):
        model.score(np.full((10, 5, 3), np.nan))


def test_progress_is_called_each_iteration_and_its_exception_stops_the_fit(clip_files):
    clips = [duet.read_motion(p) for p in clip_files]
    seen = []
    duet.GaussianHmm.fit(clips, 3, frame="room", iterations=4, tol=0.0,
                         progress=lambda i, total, ll: seen.append((i, total)))
    assert seen == [(0, 4), (1, 4), (2, 4), (3, 4), (4, 4)]

    def stop(i, total, ll):
        if i == 2:
            raise RuntimeError("stopped by the callback")

    with pytest.raises(RuntimeError, match="stopped by the callback"):
        duet.GaussianHmm.fit(clips, 3, frame="room", iterations=50, tol=0.0, progress=stop)


def test_ctrl_c_interrupts_a_long_fit():
    clips = [moving_clip(frames=4000, seed=s) for s in range(4)]
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            duet.GaussianHmm.fit(clips, 20, frame="room", iterations=100000, tol=0.0)
    finally:
        timer.cancel()
    assert time.monotonic() - start < 60.0


def test_the_gil_is_released_while_fitting():
    clips = [moving_clip(frames=3000, seed=s) for s in range(2)]
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.005)

    thread = threading.Thread(target=tick)
    thread.start()
    start = time.monotonic()
    duet.GaussianHmm.fit(clips, 12, frame="room", iterations=30, tol=0.0)
    elapsed = time.monotonic() - start
    stop.set()
    thread.join()
    # A thread blocked on the GIL for the whole fit would tick about once.
    assert elapsed < 0.1 or len(ticks) > 5
