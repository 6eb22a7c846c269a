"""Pictures of the assist environment: a frame per support mode, and one unassisted episode.

Writes ``docs/figures/env_<mode>.png`` (offscreen MuJoCo render) and
``docs/figures/unassisted_episode.png`` (both legs' hip and knee angles against the reference
over the gait cycle, mean ± SD over the cycles of a 10 s episode without exoskeleton torque,
default config: left leg impaired). Usage: ``MUJOCO_GL=egl python scripts/env_pictures.py``.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from exo_rl.config.env import EnvConfig
from exo_rl.envs.exo_assist import ExoAssistEnv

BINS = 50  # gait-cycle bins of the episode plot
SETTLE_S = 1.0  # the first second is left out (start-up transient)


def render_modes(out: Path) -> None:
    """One frame per support mode, at the same gait phase."""
    for mode in ("suspended", "treadmill", "overground"):
        env = ExoAssistEnv(EnvConfig(support={"mode": mode}), render_mode="rgb_array")
        env.reset(seed=0, options={"phase": 0.2})
        for _ in range(60):
            env.step(np.zeros(env.action_space.shape, np.float32))
        frame = env.render()
        env.close()
        assert frame is not None
        plt.imsave(out / f"env_{mode}.png", frame)


def unassisted_episode(out: Path) -> None:
    """Hip and knee of both legs over the gait cycle, without exoskeleton torque."""
    env = ExoAssistEnv(EnvConfig())
    env.reset(seed=0, options={"phase": 0.0})
    rows = []
    for _ in range(env.cfg.sim.max_episode_steps):
        _, _, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape, np.float32))
        if env._t >= SETTLE_S:
            q, q_ref = (
                env.physics.joint_angles()[:, :2],
                env.wearer_controller.reference(env._t)[0][:, :2],
            )
            rows.append((float(env.gait.phase(env._t)), q.ravel(), q_ref.ravel()))
        if terminated or truncated:
            break
    phase = np.array([r[0] for r in rows])
    q = np.rad2deg(np.array([r[1] for r in rows]))
    ref = np.rad2deg(np.array([r[2] for r in rows]))
    impaired = env.physics.impairment.side
    rms = np.sqrt(np.mean((q - ref) ** 2, axis=0))
    for col, side in enumerate(("left", "right")):
        label = "impaired" if side == impaired else "healthy"
        print(
            f"{side} leg ({label}): RMS error hip {rms[2 * col]:.1f}°, knee {rms[2 * col + 1]:.1f}°"
        )
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True)
    bins = np.minimum((phase * BINS).astype(int), BINS - 1)
    centres = 100.0 * (np.arange(BINS) + 0.5) / BINS
    for col, side in enumerate(("left", "right")):
        for row, joint in enumerate(("hip", "knee")):
            k = 2 * col + row
            mean = np.array([q[bins == b, k].mean() for b in range(BINS)])
            sd = np.array([q[bins == b, k].std() for b in range(BINS)])
            reference = np.array([ref[bins == b, k].mean() for b in range(BINS)])
            ax = axes[row, col]
            ax.plot(centres, reference, "k--", label="reference")
            ax.plot(
                centres, mean, color="tab:red" if side == impaired else "tab:blue", label="wearer"
            )
            ax.fill_between(centres, mean - sd, mean + sd, alpha=0.25, color="0.5")
            label = "impaired" if side == impaired else "healthy"
            ax.set(title=f"{side} {joint} ({label})", ylabel=f"{joint} flexion (°)")
            ax.grid(alpha=0.3)
        axes[1, col].set_xlabel("gait cycle of the right leg (%)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(
        "Unassisted episode (no exoskeleton torque), default config: mean ± SD over cycles"
    )
    fig.tight_layout()
    fig.savefig(out / "unassisted_episode.png", dpi=110)
    plt.close(fig)


def main() -> None:
    """Writes the pictures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/figures", help="output folder")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    unassisted_episode(out)
    render_modes(out)
    print(f"wrote {out}/unassisted_episode.png and {out}/env_<mode>.png")


if __name__ == "__main__":
    main()
