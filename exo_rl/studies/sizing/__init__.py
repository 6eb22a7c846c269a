"""Motor sizing over the wearers the exoskeleton fits (``python -m exo_rl.studies.sizing``).

:mod:`exo_rl.studies.sizing.compute` walks the grid (:mod:`exo_rl.studies.loaded`) and splits
each joint's torque between the wearer and the exoskeleton; :mod:`exo_rl.studies.sizing.report`
writes the CSV, the Markdown and the figures.
"""
