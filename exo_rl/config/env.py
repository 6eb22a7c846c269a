"""The typed configuration of exo_rl: one frozen, validated object per run.

Every section is a pydantic model with ``extra="forbid"`` (unknown keys are errors) and
``frozen=True``; values are coerced to their declared types and checked at construction, so an
environment never starts from a bad configuration. No number may be infinite or NaN, and every
physical quantity has a range that means something physically (a body a person could have, a
step MuJoCo can take, a size a machine can allocate); the rules that need the body's or the
model's numbers (the wearer fits the exoskeleton, the timestep holds the model) are checked
where those numbers are computed (:mod:`exo_rl.sim.checks`). Units are in the key names
(``_m``, ``_kg``, ``_s``, ``_nm``, ``_deg``); degrees appear only here, at the edge, and the
``*_rad`` properties give radians to the code below. The YAML loader (:mod:`exo_rl.config.loader`)
builds these same objects.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import AfterValidator, Field, model_validator

from exo_rl.config.exo import AnkleConfig, ExoConfig
from exo_rl.config.impairment import ImpairmentConfig
from exo_rl.config.reward import RewardConfig
from exo_rl.config.section import (
    Drawn,
    Section,
    drawn_bounds,
    whole_multiple,
    within,
)
from exo_rl.config.sensors import SensorConfig
from exo_rl.config.versions import LATEST_VERSION, VERSION_DEFAULTS, VERSION_FIXED, EnvVersion

# Plausible adult statures and body masses (the wearer models scale to these; WearerBody checks).
HEIGHT_RANGE_M = (1.2, 2.2)
MASS_RANGE_KG = (30.0, 200.0)


Sex = Literal["male", "female"]
Table = Literal["de_leva_1996", "winter_2009", "opensim_gait2354"]
SupportMode = Literal["suspended", "treadmill", "overground"]
# Body-mass indices a drawn body may have, kg/m² (WHO's classes run from under 16 to over 40).
BMI_RANGE_KG_M2 = (12.0, 60.0)
# Drawn quantities (a fixed value or a range) and the values every draw must lie in.
StatureM = Annotated[Drawn, AfterValidator(within(*HEIGHT_RANGE_M))]
MassKg = Annotated[Drawn, AfterValidator(within(*MASS_RANGE_KG))]
BmiKgM2 = Annotated[Drawn, AfterValidator(within(*BMI_RANGE_KG_M2))]
Fraction = Annotated[Drawn, AfterValidator(within(0.0, 1.0))]
StrideS = Annotated[Drawn, AfterValidator(within(0.5, 3.0))]
# A segment's length over its table's at the wearer's stature: people of one stature differ in
# proportions (the three tables' thighs span 0.220-0.245 of stature at one stature).
LENGTH_SCALE_RANGE = (0.8, 1.2)
LengthScale = Annotated[Drawn, AfterValidator(within(*LENGTH_SCALE_RANGE))]


def _check_choices(name: str, value: object) -> None:
    if isinstance(value, tuple) and (not value or len(set(value)) != len(value)):
        raise ValueError(f"{name}: a list of choices must be non-empty and distinct, got {value}")


class WearerConfig(Section):
    """The wearer's body (:func:`exo_rl.body.anthropometry.wearer_body` scales its segments).

    Each key: a fixed value, a range [lo, hi] or a list of choices, drawn per episode
    (:mod:`exo_rl.config.draw`). The mass is given (``mass_kg``) or by the body-mass index
    (``bmi_kg_m2``: mass = BMI × stature²), not both.
    """

    height_m: StatureM = Field(1.70, description="stature, m, or a range")
    mass_kg: MassKg | None = Field(70.0, description="body mass, kg, or a range; None: by BMI")
    bmi_kg_m2: BmiKgM2 | None = Field(
        None, description="body-mass index, kg/m², or a range (mass = BMI × stature²)"
    )
    sex: Sex | tuple[Sex, ...] = Field("male", description="male | female, or a list")
    table: Table | tuple[Table, ...] = Field(
        "de_leva_1996", description="de_leva_1996 | winter_2009 | opensim_gait2354, or a list"
    )
    thigh_length_scale: LengthScale = Field(
        1.0, description="thigh length over the table's at the stature, or a range"
    )
    shank_length_scale: LengthScale = Field(
        1.0, description="shank length over the table's at the stature, or a range"
    )

    @model_validator(mode="after")
    def _valid(self) -> WearerConfig:
        if (self.mass_kg is None) == (self.bmi_kg_m2 is None):
            raise ValueError(
                "set one of mass_kg and bmi_kg_m2 (the other null), got mass_kg "
                f"{self.mass_kg} and bmi_kg_m2 {self.bmi_kg_m2}"
            )
        if self.bmi_kg_m2 is not None:
            (h_lo, h_hi), (b_lo, b_hi) = drawn_bounds(self.height_m), drawn_bounds(self.bmi_kg_m2)
            lo, hi = b_lo * h_lo**2, b_hi * h_hi**2
            if not MASS_RANGE_KG[0] <= lo <= hi <= MASS_RANGE_KG[1]:
                raise ValueError(
                    f"bmi_kg_m2 {self.bmi_kg_m2} with height_m {self.height_m} draws masses of "
                    f"{lo:.1f}-{hi:.1f} kg, outside {MASS_RANGE_KG[0]}-{MASS_RANGE_KG[1]} kg"
                )
        _check_choices("sex", self.sex)
        _check_choices("table", self.table)
        return self


# Healthy peaks are 1-3 N·m/kg; the studies lift them to 100 to take the cap off the servos.
_MAX_PEAK_NM_PER_KG = 100.0


class NeuralConfig(Section):
    """The wearer's own control of its joints (healthy values; impairment scales them).

    Peak torques are per kg of body mass. A servo's stiffness is k_p = max(I ωn², k · m): the
    bandwidth ωn on the joint's distal inertia I (what swing needs), but at least the per-kg
    stiffness k times the body mass m (what stance needs: joint quasi-stiffness in the stance
    phase of walking is of the order of a few N·m/rad per kg, Shamaei et al. 2013, PLoS ONE
    8(3):e59935; the defaults are assumptions of that order). Damping k_v = 2ζ √(k_p I).
    """

    hip_peak_nm_per_kg: float = Field(
        1.8, ge=0.05, le=_MAX_PEAK_NM_PER_KG, description="healthy hip peak, N·m/kg"
    )
    knee_peak_nm_per_kg: float = Field(
        2.0, ge=0.05, le=_MAX_PEAK_NM_PER_KG, description="healthy knee peak, N·m/kg"
    )
    ankle_peak_nm_per_kg: float = Field(
        2.0, ge=0.05, le=_MAX_PEAK_NM_PER_KG, description="healthy ankle peak, N·m/kg"
    )
    natural_frequency_hz: float = Field(
        4.0, ge=0.1, le=20.0, description="bandwidth of the wearer's joint tracking, Hz"
    )
    hip_stiffness_nm_per_rad_per_kg: float = Field(
        3.0, ge=0.0, le=50.0, description="least hip servo stiffness (stance), N·m/rad per kg"
    )
    knee_stiffness_nm_per_rad_per_kg: float = Field(
        3.0, ge=0.0, le=50.0, description="least knee servo stiffness (stance), N·m/rad per kg"
    )
    ankle_stiffness_nm_per_rad_per_kg: float = Field(
        5.0, ge=0.0, le=50.0, description="least ankle servo stiffness (stance), N·m/rad per kg"
    )
    damping_ratio: float = Field(
        1.0, ge=0.01, le=10.0, description="of the wearer's joint tracking"
    )
    feedback_delay_s: float = Field(
        0.04,
        ge=0.0,
        le=0.2,
        description="latency of the wearer's neural feedback, s (a whole number of control "
        "steps): its support synergy and spasticity act on what it sensed this long ago (leg "
        "stretch reflexes answer in 30-50 ms, load responses in 60-100 ms); the servos' "
        "impedance, the muscles' intrinsic stiffness, acts at once; 0: none (v0)",
    )
    knee_floor_deg: float | None = Field(
        2.0,
        ge=0.0,
        le=30.0,
        description="the knee's reference as the wearer's servo follows it is kept above this "
        "flexion, smoothly (exo_rl.envs.wearer_control.floored_reference): the hamstrings "
        "brake the extending knee in terminal swing, so that it does not slam into the "
        "exoskeleton's extension stop at 0 deg; None: the reference as it is (v0)",
    )
    knee_floor_width_deg: float = Field(
        3.0, gt=0.0, le=30.0, description="how gradually the reference bends onto that floor, deg"
    )

    @property
    def knee_floor_rad(self) -> float | None:
        """:attr:`knee_floor_deg` in rad."""
        return None if self.knee_floor_deg is None else math.radians(self.knee_floor_deg)


class SupportConfig(Section):
    """How the wearer is supported (rehabilitation practice)."""

    mode: SupportMode | tuple[SupportMode, ...] = Field(
        "treadmill",
        description="suspended: pelvis fixed, feet clear; treadmill: pelvis held fore-aft, free "
        "vertically, belt at the gait's speed; overground: pelvis free fore-aft and "
        "vertically; or a list (drawn per episode)",
    )
    body_weight_support: Fraction = Field(
        0.3, description="fraction of body weight carried by the harness, 0-1, or a range"
    )
    walking_speed_m_s: float | None = Field(
        None,
        ge=0.05,
        le=2.5,
        description="belt / walking speed, m/s (walking ends near 2.5); None: the gait's own "
        "(stride length / T)",
    )
    implied_speed: Literal["heel_strike_to_toe_off", "single_support"] = Field(
        "single_support",
        description="the belt speed the gait implies when walking_speed_m_s is None: the mean "
        "backward speed of the stance ankle relative to the hip over single support (the "
        "other foot off the floor; v2) or from heel strike to toe off (v0, v1: lower, since "
        "the ankle lifts and rolls forward over the toes in pre-swing)",
    )
    weight_share: Literal["equal", "phase"] = Field(
        "phase",
        description="how the support synergy shares the weight between two feet on the floor: "
        "equal halves; phase, passed from the trailing to the leading foot over double "
        "support with the reference gait's phase (exo_rl.envs.support.stance_share)",
    )
    centre_of_pressure: Literal["sole", "rolling"] = Field(
        "rolling",
        description="where the support synergy's force on a foot acts: sole, a fixed point "
        "under the ankle; rolling, from under the heel at the foot's reference heel strike to "
        "under the toes at its reference toe-off (exo_rl.envs.support.centre_of_pressure)",
    )

    @model_validator(mode="after")
    def _valid(self) -> SupportConfig:
        _check_choices("mode", self.mode)
        return self


class GaitConfig(Section):
    """The reference gait (:func:`exo_rl.gait.reference.load_gait`)."""

    preset: Literal["opensim_refit", "paper"] = "opensim_refit"
    stride_time_s: StrideS | None = Field(
        None,
        description="s, 0.5-3, or a range; None: the preset's stride (adults walk 0.9-1.6 s "
        "strides, slower after stroke)",
    )
    stride_time_cv: float = Field(
        0.02,
        ge=0.0,
        le=0.1,
        description="stride-to-stride variability of the wearer's stride time, coefficient "
        "of variation (healthy adults 0.01-0.03; exo_rl.envs.reference.gait_clock); v0: 0",
    )
    amplitude_cv: float = Field(
        0.02,
        ge=0.0,
        le=0.2,
        description="stride-to-stride variability of the amplitude of its joints' excursions, "
        "coefficient of variation; v0: 0",
    )


class SimConfig(Section):
    """Simulation timing and solver (see ``exo_rl/assets/README.md`` for the choices)."""

    timestep_s: float = Field(
        0.002,
        ge=1e-5,
        le=0.05,
        description="physics step, s (whether it holds the model is checked on the built model)",
    )
    control_dt_s: float = Field(
        0.02,
        gt=0.0,
        le=0.1,
        description="policy step, s (50 Hz; exo_rl/assets/README.md says why; a loop slower "
        "than 10 Hz cannot follow a gait cycle)",
    )
    episode_duration_s: float = Field(10.0, gt=0.0, le=3600.0, description="time limit, s")
    integrator: Literal["implicitfast", "Euler", "RK4", "implicit"] = "implicitfast"
    floor_friction: float = Field(
        1.0, ge=0.01, le=10.0, description="sliding friction of the floor/belt"
    )
    contact_time_constant_s: float = Field(
        0.015,
        ge=0.001,
        le=0.1,
        description="time constant of the feet's contact with the floor (MuJoCo's solref), s: "
        "how soft a shod foot lands (the toes', and the heel's unless heel_time_constant_s "
        "sets it); MuJoCo raises one shorter than 2 physics steps to that (its refsafe flag)",
    )
    heel_time_constant_s: float | None = Field(
        0.05,
        ge=0.001,
        le=0.1,
        description="the heel's contact time constant, s: the heel pad and a shoe's heel "
        "cushion the landing, softer than the forefoot; None: contact_time_constant_s; v0: None",
    )
    contact_damping_ratio: float = Field(
        1.5, ge=0.1, le=10.0, description="damping ratio of the feet's contact (MuJoCo's solref)"
    )

    @model_validator(mode="after")
    def _integral_ratios(self) -> SimConfig:
        for name, base in (("control_dt_s", "timestep_s"), ("episode_duration_s", "control_dt_s")):
            value = getattr(self, name)
            if not whole_multiple(value, getattr(self, base)):
                raise ValueError(f"sim.{name} ({value}) must be a whole multiple of sim.{base}")
        return self

    @property
    def frame_skip(self) -> int:
        """Physics steps per policy step."""
        return round(self.control_dt_s / self.timestep_s)

    @property
    def max_episode_steps(self) -> int:
        """Policy steps per episode (the time limit)."""
        return round(self.episode_duration_s / self.control_dt_s)


class ObservationConfig(Section):
    """What the policy sees (layouts: :mod:`exo_rl.envs.observations`)."""

    mode: Literal["privileged", "sensors"] = Field(
        "privileged",
        description="privileged: the simulator's state, clock and the wearer's reference; "
        "sensors: what the device measures (encoders, thigh IMUs, insoles), the phase it "
        "estimates and its reference at that phase (exo_rl.device)",
    )
    sensors: SensorConfig = SensorConfig()

    lookahead_s: tuple[float, ...] = Field(
        (0.05, 0.1, 0.2),
        max_length=16,
        description="times ahead at which the reference is also shown, s",
    )
    velocity_clip_deg_s: float = Field(
        1500.0, ge=1.0, le=1e5, description="joint velocities are clipped to ± this, deg/s"
    )
    fitting: bool = Field(
        True,
        description="show the device's fitting settings (exo_rl.envs.observations: stature "
        "and mass as entered, the links' lengths, the impaired side, the harness, the stride "
        "time set); never the impairment's strengths, spasticity or range; v0: false",
    )
    history_steps: int = Field(
        0,
        ge=0,
        le=10,
        description="past control steps whose joint angles, velocities and actions are also "
        "shown (the history part), newest first; 0: none",
    )

    @model_validator(mode="after")
    def _positive_lookahead(self) -> ObservationConfig:
        if any(not (0.0 < t <= 2.0) for t in self.lookahead_s):
            raise ValueError(f"lookahead_s must lie in (0, 2] s, got {self.lookahead_s}")
        return self


class TerminationConfig(Section):
    """When an episode ends on physical failure (the time limit truncates; see ``sim``)."""

    joint_stop_tolerance_deg: float = Field(
        10.0,
        ge=0.01,
        le=90.0,
        description="a joint this far beyond its mechanical stop ends the episode",
    )
    collapse_height_fraction: float = Field(
        0.6,
        ge=0.05,
        lt=1.0,
        description="pelvis below this fraction of the standing hip height is a collapse",
    )

    @property
    def joint_stop_tolerance_rad(self) -> float:
        """Tolerance beyond a stop, rad."""
        return math.radians(self.joint_stop_tolerance_deg)


class EnvConfig(Section):
    """Everything the assist environment needs.

    ``version`` is the env version whose dynamics the config describes
    (:data:`VERSION_DEFAULTS`): keys a config leaves out take that version's values.
    """

    version: EnvVersion = Field(
        LATEST_VERSION,
        description="env version (exo_rl/ExoAssist-v<N>): 0, the first (sole centre of "
        "pressure, equal shares, stiff contact, no neural delay); 1, the overground wearer; 2, "
        "the belt at the single-support speed",
    )
    wearer: WearerConfig = WearerConfig()
    exo: ExoConfig = ExoConfig()
    ankle: AnkleConfig = AnkleConfig()
    impairment: ImpairmentConfig = ImpairmentConfig()
    neural: NeuralConfig = NeuralConfig()
    support: SupportConfig = SupportConfig()
    gait: GaitConfig = GaitConfig()
    sim: SimConfig = SimConfig()
    reward: RewardConfig = RewardConfig()
    observation: ObservationConfig = ObservationConfig()
    termination: TerminationConfig = TerminationConfig()

    @model_validator(mode="before")
    @classmethod
    def _version_defaults(cls, data: object) -> object:
        """Fills the keys of an older version's table that ``data`` leaves out."""
        if not isinstance(data, dict):
            return data
        version = data.get("version", LATEST_VERSION)
        table = next((t for v, t in VERSION_DEFAULTS.items() if v == version), None)
        if type(version) is not int or table is None:  # 1.0, True or "1" are not versions
            raise ValueError(f"version must be one of {sorted(VERSION_DEFAULTS)}, got {version!r}")
        data = dict(data)
        for (section, key), value in table.items():
            part = data.get(section, {})
            if isinstance(part, Section) and key not in part.model_fields_set:
                data[section] = part.model_copy(update={key: value})
            elif isinstance(part, dict) and key not in part:
                data[section] = {**part, key: value}
        return data

    @model_validator(mode="after")
    def _version_fixed(self) -> EnvConfig:
        """An older version lacks what a later one added: those keys hold its defaults."""
        for section, key in VERSION_FIXED[self.version]:
            value, fixed = getattr(getattr(self, section), key), VERSION_DEFAULTS[self.version]
            if value != fixed[section, key]:
                raise ValueError(
                    f"{section}.{key} is {value!r}, but env.version {self.version} has no such "
                    f"setting (fixed at {fixed[section, key]!r}): leave the key out "
                    f"(configs/v{self.version}.yaml), or set env.version: {LATEST_VERSION}"
                )
        return self

    @model_validator(mode="after")
    def _delay_in_control_steps(self) -> EnvConfig:
        delay, dt = self.neural.feedback_delay_s, self.sim.control_dt_s
        if delay != 0.0 and not whole_multiple(delay, dt):
            raise ValueError(
                f"neural.feedback_delay_s ({delay}) must be 0 or a whole multiple of "
                f"sim.control_dt_s ({dt}): the wearer's feedback is delayed by control steps"
            )
        return self

    @model_validator(mode="after")
    def _motors_follow_a_side(self) -> EnvConfig:
        if self.exo.actuated == "impaired" and self.impairment.side == "random":
            raise ValueError(
                "env.exo.actuated: 'impaired' needs a fixed env.impairment.side (left or "
                "right), got 'random': the motors are fitted to one leg"
            )
        return self
