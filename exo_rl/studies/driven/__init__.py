"""The paper's Adams runs in MuJoCo: the legs made to follow the gait, the torque it takes measured.

Ning et al. 2025 drive the joints of their Adams model along the OpenSim angle curves
("joint motions") and read off the torque each motion needs (section 3.2). exo_rl does the same
with the MuJoCo model of :mod:`exo_rl.sim.builder`:

- :mod:`exo_rl.studies.driven.model`: the driven model
  (:class:`~exo_rl.studies.driven.model.DriveSettings`,
  :func:`~exo_rl.studies.driven.model.build_driven_model`).
- :mod:`exo_rl.studies.driven.run`: running it (:class:`~exo_rl.studies.driven.run.DrivenCase`,
  :class:`~exo_rl.studies.driven.run.DrivenRun`, :func:`~exo_rl.studies.driven.run.drive_many`)
  and the exact torque along the reference
  (:func:`~exo_rl.studies.driven.run.inverse_along_reference`).

The method:

* **The drive.** The wearer's position servos become stiff joint drives, a PD law
  ``τ = k_p (q_ref - q) + k_v (q̇_ref - q̇)`` (``DriveSettings``), run inside MuJoCo at every
  physics step with no torque limit and with the joint stops off (they are the device's safety,
  not part of a prescribed motion). The torque a joint needs is the drive's force. A motion
  constraint in Adams is the limit of infinite stiffness; at finite stiffness the joint lags the
  reference (``DrivenRun.tracking_error_deg``), and the torque error falls as 1/k_p.
  Measured on the unloaded run of the paper's wearer (``tests/studies/test_driven.py``): lag
  under 0.004°, torque within 0.02 N·m RMS and 0.06 N·m at worst of the exact torque from 0.3 s
  on. The drive starts on the reference at rest in its error, so it needs a few milliseconds to
  build the torque: a start-up spike (33 N·m at t = 0 on the published curves, like the
  paper's own spike at the start) that falls under 1 N·m within 50 ms.
* **The exact torque.** Where the reference prescribes every coordinate (a suspended pelvis,
  locked ankles: the unloaded run), MuJoCo's inverse dynamics (``mj_inverse``) along the
  reference gives the torque with no drive in the loop (``inverse_along_reference``); it
  equals :func:`exo_rl.robot.dynamics.inverse_dynamics` of the same links to 1e-13 N·m.
* **The controls are open loop** (the PD law is the actuator's own), so every run is one call of
  MuJoCo's multithreaded :func:`mujoco.rollout.rollout`, and many runs share one call.
* **The ankle** is passive (the exoskeleton's spring-damper, :class:`exo_rl.config.env.AnkleConfig`)
  as in the paper's device, locked at neutral by a stiff drive (the two-link model's rigid
  shank + foot), or driven along the gait's ankle curve. The wearer's own muscles are off: a
  driven joint's torque is the whole torque the motion needs, wearer's and exoskeleton's.
* **The load** is the wearer with the exoskeleton (the loaded run), or the exoskeleton's links
  alone (the unloaded run, the paper's Fig. 12), and ``DriveSettings.fixed_side`` holds one
  leg at its neutral pose (the paper's unloaded run fixes the left leg).

Times are on the gait's clock: seconds since the right heel strike of the reference.

**Known limit: loaded walking.** Driving both legs of the floating model (pelvis free, feet on the
floor) is kinematically over-constrained in double support: the two legs' prescribed angles put the
pelvis in two places, and a stiff drive against a stiff foot-floor contact turns the mismatch into
forces that do not converge as the drive stiffens. Measured (v0's contact, one 5 ms time constant
for heel and toes) for the paper's wearer overground along the refit gait, the ankle following the
gait (damping 200 N·m·s/rad, 2.5 s from left heel strike): right stance hip -361..411, -526..671 and
-1832..2273 N·m and swing peaks 113, 261 and 1003 N·m at 3·10⁴, 10⁵ and 10⁶ N·m/rad, against the
free leg's 57 N·m; with a passive ankle the model hops (pelvis up to 1.4-1.7 m). Loaded runs
therefore need a compliant method; this package's loaded runs are for study, not for sizing.
"""
