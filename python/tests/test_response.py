"""DualModel, the response model of duet train dual: the same file as the command line, the
same response as duet respond, streaming equal to batch, evaluate_response equal to
duet eval respond --json, and bad inputs naming the argument."""

import numpy as np
import pytest

import duet
from conftest import moving_clip, require_data


def read_pairs(files):
    return [(duet.read_motion(a), duet.read_motion(b)) for a, b in files]


def fit(files, **options):
    return duet.DualModel.fit(read_pairs(files), 4, seed=3, **options)


def test_a_python_fit_writes_the_file_duet_train_dual_writes(tmp_path, pair_files, run_duet):
    args = ["train", "dual", "--states", "4", "--seed", "3"]
    for a, b in pair_files[:2]:
        args += ["--pair", a, b]
    run_duet(*args, "--out", tmp_path / "cli.dual")
    fit(pair_files[:2]).save(tmp_path / "py.dual")
    assert (tmp_path / "py.dual").read_bytes() == (tmp_path / "cli.dual").read_bytes()


def test_the_choice_is_recorded_and_fixed_options_narrow_it(pair_files):
    model = fit(pair_files[:2], frame="room", neighbours=5, lag=0.0)
    chosen = model.selection["chosen"]
    assert chosen.startswith("room/s4/")
    names = [c["candidate"] for c in model.selection["candidates"]]
    assert chosen in names and all(n.startswith("room/s4/") for n in names)
    assert model.response["synthesis"] in ("neighbours", "trellis", "blend")


def test_relative_frame_fit_equals_the_cli_too(tmp_path, pair_files, run_duet):
    args = ["train", "dual", "--states", "4", "--seed", "3", "--frame", "relative", "--dims", "3",
            "--heading-frames", "5", "--covariance", "diag", "--separate-eigenspaces"]
    for a, b in pair_files[:2]:
        args += ["--pair", a, b]
    model = fit(pair_files[:2], frame="relative", dims=3, heading_frames=5, covariance="diag",
                separate_eigenspaces=True)
    run_duet(*args, "--out", tmp_path / "cli.dual")
    model.save(tmp_path / "py.dual")
    assert (tmp_path / "py.dual").read_bytes() == (tmp_path / "cli.dual").read_bytes()


@pytest.mark.parametrize("decoder", ["online", "windowed", "standard"])
def test_respond_equals_duet_respond(tmp_path, pair_files, run_duet, decoder):
    model = fit(pair_files[:2])
    model.save(tmp_path / "m.dual")
    a_path = pair_files[2][0]
    run_duet("respond", "--model", tmp_path / "m.dual", "--input", a_path, "--decoder", decoder,
             "--out", tmp_path / "b.csv")
    cli = duet.read_motion(tmp_path / "b.csv")
    b = model.respond(duet.read_motion(a_path), decoder=decoder)
    assert b.point_names == cli.point_names == model.point_names_b
    assert b.fps == cli.fps
    # Through the CSV file's printed digits.
    written = tmp_path / "py_b.csv"
    duet.write_motion(written, b)
    assert written.read_bytes() == (tmp_path / "b.csv").read_bytes()


@pytest.mark.parametrize(
    "options",
    [
        {"decoder": "online"},
        {"decoder": "windowed", "window": 6},
        {"decoder": "standard"},
        {"decoder": "online", "latency_cap": 2, "smooth": None},
        {"decoder": "windowed", "trellis": "thesis", "causal_smooth": True},
    ],
)
def test_streaming_equals_batch(pair_files, options):
    model = fit(pair_files[:2])
    a = duet.read_motion(pair_files[2][0])
    batch, details = model.respond(a, return_details=True, **options)
    stream = model.stream(**options)
    frames = []
    for pose in a.positions:
        frames += stream.push(pose)
    frames += stream.finish()
    assert [f.frame for f in frames] == list(range(a.frames))
    np.testing.assert_array_equal(np.stack([f.pose for f in frames]), batch.positions)
    np.testing.assert_array_equal([f.state for f in frames], details["states"])
    np.testing.assert_array_equal([f.training_frame for f in frames], details["training_frames"])
    np.testing.assert_array_equal([f.latency_frames for f in frames], details["latency_frames"])
    assert stream.frames_pushed == a.frames


