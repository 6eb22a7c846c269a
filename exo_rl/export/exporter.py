"""Writes a run's policy as ONNX with its interface, and checks it against the PyTorch policy.

:func:`export_run` loads the run's agent (:func:`exo_rl.training.policy.load_policy`), traces
:class:`exo_rl.export.graph.PolicyGraph` to ONNX (the batch axis dynamic), records the
observations of a few episodes the policy walks (in its own env, or the wearer's asked for),
and compares ONNX Runtime's
actions on them with :meth:`~exo_rl.training.policy.TrainedPolicy.policy_action`: the largest
absolute difference goes into the interface (``parity``) and a file that does not match to
:data:`TOLERANCE` is not written. Every file is written through a temporary name; the JSON, which
names the others with their sha256, is renamed last: a run killed while exporting leaves no
half-written file, and a JSON names only files it was checked with.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from numpy.typing import NDArray

from exo_rl.config.draw import is_fixed
from exo_rl.config.env import EnvConfig
from exo_rl.control.baselines import (
    FeedforwardPD,
    LagrangeFeedforward,
    device_reference_velocity,
    observed_fittings,
)
from exo_rl.control.profile import PhaseProfile
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.envs.observations import ObservationLayout
from exo_rl.export.graph import ExportError, PolicyGraph
from exo_rl.export.interface import INPUT, OUTPUT, interface
from exo_rl.export.runtime import OnnxPolicy
from exo_rl.names import MOTORISED_JOINTS, N_MOTOR
from exo_rl.training.policy import TrainedPolicy, load_policy
from exo_rl.training.run_folder import versions

TOLERANCE = 1e-5  # the largest |ONNX - PyTorch| of an action entry that passes
EPISODES, STEPS = 4, 150  # recorded for the parity check: 4 episodes' first 150 steps
ONNX_OPSET = 18
# Phases of a profile base's table: its bumps are narrow (a tenth of a cycle), and linear
# interpolation between 20,000 samples stays within a few 1e-6 of the command.
PROFILE_TABLE_SAMPLES = 20_000


@dataclass(frozen=True)
class Exported:
    """What :func:`export_run` wrote.

    Attributes:
        onnx: the ONNX file.
        interface: its JSON beside it.
        max_abs_difference: the parity check's largest |ONNX - PyTorch| over the recorded
            observations' action entries.
        observations: how many observations it compared.
        tables: the residual base's tables for one wearer, or None.
    """

    onnx: Path
    interface: Path
    max_abs_difference: float
    observations: int
    tables: Path | None = None


def record_observations(
    policy: TrainedPolicy, env: ExoAssistEnv, episodes: int = EPISODES, steps: int = STEPS
) -> NDArray[np.float32]:
    """The observations of the first ``steps`` of ``episodes`` the policy walks in ``env``.

    Seeds 0, 1, ...: the run's env, or the wearer's given to :func:`export_run`.
    """
    out = []
    for seed in range(episodes):
        obs, _ = env.reset(seed=seed)
        for _ in range(steps):
            out.append(obs)
            action, _ = policy.predict(obs, deterministic=True)
            obs, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                break
    return np.asarray(out, dtype=np.float32)


def _write_onnx(graph: PolicyGraph, example: torch.Tensor, path: Path) -> None:
    batch = torch.export.Dim("batch", min=1)
    onnx_log = logging.getLogger("torch.onnx")
    level = onnx_log.level
    onnx_log.setLevel(logging.ERROR)  # its notes on torchvision's operators, which we lack
    try:
        with warnings.catch_warnings():
            for category in (DeprecationWarning, FutureWarning):  # the exporter's own notes
                warnings.simplefilter("ignore", category)
            program = torch.onnx.export(
                graph,
                (example,),
                input_names=[INPUT],
                output_names=[OUTPUT],
                dynamic_shapes=({0: batch},),
                opset_version=ONNX_OPSET,
                dynamo=True,
                verbose=False,
            )
    except Exception as error:  # the exporter's own errors are many kinds
        raise ExportError(f"{path}: the policy could not be traced to ONNX ({error})") from error
    finally:
        onnx_log.setLevel(level)
    if program is None:
        raise ExportError(f"{path}: torch.onnx.export returned no program")
    program.save(str(path))


def base_tables(
    policy: TrainedPolicy, layout: ObservationLayout, obs: NDArray[np.float32]
) -> dict[str, Any]:
    """A residual policy's base for the wearer of ``obs``, as tables a device interpolates.

    What :class:`~exo_rl.control.baselines.LagrangeFeedforward` (and its PD) or
    :class:`~exo_rl.control.profile.PhaseProfile` computes for the fitting the observation
    ``obs`` (of ``layout``) shows: ``phase`` (n,) from 0 to 1, ``feedforward_nm`` (n, 4: each
    motor's torque at the right leg's phase; the profile's on the impaired leg only),
    ``reference_velocity_rad_s`` (n, 4, the same), ``kp`` and ``kd`` per motor (0 without a
    PD: the feedforward alone, the profile), ``fitting`` (stature m, mass kg, stride s).
    """
    base = policy.feedforward
    if base is None:
        raise ValueError("the policy has no residual base")
    fitting = observed_fittings(layout, obs[None].astype(np.float64))[0]
    zeros = np.zeros(N_MOTOR)
    if isinstance(base, PhaseProfile):  # its own definition, on the observation at each phase
        phase = np.linspace(0.0, 1.0, PROFILE_TABLE_SAMPLES + 1)
        at = np.repeat(obs[None].astype(np.float64), phase.size, axis=0)
        at[:, layout.slices["gait_phase_sin_cos"]] = np.stack(
            [np.sin(2.0 * np.pi * phase), np.cos(2.0 * np.pi * phase)], axis=1
        )
        feedforward, velocity = base.commanded_torque_nm(at), np.zeros((phase.size, N_MOTOR))
        kp, kd = zeros, zeros
    else:
        assert isinstance(base, LagrangeFeedforward)
        table = base.table_for(fitting)
        phase, leg = table.phase, table.torque_nm  # the leg's joints at its own phase
        left = np.stack([np.interp((phase - 0.5) % 1.0, phase, leg[:, j]) for j in (0, 1)], 1)
        feedforward = np.concatenate([left, leg], axis=1)
        velocity = device_reference_velocity(base.env_cfg, fitting)
        kp, kd = (base.kp, base.kd) if isinstance(base, FeedforwardPD) else (zeros, zeros)
    return {
        "phase": phase,
        "feedforward_nm": feedforward,
        "reference_velocity_rad_s": velocity,
        "kp_nm_per_rad": kp,
        "kd_nm_s_per_rad": kd,
        "fitting": np.asarray(fitting if fitting is not None else (np.nan,) * 3),
    }


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _pd_gains(policy: TrainedPolicy) -> dict[str, float] | None:
    """The residual base's PD gains as the policy runs them (None: no PD in its base)."""
    base = policy.feedforward
    if not isinstance(base, FeedforwardPD):
        return None
    gains: dict[str, float] = {}
    for j, joint in enumerate(MOTORISED_JOINTS):  # the left leg's: both legs share them
        gains[f"{joint}_kp_nm_per_rad"] = float(base.kp[j])
        gains[f"{joint}_kd_nm_s_per_rad"] = float(base.kd[j])
    return gains


def export_run(
    run_dir: Path, out: Path, which: str = "best", wearer: EnvConfig | None = None
) -> Exported:
    """Exports the policy of ``run_dir`` to ``out`` (ONNX) and ``out`` with ``.json``.

    Args:
        run_dir: the trained run.
        out: the ONNX file to write; the interface goes beside it (``.json``), and for a
            residual policy the base's tables for one wearer (``.base.npz``, see
            :func:`base_tables`).
        which: the agent (as :func:`exo_rl.training.policy.load_policy`).
        wearer: the env whose wearer the base's tables are for and whose episodes the parity
            check records (default: the run's own env; a run that draws its wearers has no
            tables without one).

    Every file is first written to a temporary name; the JSON, which names the others and
    their sha256, is renamed last, and any failure removes every temporary file.

    Raises:
        TrainingError: a folder without a run or without that agent (as load_policy).
        ExportError: ONNX Runtime's actions differ from the policy's by more than TOLERANCE,
            or the policy cannot be traced.
    """
    run_dir, out = Path(run_dir), Path(out)
    loaded = load_policy(run_dir, which, wearer)
    policy = loaded.policy
    env_cfg = wearer if wearer is not None else loaded.run.env
    env = ExoAssistEnv(env_cfg)
    observations = record_observations(policy, env)
    has_tables = policy.feedforward is not None and is_fixed(env_cfg)
    tables = base_tables(policy, env.layout, observations[0]) if has_tables else None
    json_path, base_file = out.with_suffix(".json"), out.with_suffix(".base.npz")
    temporary = {path: path.with_name(path.name + ".tmp") for path in (out, json_path, base_file)}
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        _write_onnx(PolicyGraph.of(policy), torch.as_tensor(observations[:1]), temporary[out])
        if tables is not None:
            with temporary[base_file].open("wb") as stream:
                np.savez(stream, **tables)
        source: dict[str, Any] = {
            "run": str(run_dir),
            "agent": loaded.which,
            "agent_steps": int(policy.agent.num_timesteps),
            "versions": versions(),
        }
        description = interface(
            loaded.run, env_cfg, env.layout, env.action_motors, source,
            pd_gains=_pd_gains(policy), tables=base_file.name if tables is not None else None,
        )  # fmt: skip
        description["onnx"] = temporary[out].name  # for the check, then the final name
        temporary[json_path].write_text(json.dumps(description, indent=2) + "\n")
        exported = OnnxPolicy(temporary[json_path]).action(observations)
        expected, _ = policy.policy_action(observations, deterministic=True)
        difference = float(np.max(np.abs(exported - expected)))
        if not difference <= TOLERANCE:
            raise ExportError(
                f"{out}: ONNX Runtime's actions differ from the policy's by {difference:.2e} "
                f"(tolerance {TOLERANCE:.0e}) on {len(observations)} recorded observations"
            )
        description["onnx"] = out.name
        description["onnx_sha256"] = _sha256(temporary[out])
        if tables is not None:
            description["residual"]["tables_sha256"] = _sha256(temporary[base_file])
        description["parity"] = {
            "observations": len(observations),
            "max_abs_difference": difference,
            "tolerance": TOLERANCE,
        }
        temporary[json_path].write_text(json.dumps(description, indent=2) + "\n")
        os.replace(temporary[out], out)
        if tables is not None:
            os.replace(temporary[base_file], base_file)
        os.replace(temporary[json_path], json_path)  # last: it names the files above
    except BaseException:
        for path in temporary.values():
            path.unlink(missing_ok=True)
        raise
    if tables is None:
        base_file.unlink(missing_ok=True)  # an earlier export's, of another policy
    return Exported(
        out, json_path, difference, len(observations), base_file if tables is not None else None
    )
