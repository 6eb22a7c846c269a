"""A short video of an episode (offscreen rendering; MP4 through imageio-ffmpeg, or GIF).

``python -m exo_rl.envs.video OUT.mp4 --seconds 5`` records the default config without
exoskeleton torque; :func:`record_video` takes any config and policy.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import imageio.v3 as iio
import numpy as np
from numpy.typing import NDArray

from exo_rl.config.env import EnvConfig
from exo_rl.envs.exo_assist import RENDER_FPS, ExoAssistEnv

Policy = Callable[[NDArray[np.float32]], NDArray[np.float32]]
VIDEO_SUFFIXES = (".mp4", ".gif")
MS_PER_S = 1000.0


def record_video(
    path: str | Path,
    config: EnvConfig | None = None,
    policy: Policy | None = None,
    seconds: float = 5.0,
    seed: int = 0,
    fps: int = RENDER_FPS,
) -> int:
    """Runs one episode and writes its frames as a video.

    Args:
        path: output file, ``.mp4`` or ``.gif``.
        config: environment config (default :class:`EnvConfig`).
        policy: maps an observation to an action; None applies no exoskeleton torque.
        seconds: simulated duration at most, s (the episode may end sooner).
        seed: reset seed.
        fps: frames per second of the video (frames are taken at this rate of simulated time).

    Returns:
        The number of frames written.

    Raises:
        ValueError: on an unsupported file suffix or a non-positive duration.
    """
    out = Path(path)
    if out.suffix.lower() not in VIDEO_SUFFIXES:
        raise ValueError(f"video file must end in {' or '.join(VIDEO_SUFFIXES)}, got {out.name!r}")
    if not seconds > 0.0:
        raise ValueError(f"seconds must be > 0, got {seconds}")
    env = ExoAssistEnv(config, render_mode="rgb_array")
    obs, _ = env.reset(seed=seed)
    # The action space's own generator only gives the shape; the env's stays untouched.
    idle = np.zeros(np.shape(env.action_space.sample()), np.float32)
    frames = [_frame(env)]
    for step in range(1, round(seconds / env.dt) + 1):
        action = idle if policy is None else policy(obs)
        obs, _, terminated, truncated, _ = env.step(action)
        if int(step * env.dt * fps) > len(frames) - 1:
            frames.append(_frame(env))
        if terminated or truncated:
            break
    env.close()
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.suffix.lower() == ".gif":
        iio.imwrite(out, np.stack(frames), duration=MS_PER_S / fps, loop=0)
    else:  # through imageio-ffmpeg (its wheel ships the ffmpeg binary)
        iio.imwrite(out, np.stack(frames), fps=fps, macro_block_size=1)
    return len(frames)


def _frame(env: ExoAssistEnv) -> NDArray[np.uint8]:
    frame = env.render()
    if frame is None:
        raise RuntimeError("the environment rendered no frame")
    return frame


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: records the default config without exoskeleton torque."""
    parser = argparse.ArgumentParser(prog="python -m exo_rl.envs.video", description=__doc__)
    parser.add_argument("out", help="output file (.mp4 or .gif)")
    parser.add_argument("--seconds", type=float, default=5.0, help="simulated seconds")
    parser.add_argument("--mode", choices=("suspended", "treadmill", "overground"), default=None)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    config = EnvConfig() if args.mode is None else EnvConfig(support={"mode": args.mode})
    try:
        n = record_video(args.out, config, seconds=args.seconds, seed=args.seed)
    except (OSError, ValueError, RuntimeError) as exc:
        print(f"python -m exo_rl.envs.video: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {n} frames to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
