"""The wearer's body and what it wears (pure numpy, below the robot and the simulator).

- :mod:`exo_rl.body.anthropometry`: stature, mass and sex scaled to leg segments by a table.
- :mod:`exo_rl.body.exo`: the exoskeleton's links and its adjustable ranges (paper Table 1).
- :mod:`exo_rl.body.planar`: rigid bodies in the sagittal plane and their composition.
- :mod:`exo_rl.body.impairment`: the impaired leg's values, drawn per episode.
"""
