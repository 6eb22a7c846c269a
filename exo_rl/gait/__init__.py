"""The reference gait: Fourier series, the paper's and the refit gait, fitting, trial readers.

- :mod:`exo_rl.gait.series`: :class:`~exo_rl.gait.series.FourierSeries`.
- :mod:`exo_rl.gait.reference`: :class:`~exo_rl.gait.reference.GaitReference` and
  :func:`~exo_rl.gait.reference.load_gait` (presets ``"opensim_refit"``, the default, and
  ``"paper"``).
- :mod:`exo_rl.gait.fitting`: the fits of the paper's Table 4 and their statistics, solved by
  :mod:`exo_rl.gait.fourier_fit` (Fourier, one shared ω) and :mod:`exo_rl.gait.nonlinear_fit`
  (Gaussian and sine sums).
- :mod:`exo_rl.gait.table4`: the paper's Table 4 refitted to a trial.
- :mod:`exo_rl.gait.storage`: OpenSim ``.mot``/``.sto`` and CSV readers, OpenSim's coordinate
  signs.
- :mod:`exo_rl.gait.events`: heel strikes and toe-offs from a vertical ground reaction.
- :mod:`exo_rl.gait.refit`: the refit of the OpenSim trial; ``python -m exo_rl.gait`` runs it.

Pure numpy (and scipy for the fits); the modules import only :mod:`exo_rl.names` of exo_rl (the
command line, ``__main__``, also the evaluation's table writer).
"""
