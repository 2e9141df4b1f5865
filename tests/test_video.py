"""A controlled episode filmed by RecordVideo (MoviePy, the ``video`` extra) into an MP4 that
reads back with the env's frame size, a frame per control interval, and motion in it."""

from __future__ import annotations

import imageio
import numpy as np
import pytest

from gym_libration.benchmark.video import record_episode
from gym_libration.suites.scenarios import load_scenarios


@pytest.fixture(scope="module")
def scenario():
    return load_scenarios("standard")[0]  # the paper's worst case, circular


def test_record_episode_writes_a_playable_mp4(tmp_path, scenario):
    path = tmp_path / "sub" / "episode.mp4"
    n = record_episode("tuned-pd", scenario, path, orbits=0.5, fps=30)
    assert n == 60  # half an orbit of 3° intervals
    reader = imageio.get_reader(path)
    assert reader.get_meta_data()["fps"] == 30
    frames = [np.asarray(f, dtype=int) for f in reader.iter_data()]
    reader.close()
    assert {f.shape for f in frames} == {(400, 600, 3)}
    assert abs(len(frames) - n) <= 1
    assert np.abs(frames[0] - frames[-1]).max() > 100  # it moves
    assert list(tmp_path.joinpath("sub").iterdir()) == [path]  # no leftover folder


def test_a_tumble_ends_the_video(tmp_path, scenario):
    steps = record_episode("none", scenario, tmp_path / "t.mp4", orbits=10)
    assert steps < 1200  # uncontrolled, the worst disturbance tumbles the satellite


@pytest.mark.parametrize("kwargs,match", [({"path": "x.gif"}, "path"), ({"orbits": 0}, "orbits"),
                                          ({"orbits": float("nan")}, "orbits"),
                                          ({"fps": 0}, "fps"), ({"fps": 2.5}, "fps")])
def test_bad_arguments_name_the_field(tmp_path, scenario, kwargs, match):
    args = {"path": "x.mp4", **kwargs}
    args["path"] = tmp_path / args["path"]
    with pytest.raises(ValueError, match=match):
        record_episode("none", scenario, **args)
