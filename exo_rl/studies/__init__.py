"""Studies beside the environment, built on the model, the env and the evaluation.

- :mod:`exo_rl.studies.driven`: the paper's Adams runs in MuJoCo (stiff joint drives).
- :mod:`exo_rl.studies.walking`: the environment's wearer walking, recorded every physics step.
- :mod:`exo_rl.studies.loaded`: the loaded legs' torques by inverse dynamics with a ground
  reaction.
- :mod:`exo_rl.studies.paper`: the paper analysis (``python -m exo_rl.studies.paper``).
- :mod:`exo_rl.studies.clearance`: the reference gait's toe clearance on each body
  (``python -m exo_rl.studies.clearance``).
- :mod:`exo_rl.studies.sizing`: motor sizing over the wearers (``python -m exo_rl.studies.sizing``).
"""
