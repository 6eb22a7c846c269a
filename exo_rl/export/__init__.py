"""A trained policy exported to run without Python: ONNX and a JSON of its interface.

``python -m exo_rl.export RUN --out policy.onnx`` writes

- ``policy.onnx``: raw observation (float32, ``(batch, n)``) to the agent's action (float32,
  ``(batch, k)``, in [-1, 1]: a fraction of each motor's peak torque). Everything between is
  folded into the graph (:mod:`exo_rl.export.graph`): the mirrored view, the observation's
  normalisation with the run's frozen statistics, the actor network, the clip and the legs
  swapped back. It is :meth:`exo_rl.training.policy.TrainedPolicy.policy_action`, checked
  against it on recorded observations when written;
- ``policy.json`` beside it (:mod:`exo_rl.export.interface`): the input's layout (each part's
  slice and units), the output's motors, peaks and design limits, the control period, and for
  a residual policy its base, which stays on the device's side: the command sent to the motors
  is ``clip(authority · action + base(observation), -1, 1)`` × peak.

:mod:`exo_rl.export.runtime` runs the file with ONNX Runtime.
"""
