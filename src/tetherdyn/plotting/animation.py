"""Animation of a run (``tetherdyn plot --animate``): the tether over time as a GIF or an MP4.

Each frame draws the tether in the x-z plane at true scale (equal axes) beside its x and y
deflections from t = 0 in metres, so the small motion of a long tether is visible without an
exaggeration. Frames are rendered with matplotlib (Agg) and written by imageio: a GIF through
Pillow, an MP4 through the ffmpeg binary of the ``imageio-ffmpeg`` package when installed.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from tetherdyn.plotting.common import new_figure, position_floor, readable

MAX_FRAMES = 120
FPS = 12


def _limits(values: np.ndarray, floor: float) -> tuple[float, float]:
    lo, hi = float(np.min(values)), float(np.max(values))
    pad = max(0.05 * (hi - lo), 0.5 * max(floor - (hi - lo), 0.0))
    return lo - pad, hi + pad


def _frames(ds, max_frames: int):
    """RGB frames (uint8 arrays) of the run, at most ``max_frames`` evenly spaced."""
    t = ds["time"].values
    idx = np.unique(np.round(np.linspace(0, t.size - 1, min(max_frames, t.size))).astype(int))
    r = ds["position"].values
    d = r[idx] - r[0]
    km = float(np.ptp(r[0, :, 2])) > 5e3
    f, unit = (1e-3, "km") if km else (1.0, "m")
    floor = position_floor(ds)
    xlim = _limits(r[idx, :, 0] * f, 0.0)
    zlim = _limits(r[idx, :, 2] * f, 0.0)
    dlim = _limits(d[:, :, :2], floor)
    name = ds.attrs.get("scenario_name", "")
    for k, i in enumerate(idx):
        fig, (ax, ad) = new_figure(2, name, f"t = {t[i]:.0f} s", height=6.0, ncols=True)
        ax.plot(r[i, :, 0] * f, r[i, :, 2] * f, "-", color="C0", lw=2)
        ax.plot(r[i, -1, 0] * f, r[i, -1, 2] * f, "o", color="C3", ms=9, clip_on=False)
        ax.set_xlim(*xlim)
        ax.set_ylim(*zlim)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel(f"x downwind [{unit}] (true scale)")
        ax.set_ylabel(f"z [{unit}]")
        ad.plot(d[k, :, 0], r[i, :, 2] * f, color="C0", label="x")
        ad.plot(d[k, :, 1], r[i, :, 2] * f, "--", color="C1", label="y")
        ad.set_xlim(*dlim)
        ad.set_xlabel("deflection from t = 0 [m]")
        ad.legend(loc="upper right")
        readable(ax)
        readable(ad)
        fig.canvas.draw()
        yield np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def animation_path(path) -> Path:
    """``path`` as a Path when it can be written: ValueError for a suffix other than .gif or
    .mp4, or for .mp4 without imageio-ffmpeg."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"--animate {str(path)!r}: the file must end in .gif or .mp4")
    if suffix == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401, PLC0415
        except ImportError:
            raise ValueError(f"--animate {str(path)!r}: an .mp4 needs the imageio-ffmpeg "
                             "package (pip install imageio-ffmpeg); or write a .gif") from None
    return path


def animate_run(ds, path, max_frames: int = MAX_FRAMES, fps: int = FPS) -> Path:
    """Write the animation of results dataset ``ds`` to ``path`` (see :func:`animation_path`);
    returns it."""
    import imageio.v3 as iio  # noqa: PLC0415 (imageio: the optional plot extra)

    path = animation_path(path)
    suffix = path.suffix.lower()
    frames = np.stack(list(_frames(ds, max_frames)))
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.stem + ".part" + path.suffix)
    try:
        if suffix == ".gif":
            iio.imwrite(tmp, frames, extension=".gif", duration=1000.0 / fps, loop=0)
        else:
            iio.imwrite(tmp, frames, extension=".mp4", fps=fps)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
