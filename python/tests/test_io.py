"""Clips, motion files and errors: arrays in and out, round trips with the command line's files,
and bad arrays or files raising errors that name the argument or the place."""

import numpy as np
import pytest

import duet
from conftest import FIXTURES, moving_clip, require_data


def test_clip_holds_the_array_with_names_and_rate():
    positions = np.arange(2 * 3 * 3, dtype=np.float64).reshape(2, 3, 3)
    clip = duet.Clip(positions, ["a", "b", "c"], fps=25.0)
    assert (clip.frames, clip.points, clip.fps, len(clip)) == (2, 3, 25.0, 2)
    assert clip.point_names == ["a", "b", "c"]
    np.testing.assert_array_equal(clip.positions, positions)
    assert clip.positions.shape == (2, 3, 3)
    assert clip.duration_s == pytest.approx(2 / 25.0)


def test_positions_are_a_read_only_view():
    clip = moving_clip(frames=10)
    view = clip.positions
    assert not view.flags.writeable
    with pytest.raises(ValueError):
        view[0, 0, 0] = 1.0
    changed = clip.with_positions(view + 1.0)
    np.testing.assert_array_equal(changed.positions, view + 1.0)


def test_default_point_names():
    assert duet.Clip(np.zeros((1, 2, 3))).point_names == ["p0", "p1"]


@pytest.mark.parametrize(
    "positions, error, words",
    [
        (np.zeros((4, 6)), ValueError, ["positions", "dimensions"]),
        (np.zeros((4, 2, 2)), ValueError, ["positions", "(frames, points, 3)"]),
        (np.zeros((4, 2, 3), dtype=np.int64), TypeError, ["positions", "int64"]),
        (np.zeros((4, 2, 3), dtype=object), TypeError, ["positions", "object"]),
    ],
)
def test_bad_positions_name_the_argument(positions, error, words):
    with pytest.raises(error) as caught:
        duet.Clip(positions, ["a", "b"])
    for word in words:
        assert word in str(caught.value)


def test_point_names_must_match_the_points():
    with pytest.raises(ValueError, match="point_names: 1 names for 2 points"):
        duet.Clip(np.zeros((1, 2, 3)), ["a"])
    with pytest.raises(ValueError, match="fps"):
        duet.Clip(np.zeros((1, 2, 3)), ["a", "b"], fps=0.0)
    with pytest.raises(ValueError):
        duet.Clip(np.zeros((1, 2, 3)), ["a", "a"])


def test_write_then_read_gives_the_same_clip(tmp_path):
    clip = moving_clip(frames=50)
    for name in ["clip.csv", "clip.trc"]:
        duet.write_motion(tmp_path / name, clip)
        back = duet.read_motion(tmp_path / name)
        assert back.point_names == clip.point_names
        assert back.fps == clip.fps
        assert back.source == str(tmp_path / name)
        np.testing.assert_allclose(back.positions, clip.positions, rtol=0, atol=1e-6)


def test_a_file_the_cli_converted_reads_as_the_module_wrote_it(tmp_path, run_duet):
    clip = moving_clip(frames=40)
    duet.write_motion(tmp_path / "in.csv", clip)
    run_duet("convert", tmp_path / "in.csv", tmp_path / "out.trc")
    back = duet.read_motion(tmp_path / "out.trc")
    assert back.point_names == clip.point_names
    np.testing.assert_allclose(back.positions, clip.positions, rtol=0, atol=1e-6)


def test_gaps_stay_nan_until_filled():
    positions = np.array(moving_clip(frames=20).positions)
    positions[5:8, 1, :] = np.nan
    clip = duet.Clip(positions, moving_clip().point_names)
    assert clip.missing == 3
    filled = clip.fill_gaps()
    assert filled.missing == 0
    # Linear interpolation between frames 4 and 8 of point 1.
    np.testing.assert_allclose(filled.positions[6, 1], 0.5 * (positions[4, 1] + positions[8, 1]))


def test_slice_resample_select():
    clip = moving_clip(frames=60)
    assert clip.slice(10, 20).frames == 20
    np.testing.assert_array_equal(clip.slice(10).positions, clip.positions[10:])
    assert clip.resample(15.0).frames == 30
    picked = clip.select(["hand", "pelvis"])
    assert picked.point_names == ["hand", "pelvis"]
    np.testing.assert_array_equal(picked.positions[:, 0], clip.positions[:, 4])
    with pytest.raises(ValueError, match="no point 'elbow'"):
        clip.select(["elbow"])


def test_a_malformed_file_is_a_parse_error_with_its_place():
    path = FIXTURES / "bad" / "csv" / "non_numeric.csv"
    with pytest.raises(duet.ParseError) as caught:
        duet.read_motion(path)
    error = caught.value
    assert error.path == str(path)
    assert isinstance(error.line, int) and error.line >= 2
    assert error.offset is None
    assert isinstance(error, ValueError) and isinstance(error, duet.Error)
    assert str(path) in str(error)


def test_a_missing_file_is_an_os_error(tmp_path):
    with pytest.raises(OSError):
        duet.read_motion(tmp_path / "absent.csv")


def test_a_bad_unit_is_a_value_error():
    with pytest.raises(ValueError, match="furlong"):
        duet.read_motion(FIXTURES / "csv" / "two_points_30fps.csv", unit="furlong")


@pytest.mark.filterwarnings("ignore::duet.DuetWarning")
def test_read_hhi_gives_prepared_pairs():
    root = require_data("hhi/annotation.txt").parent
    pairs = duet.read_hhi(root, "shaking", people=[1])
    assert [p["name"] for p in pairs] == ["shaking/pair_1_rec_0", "shaking/pair_1_rec_1"]
    for p in pairs:
        a, b = p["a"], p["b"]
        assert a.frames == b.frames and a.fps == b.fps == 30.0
        assert a.missing == 0 and b.missing == 0
        assert a.points == 8
