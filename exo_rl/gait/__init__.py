"""The reference gait: Fourier series, the paper's and the refit gait, fitting, trial readers.

- :mod:`exo_rl.gait.series`: :class:`~exo_rl.gait.series.FourierSeries`.
- :mod:`exo_rl.gait.reference`: :class:`~exo_rl.gait.reference.GaitReference` and
  :func:`~exo_rl.gait.reference.load_gait` (presets ``"opensim_refit"``, the default, and
  ``"paper"``).
- :mod:`exo_rl.gait.fitting`: least-squares Fourier fits (the paper's Table 4).
- :mod:`exo_rl.gait.storage`: OpenSim ``.mot``/``.sto`` and CSV readers.
- :mod:`exo_rl.gait.events`: heel strikes and toe-offs from a vertical ground reaction.
- :mod:`exo_rl.gait.refit`: the refit of the OpenSim trial; ``python -m exo_rl.gait`` runs it.

Pure numpy: nothing here imports MuJoCo, the environment or another exo_rl package but
:mod:`exo_rl.config`-free helpers of its own.
"""
