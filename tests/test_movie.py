"""reduced2d.movie: frame count, no silent overwrite, clear errors for bad options."""
from types import SimpleNamespace

import numpy as np
import pytest
from PIL import Image

from reduced2d import config, movie, trajectory
from reduced2d.params import ParameterError

FRAMES = 7


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """A trajectory of FRAMES frames of 20 rods turning in place (written without simulating)."""
    path = tmp_path_factory.mktemp("movie") / "short.h5"
    _, _, conf = config.build(model__n_rods=20, model__radius=6.0)
    rng = np.random.default_rng(0)
    pos = rng.uniform(-3.5, 3.5, (20, 2))
    with trajectory.Trajectory.create(path, 20, conf, dt=0.01) as traj:
        write = trajectory.TrajectoryWriter(traj)
        for k in range(FRAMES):
            state = SimpleNamespace(step=100 * k, pos=pos, vel=np.zeros((20, 2)), theta=np.full(20, 0.3 * k),
                                    omega=np.zeros(20))
            write(SimpleNamespace(state=state, run=SimpleNamespace(dt=0.01)))
    return path


@pytest.mark.parametrize("every, frames", [(1, FRAMES), (3, 3), (10, 1)])
def test_gif_has_one_frame_per_selected_step(short_run, tmp_path, every, frames):
    out = tmp_path / "m.gif"
    assert movie.write_movie(short_run, out, every=every, fps=10, dpi=40, progress=False) == frames
    with Image.open(out) as gif:
        assert gif.n_frames == frames
        assert gif.size == (200, 200)
        if frames > 1:
            assert gif.info["duration"] == 100
            first = np.asarray(gif.convert("L"))
            gif.seek(frames - 1)
            last = np.asarray(gif.convert("L"))
            assert np.any(first[50:] != last[50:])   # the rods turned, not only the title
    assert [p.name for p in tmp_path.iterdir()] == ["m.gif"]


def test_refuses_to_overwrite(short_run, tmp_path):
    out = tmp_path / "m.gif"
    out.write_bytes(b"keep")
    with pytest.raises(FileExistsError, match="exists"):
        movie.write_movie(short_run, out, progress=False)
    assert out.read_bytes() == b"keep"
    movie.write_movie(short_run, out, every=4, dpi=30, progress=False, overwrite=True)
    with Image.open(out) as gif:
        assert gif.n_frames == 2


@pytest.mark.parametrize("kwargs, name", [
    ({"every": 0}, "every"), ({"every": 1.5}, "every"), ({"fps": 0}, "fps"), ({"fps": -2.0}, "fps"),
    ({"dpi": 0}, "dpi"), ({"out": "m.avi"}, "out_path"),
])
def test_bad_options_name_the_parameter(short_run, tmp_path, kwargs, name):
    out = tmp_path / kwargs.pop("out", "m.gif")
    with pytest.raises(ValueError, match=name):
        movie.write_movie(short_run, out, progress=False, **kwargs)
    assert not out.exists()


def test_mp4_without_ffmpeg_says_what_to_install(short_run, tmp_path, monkeypatch):
    monkeypatch.setattr(movie, "ffmpeg_executable", lambda: None)
    with pytest.raises(ParameterError, match="imageio-ffmpeg.*gif"):
        movie.write_movie(short_run, tmp_path / "m.mp4", progress=False)


@pytest.mark.skipif(movie.ffmpeg_executable() is None, reason="no ffmpeg (pip install imageio-ffmpeg)")
def test_mp4_is_written_with_ffmpeg(short_run, tmp_path):
    out = tmp_path / "m.mp4"
    assert movie.write_movie(short_run, out, every=2, dpi=40, progress=False) == 4
    assert out.stat().st_size > 1000 and out.read_bytes()[4:8] == b"ftyp"


def test_not_a_trajectory(tmp_path):
    bad = tmp_path / "x.h5"
    bad.write_text("no")
    with pytest.raises(trajectory.NotOurFileError):
        movie.write_movie(bad, tmp_path / "m.gif", progress=False)
    assert [p.name for p in tmp_path.iterdir()] == ["x.h5"]   # no partial movie left
