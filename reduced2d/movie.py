"""Movies of 2D collective runs: the rods as capsules with dark heavy ends, frame by frame.

GIF is written with Pillow and always works; MP4 needs an ffmpeg executable, taken from the
``imageio-ffmpeg`` package if it is installed, otherwise from the ``ffmpeg`` on the PATH.
Frames are read one at a time from the trajectory, so long runs do not fill the memory.
"""
from __future__ import annotations

import os
import shutil
import sys
from io import BytesIO
from pathlib import Path

import matplotlib
from matplotlib.animation import AbstractMovieWriter, FFMpegWriter
from PIL import Image
from tqdm import tqdm
from rods_common.files import refuse_existing

from . import trajectory
from .figures import STYLE, rods_figure, run_title
from .params import ParameterError

FORMATS = (".gif", ".mp4")
#: Colours in the GIF palette, taken from the first frame and shared by all frames.
GIF_COLOURS = 64


class GifWriter(AbstractMovieWriter):
    """GIF writer (Pillow) that keeps each frame as a palette image of one byte per pixel, all
    frames sharing the first frame's palette (no dithering, so still regions do not flicker)."""

    def setup(self, fig, outfile, dpi=None):
        super().setup(fig, outfile, dpi)
        self._frames, self._palette = [], None

    def grab_frame(self, **savefig_kwargs):
        buf = BytesIO()
        self.fig.savefig(buf, **{**savefig_kwargs, "format": "rgba", "dpi": self.dpi})
        rgb = Image.frombuffer("RGBA", self.frame_size, buf.getbuffer(), "raw", "RGBA", 0, 1).convert("RGB")
        if self._palette is None:
            self._palette = rgb.quantize(colors=GIF_COLOURS)
        self._frames.append(rgb.quantize(palette=self._palette, dither=Image.Dither.NONE))

    def finish(self):
        self._frames[0].save(self.outfile, save_all=True, append_images=self._frames[1:],
                             duration=round(1000 / self.fps), loop=0)


def check_movie_options(out_path, every, fps, dpi):
    """Raise ParameterError for an unknown extension, ``every`` not an integer >= 1, or a
    non-positive ``fps`` or ``dpi``."""
    if Path(out_path).suffix.lower() not in FORMATS:
        raise ParameterError(f"out_path must end in one of {', '.join(FORMATS)} (got {str(out_path)!r})")
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ParameterError(f"every must be an integer >= 1 (got {every!r})")
    for name, lo, hi, value in (("--fps", 0.1, 1000.0, fps), ("--dpi", 20.0, 1000.0, dpi)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not lo <= value <= hi:
            raise ParameterError(f"{name} must be a number in [{lo:g}, {hi:g}] (got {value!r})")


def ffmpeg_executable():
    """Path of an ffmpeg executable (imageio-ffmpeg's, else one on the PATH), or None."""
    try:
        import imageio_ffmpeg
        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError):
        return shutil.which("ffmpeg")


def movie_writer(out_path, fps):
    """A matplotlib writer for ``out_path`` (.gif: GifWriter; .mp4: ffmpeg) and the rcParams it
    needs; ParameterError for MP4 without ffmpeg."""
    if Path(out_path).suffix.lower() == ".gif":
        return GifWriter(fps=fps), {}
    exe = ffmpeg_executable()
    if exe is None:
        raise ParameterError(f"{out_path}: MP4 needs ffmpeg; install imageio-ffmpeg "
                             f"(pip install imageio-ffmpeg) or write a .gif")
    return FFMpegWriter(fps=fps, codec="h264"), {"animation.ffmpeg_path": exe}


def partial_path(out_path):
    """Hidden temporary name next to ``out_path`` (same extension) that a movie is written to
    before it is renamed into place."""
    out = Path(out_path)
    return out.with_name(f".{out.stem}.partial{out.suffix}")


def write_movie(trajectory_path, out_path, every=1, fps=20, dpi=100, progress=True, overwrite=False):
    """Write a movie of every ``every``-th frame of a trajectory to ``out_path`` (.gif or .mp4)
    at ``fps`` frames per second and ``dpi``; frames are squares of
    :func:`~reduced2d.figures.snapshot_size` inches (500 x 500 pixels at 100 dpi for R <= 50 d).

    Shows a progress bar on a terminal when ``progress``. Returns the number of frames written.
    Raises ParameterError for bad options or a trajectory without frames, FileExistsError if
    ``out_path`` exists and not ``overwrite``.
    """
    check_movie_options(out_path, every, fps, dpi)
    refuse_existing(out_path, overwrite)
    writer, rc = movie_writer(out_path, fps)
    tmp = partial_path(out_path)
    try:
        with trajectory.Trajectory(trajectory_path) as traj, matplotlib.rc_context({**STYLE, **rc}):
            count = record(traj, writer, tmp, every, dpi, progress)
        os.replace(tmp, out_path)
    finally:
        tmp.unlink(missing_ok=True)
    return count


def record(traj, writer, out_path, every, dpi, progress):
    """Draw frames 0, every, 2 every, ... of the open :class:`~reduced2d.trajectory.Trajectory`
    ``traj`` with ``writer`` into ``out_path``; returns the number of frames."""
    times, positions, angles = traj.times, traj.values("position"), traj.values("angle")
    frames = range(0, traj.frames, every)
    if not frames:
        raise ParameterError(f"{traj.path} has no frames")
    model = traj.model
    fig, artist = rods_figure(positions[0], angles[0], model["radius"], model["aspect_ratio"],
                              run_title(model, (times[0], times[0])))
    fig.canvas.draw()
    fig.set_layout_engine("none")  # keep the axes still while the title changes
    bar = tqdm(frames, unit="frame", disable=not (progress and sys.stderr.isatty()), file=sys.stderr)
    with writer.saving(fig, str(out_path), dpi):
        for k in bar:
            artist.update(positions[k], angles[k])
            fig.axes[0].set_title(run_title(model, (times[k], times[k])))
            writer.grab_frame()
    return len(frames)