def test_a_flat_pose_vector_streams_like_the_point_array(pair_files):
    model = fit(pair_files[:2])
    a = duet.read_motion(pair_files[2][0])
    one, two = model.stream(decoder="windowed"), model.stream(decoder="windowed")
    for pose in a.positions[:30]:
        x, y = one.push(pose), two.push(pose.reshape(-1))
        assert len(x) == len(y)
        for f, g in zip(x, y):
            np.testing.assert_array_equal(f.pose, g.pose)


def test_bad_inputs_name_the_argument(pair_files):
    model = fit(pair_files[:2])
    stream = model.stream()
    with pytest.raises(ValueError, match=r"frame: expected shape \(5, 3\)"):
        stream.push(np.zeros((4, 3)))
    with pytest.raises(TypeError, match="frame: expected an array of floats"):
        stream.push(np.zeros((5, 3), dtype=np.int64))
    with pytest.raises(ValueError, match="frame: frame 0 has a NaN"):
        stream.push(np.full((5, 3), np.nan))
    with pytest.raises(ValueError, match=r"a: expected shape \(frames, 5, 3\)"):
        model.respond(np.zeros((10, 6, 3)))
    with pytest.raises(ValueError, match="a: frame 2 point 'left_hip' is NaN"):
        positions = np.zeros((10, 5, 3))
        positions[2, 1, 0] = np.nan
        model.respond(positions)
    with pytest.raises(ValueError, match="decoder"):
        model.respond(np.zeros((10, 5, 3)), decoder="psychic")
    with pytest.raises(ValueError, match="window"):
        model.respond(np.zeros((10, 5, 3)), decoder="windowed", window=1)
    with pytest.raises(ValueError, match="states"):
        duet.DualModel.fit(read_pairs(pair_files[:1]), 0)
    with pytest.raises(ValueError, match=r"pairs\[0\]: a pair is \(a, b\)"):
        duet.DualModel.fit([(duet.read_motion(pair_files[0][0]),)], 3)
    with pytest.raises(ValueError, match="pairs: no pairs"):
        duet.DualModel.fit([], 3)


def test_parameters_and_load(tmp_path, pair_files):
    model = fit(pair_files[:2])
    model.save(tmp_path / "m.dual")
    loaded = duet.DualModel.load(tmp_path / "m.dual")
    assert (loaded.states, loaded.dims_a, loaded.dims_b, loaded.frame) == (4, model.dims_a, model.dims_b, "room")
    np.testing.assert_array_equal(loaded.transition, model.transition)
    np.testing.assert_allclose(model.transition.sum(axis=1), 1.0)
    # Both pairs stand the same way round, so each one's turned copy is trained on too.
    assert model.recorded_frames == 400
    assert model.training_b.shape == (800, 15)
    assert not model.initial.flags.writeable
    assert model.point_names_a == moving_clip().point_names
    with pytest.raises(duet.ParseError):
        duet.GaussianHmm.load(tmp_path / "m.dual")  # a dual file is not an hmm file


def test_evaluate_response_equals_duet_eval_respond(pair_files, run_duet):
    (ta, tb), (sa, sb) = pair_files[0], pair_files[2]
    cli = run_duet("eval", "respond", "--train-pair", ta, tb, "--train-pair", *pair_files[1],
                   "--test-pair", sa, sb, "--states", "4", "--seed", "3", "--window", "6",
                   "--json", json_output=True)
    train = read_pairs(pair_files[:2])
    test = [{"name": sa, "a": duet.read_motion(sa), "b": duet.read_motion(sb)}]
    py = duet.evaluate_response(train, test, states=4, seed=3, window=6)
    assert py == cli
    # A fitted model gives the same errors.
    model = duet.DualModel.fit(train, 4, seed=3)
    again = duet.evaluate_response(model, test, window=6)
    assert again["mean_error_mm"] == cli["mean_error_mm"]
    assert again["model"]["training_pairs"] is None


@pytest.mark.filterwarnings("ignore::duet.DuetWarning")
def test_hhi_handshakes_evaluate_as_duet_eval_respond_hhi(run_duet):
    root = require_data("hhi/annotation.txt").parent
    cli = run_duet("eval", "respond", "--lenient", "--hhi", root, "--action", "shaking",
                   "--leave-out-pair", "2", "--states", "8", "--dims", "5", "--json",
                   json_output=True)
    pairs = duet.read_hhi(root, "shaking", lenient=True)
    train = [p for p in pairs if p["pair"] != 2]
    test = [p for p in pairs if p["pair"] == 2]
    result = duet.evaluate_response(train, test, states=8, dims=5)
    assert result == cli
    errors = result["mean_error_mm"]
    assert errors["windowed"] < errors["mean_pose"]
