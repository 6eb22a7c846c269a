"""Writes a run's policy as ONNX with its interface, and checks it against the PyTorch policy.

:func:`export_run` loads the run's agent (:func:`exo_rl.training.policy.load_policy`), traces
:class:`exo_rl.export.graph.PolicyGraph` to ONNX (the batch axis dynamic), records the
observations of a few episodes the policy walks in its own env, and compares ONNX Runtime's
actions on them with :meth:`~exo_rl.training.policy.TrainedPolicy.policy_action`: the largest
absolute difference goes into the interface (``parity``) and a file that does not match to
:data:`TOLERANCE` is not written. Both files are written through a temporary name and a
rename: a run killed while exporting leaves no half-written file.
"""

from __future__ import annotations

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
from exo_rl.control.baselines import FeedforwardPD, device_reference_velocity, observed_fittings
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.export.graph import PolicyGraph
from exo_rl.export.interface import INPUT, OUTPUT, interface
from exo_rl.export.runtime import OnnxPolicy
from exo_rl.names import N_MOTOR
from exo_rl.training.policy import TrainedPolicy, load_policy
from exo_rl.training.run_folder import TRAINING_FILE, versions

TOLERANCE = 1e-5  # the largest |ONNX - PyTorch| of an action entry that passes
EPISODES, STEPS = 4, 150  # recorded for the parity check: 4 episodes' first 150 steps
ONNX_OPSET = 18


class ExportError(RuntimeError):
    """The exported file does not reproduce the policy."""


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
    """The observations of the first ``steps`` of ``episodes`` the policy walks (seeds 0, 1...)."""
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
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the exporter's deprecation notes, not ours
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
    onnx_log.setLevel(level)
    if program is None:
        raise ExportError(f"{path}: torch.onnx.export returned no program")
    program.save(str(path))


def base_tables(policy: TrainedPolicy, env: ExoAssistEnv) -> dict[str, Any]:
    """A residual policy's base for the wearer of ``env``, as tables a device interpolates.

    What :class:`~exo_rl.control.baselines.LagrangeFeedforward` (and its PD) computes for the
    fitting that wearer's observation shows: ``phase`` (n,) from 0 to 1, ``feedforward_nm``
    (n, 2: hip, knee of the right leg at its phase; the left leg reads it at phase - 0.5),
    ``reference_velocity_rad_s`` (n, 4: motor order, at the right leg's phase), ``kp`` and
    ``kd`` per motor (0 for the feedforward alone), ``fitting`` (stature m, mass kg, stride s).
    """
    base = policy.feedforward
    if base is None:
        raise ValueError("the policy has no residual base")
    obs, _ = env.reset(seed=0)
    fitting = observed_fittings(env.layout, obs[None].astype(np.float64))[0]
    table = base.table_for(fitting)
    kp, kd = (base.kp, base.kd) if isinstance(base, FeedforwardPD) else (np.zeros(N_MOTOR),) * 2
    return {
        "phase": table.phase,
        "feedforward_nm": table.torque_nm,
        "reference_velocity_rad_s": device_reference_velocity(base.env_cfg, fitting),
        "kp_nm_per_rad": kp,
        "kd_nm_s_per_rad": kd,
        "fitting": np.asarray(fitting if fitting is not None else (np.nan,) * 3),
    }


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

    Raises:
        TrainingError: a folder without a run or without that agent (as load_policy).
        ExportError: ONNX Runtime's actions differ from the policy's by more than TOLERANCE.
    """
    run_dir, out = Path(run_dir), Path(out)
    loaded = load_policy(run_dir, which, wearer)
    policy = loaded.policy
    env_cfg = wearer if wearer is not None else loaded.run.env
    env = ExoAssistEnv(env_cfg)
    observations = record_observations(policy, env)
    graph = PolicyGraph.of(policy)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp_onnx = out.with_name(out.name + ".tmp")
    _write_onnx(graph, torch.as_tensor(observations[:1]), tmp_onnx)
    json_path = out.with_suffix(".json")
    steps = json.loads((run_dir / TRAINING_FILE).read_text()).get("steps")
    source: dict[str, Any] = {
        "run": str(run_dir),
        "agent": loaded.which,
        "training_steps": steps,
        "versions": versions(),
    }
    tables = None
    if policy.feedforward is not None and is_fixed(env_cfg):
        tables = base_tables(policy, env)
    base_file = out.with_suffix(".base.npz")
    description = interface(
        loaded.run, env.layout, env.action_motors, out.name, source,
        base_file.name if tables is not None else None,
    )  # fmt: skip
    tmp_json = json_path.with_name(json_path.name + ".tmp")
    description["onnx"] = tmp_onnx.name  # until both are checked and renamed
    tmp_json.write_text(json.dumps(description, indent=2) + "\n")
    try:
        exported = OnnxPolicy(tmp_json).action(observations)
        expected, _ = policy.policy_action(observations, deterministic=True)
        difference = float(np.max(np.abs(exported - expected)))
        if not difference <= TOLERANCE:
            raise ExportError(
                f"{out}: ONNX Runtime's actions differ from the policy's by {difference:.2e} "
                f"(tolerance {TOLERANCE:.0e}) on {len(observations)} recorded observations"
            )
    except BaseException:
        tmp_onnx.unlink(missing_ok=True)
        tmp_json.unlink(missing_ok=True)
        raise
    description["onnx"] = out.name
    description["parity"] = {
        "observations": len(observations),
        "max_abs_difference": difference,
        "tolerance": TOLERANCE,
    }
    tmp_json.write_text(json.dumps(description, indent=2) + "\n")
    if tables is not None:
        tmp_base = base_file.with_name(base_file.name + ".tmp.npz")
        np.savez(tmp_base, **tables)
        os.replace(tmp_base, base_file)
    else:
        base_file.unlink(missing_ok=True)  # an earlier export's, of another policy
    os.replace(tmp_onnx, out)
    os.replace(tmp_json, json_path)
    return Exported(
        out, json_path, difference, len(observations), base_file if tables is not None else None
    )
