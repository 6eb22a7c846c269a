"""What the exoskeleton itself has: its model of the wearer, its sensors, its gait phase.

A device knows the settings a clinician enters (the fitting, :mod:`exo_rl.device.fitting`),
measures what its encoders, IMUs and insoles give (:mod:`exo_rl.device.sensors`) and infers the
gait phase from them (:mod:`exo_rl.device.phase_estimation`); never the simulator's clock, the
wearer's body table or the impairment. Pure numpy above the MuJoCo model's layer: the
environment's sensor observation and the analytic baselines on the estimated phase both use it.
"""
