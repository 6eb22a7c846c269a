"""An exported policy run with ONNX Runtime (what a device-side program does, in Python)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np
import onnxruntime as ort
from numpy.typing import NDArray


class OnnxPolicy:
    """``policy.onnx`` with its ``policy.json``, on ONNX Runtime's CPU provider, one thread."""

    def __init__(self, interface_json: Path) -> None:
        """Loads the interface and the ONNX file it names (in the same folder).

        Raises:
            ValueError: an ONNX file whose sha256 is not the one the interface records.
        """
        path = Path(interface_json)
        self.interface: dict[str, Any] = json.loads(path.read_text())
        onnx = path.with_name(self.interface["onnx"])
        model = onnx.read_bytes()
        expected = self.interface.get("onnx_sha256")
        if expected is not None and hashlib.sha256(model).hexdigest() != expected:
            raise ValueError(f"{onnx}: not the file {path.name} was exported with (sha256)")
        options = ort.SessionOptions()
        options.intra_op_num_threads = options.inter_op_num_threads = 1
        self.session = ort.InferenceSession(model, options, ["CPUExecutionProvider"])
        self.input = self.interface["input"]["name"]

    def action(self, observation: NDArray[Any]) -> NDArray[np.float32]:
        """The agent's action for raw observations, (k,) for one or (batch, k)."""
        obs = np.asarray(observation, dtype=np.float32)
        batch = np.atleast_2d(obs)
        (out,) = self.session.run(None, {self.input: batch})
        return np.asarray(out, dtype=np.float32).reshape(*obs.shape[:-1], -1)
