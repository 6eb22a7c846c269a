import math
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from exo_rl.body.anthropometry import (
    DE_LEVA_1996,
    DEFAULT_TABLE,
    OPENSIM_ANKLE_IN_TIBIA_M,
    OPENSIM_BODIES,
    OPENSIM_HEEL_IN_TALUS_M,
    OPENSIM_KNEE_IN_FEMUR_M,
    OPENSIM_MTP_IN_CALCN_M,
    OPENSIM_TOTAL_MASS_KG,
    PAPER_WEARER,
    TABLES,
    WINTER_2009,
    WearerBody,
    segment_parameters,
)
from exo_rl.body.exo import (
    DEFAULT_EXO,
    TABLE1_RANGES_M,
    ExoLengths,
    ExoLinks,
    ExoskeletonFitError,
    check_fits_exoskeleton,
    fitting_fraction,
    fitting_height_range,
)
from exo_rl.body.planar import PlanarBody, composite
from exo_rl.robot.legs import combined_leg, exo_only_leg, human_leg, leg_link_bodies

OSIM_DIR = Path(__file__).resolve().parents[3] / "shared/data/opensim_gait2354"
OSIM_FILE = OSIM_DIR / "gait2354_simbody.osim"
FITTING = {  # a wearer of each table who fits Table 1
    "de_leva_1996": WearerBody(1.70, 68.0, "male", "de_leva_1996"),
    "winter_2009": WearerBody(1.70, 68.0, "male", "winter_2009"),
    "opensim_gait2354": PAPER_WEARER,
}


# --- published table values ---------------------------------------------------------------


def test_de_leva_table4_values():
    male, female = DE_LEVA_1996["male"], DE_LEVA_1996["female"]
    assert male["thigh"].mass == 0.1416
    assert female["thigh"].mass == 0.1478
    assert (male["thigh"].com, male["shank"].com, male["foot"].com) == (0.4095, 0.4459, 0.4415)
    assert (male["thigh"].rg, male["shank"].rg, male["foot"].rg) == (0.329, 0.255, 0.257)
    # lengths = mean segment length / reference stature (422.2 / 1741 mm, 228.3 / 1735 mm)
    assert male["thigh"].length == pytest.approx(0.2425, abs=5e-5)
    assert male["shank"].length == pytest.approx(0.2493, abs=5e-5)
    assert female["foot"].length == pytest.approx(228.3 / 1735.0, rel=1e-12)


def test_winter_table41_values_and_worked_radii():
    thigh, shank, foot = WINTER_2009["thigh"], WINTER_2009["shank"], WINTER_2009["foot"]
    assert (thigh.mass, thigh.com, thigh.rg, thigh.length) == (0.100, 0.433, 0.323, 0.245)
    assert (shank.mass, shank.com, shank.rg, shank.length) == (0.0465, 0.433, 0.302, 0.246)
    assert (foot.mass, foot.com, foot.rg) == (0.0145, 0.50, 0.475)
    # Winter's radii about the proximal end (0.540, 0.528, 0.690) follow by parallel axes
    for row, proximal in ((thigh, 0.540), (shank, 0.528), (foot, 0.690)):
        assert math.hypot(row.rg, row.com) == pytest.approx(proximal, abs=1e-3)


@pytest.mark.parametrize("table", TABLES)
@pytest.mark.parametrize("sex", ["male", "female"])
def test_leg_mass_fraction_is_sane(table, sex):
    seg = segment_parameters(WearerBody(1.75, 70.0, sex, table))
    leg = seg.thigh.mass_kg + seg.shank.mass_kg + seg.foot.mass_kg
    assert 0.15 < leg / 70.0 < 0.21  # one leg is 16-20 % of body mass in all three sources
    assert seg.thigh.mass_kg > seg.shank.mass_kg > seg.foot.mass_kg
    for s in (seg.thigh, seg.shank, seg.foot):
        assert 0.3 < s.com_from_proximal_m / s.length_m < 0.65


def test_paper_wearer_segments():
    seg = segment_parameters(PAPER_WEARER)
    k = 75.16 / OPENSIM_TOTAL_MASS_KG
    assert seg.thigh.mass_kg == pytest.approx(9.3014 * k, rel=1e-12)
    assert seg.shank.length_m == pytest.approx(0.43, rel=1e-12)
    assert seg.shank.com_from_proximal_m == pytest.approx(0.1867, rel=1e-12)
    assert seg.thigh.length_m == pytest.approx(0.39585, abs=1e-5)
    assert seg.foot.mass_kg == pytest.approx((0.1 + 1.25 + 0.2166) * k, rel=1e-12)


def test_foot_com_geometry():
    h, s = 1.70, 1.70 / 1.80  # landmarks come from Gait2354's foot, scaled by stature
    heel = np.array(OPENSIM_HEEL_IN_TALUS_M) * s
    mtp = (np.array(OPENSIM_HEEL_IN_TALUS_M) + OPENSIM_MTP_IN_CALCN_M) * s
    leva = segment_parameters(WearerBody(h, 70.0, "male", "de_leva_1996"))
    assert leva.foot_com_forward_m == pytest.approx(heel[0] + 0.4415 * 258.1 / 1741 * h)
    assert leva.foot_com_below_ankle_m == pytest.approx(-heel[1])
    winter = segment_parameters(WearerBody(h, 70.0, "male", "winter_2009"))
    assert winter.foot.length_m == pytest.approx(np.hypot(*mtp))
    assert (winter.foot_com_forward_m, -winter.foot_com_below_ankle_m) == pytest.approx(mtp / 2)
    osim = segment_parameters(WearerBody(1.80, OPENSIM_TOTAL_MASS_KG, "male", "opensim_gait2354"))
    calcn_origin = np.array(OPENSIM_HEEL_IN_TALUS_M)
    calcn = calcn_origin + np.array([0.1, 0.03])
    toes = calcn_origin + np.array(OPENSIM_MTP_IN_CALCN_M) + np.array([0.0346, 0.006])
    com = (1.25 * calcn + 0.2166 * toes) / (0.1 + 1.25 + 0.2166)  # talus COM at the ankle
    assert (osim.foot_com_forward_m, -osim.foot_com_below_ankle_m) == pytest.approx(tuple(com))
    assert osim.foot.mass_kg == pytest.approx(1.5666)


# --- scaling laws -------------------------------------------------------------------------


@pytest.mark.parametrize("table", TABLES)
def test_scaling_laws_are_exact(table):
    a = segment_parameters(WearerBody(1.62, 58.0, "male", table))
    b = segment_parameters(WearerBody(1.91, 97.0, "male", table))
    rm, rl = 97.0 / 58.0, 1.91 / 1.62
    for sa, sb in ((a.thigh, b.thigh), (a.shank, b.shank), (a.foot, b.foot)):
        assert sb.mass_kg / sa.mass_kg == pytest.approx(rm, rel=1e-12)
        assert sb.length_m / sa.length_m == pytest.approx(rl, rel=1e-12)
        assert sb.com_from_proximal_m / sa.com_from_proximal_m == pytest.approx(rl, rel=1e-12)
        assert sb.inertia_com_kgm2 / sa.inertia_com_kgm2 == pytest.approx(rm * rl**2, rel=1e-12)
    for name in ("ankle_height_m", "hip_width_m", "foot_com_forward_m", "foot_com_below_ankle_m"):
        assert getattr(b, name) / getattr(a, name) == pytest.approx(rl, rel=1e-12)


def test_sex_changes_de_leva_only():
    assert segment_parameters(WearerBody(1.7, 65.0, "female")) != segment_parameters(
        WearerBody(1.7, 65.0, "male")
    )
    for table in ("winter_2009", "opensim_gait2354"):
        f = segment_parameters(WearerBody(1.7, 65.0, "female", table))
        m = segment_parameters(WearerBody(1.7, 65.0, "male", table))
        assert replace(f, sex="male") == m


# --- combined leg -------------------------------------------------------------------------


def _independent_parts(wearer, exo):
    """(mass, along, forward, inertia) of every body of link 1 and link 2, built by hand."""
    seg = segment_parameters(wearer)
    t, s, f = seg.thigh, seg.shank, seg.foot
    link1 = [(t.mass_kg, t.com_from_proximal_m, t.com_offset_m, t.inertia_com_kgm2)]
    link2 = [
        (s.mass_kg, s.com_from_proximal_m, s.com_offset_m, s.inertia_com_kgm2),
        (f.mass_kg, s.length_m + seg.foot_com_below_ankle_m, seg.foot_com_forward_m,
         f.inertia_com_kgm2),
    ]  # fmt: skip
    if exo is not None:
        rod1 = exo.thigh_link_kg * (exo.thigh_rg_fraction * t.length_m) ** 2
        rod2 = exo.shank_link_kg * (exo.shank_rg_fraction * s.length_m) ** 2
        plate = exo.foot_kg * (exo.foot_rg_fraction * exo.foot_plate_length_m) ** 2
        depth = s.length_m + exo.foot_com_below_ankle_fraction * seg.ankle_height_m
        link1 += [
            (exo.thigh_link_kg, exo.thigh_com_fraction * t.length_m, 0.0, rod1),
            (exo.knee_motor_kg, t.length_m, 0.0, 0.0),
        ]
        link2 += [
            (exo.shank_link_kg, exo.shank_com_fraction * s.length_m, 0.0, rod2),
            (exo.foot_kg, depth, exo.foot_com_forward_m, plate),
        ]
    return np.array(link1), np.array(link2)


def _about_joint(parts):
    """Mass, COM and inertia about the proximal joint by Σ(I_i + m_i d_i²)."""
    m, p, inertia = parts[:, 0], parts[:, 1:3], parts[:, 3]
    com = (m[:, None] * p).sum(axis=0) / m.sum()
    return m.sum(), com, (inertia + m * (p**2).sum(axis=1)).sum()


def _point_cloud_inertia(parts):
    """Inertia about the composite COM, each body replaced by 4 points of mass m/4 at ±r_g."""
    points, masses = [], []
    for m, x, y, inertia in parts:
        r = math.sqrt(inertia / m)
        points += [(x + r, y), (x - r, y), (x, y + r), (x, y - r)]
        masses += [m / 4] * 4
    pts, w = np.array(points), np.array(masses)
    com = (w[:, None] * pts).sum(axis=0) / w.sum()
    return (w * ((pts - com) ** 2).sum(axis=1)).sum()


@pytest.mark.parametrize("table", TABLES)
@pytest.mark.parametrize("exo", [None, DEFAULT_EXO])
def test_combined_leg_matches_independent_composition(table, exo):
    wearer = FITTING[table]
    parts1, parts2 = _independent_parts(wearer, exo)
    leg = combined_leg(wearer, exo)
    bodies = leg_link_bodies(wearer, exo)
    for parts, body, (m, lc, i) in zip(
        (parts1, parts2),
        bodies,
        ((leg.m1, leg.lc1, leg.i1), (leg.m2, leg.lc2, leg.i2)),
        strict=True,
    ):
        mass, com, about_joint = _about_joint(parts)
        assert m == pytest.approx(mass, rel=1e-12) == pytest.approx(parts[:, 0].sum())
        assert (body.x_m, body.y_m) == pytest.approx(tuple(com), rel=1e-12)
        assert body.inertia_com_kgm2 == pytest.approx(about_joint - mass * (com**2).sum())
        assert body.inertia_com_kgm2 == pytest.approx(_point_cloud_inertia(parts), rel=1e-10)
        # exact: lc is the distance to the COM, i its inertia about it, δ its angle off the axis
        assert lc == pytest.approx(np.hypot(*com), rel=1e-12)
        assert i + m * lc**2 == pytest.approx(about_joint, rel=1e-12)
    assert (leg.delta1, leg.delta2) == pytest.approx([b.offset_angle_rad for b in bodies])
    projected = combined_leg(wearer, exo, com_offsets=False)
    for body, (lc, i, m) in zip(
        bodies,
        ((projected.lc1, projected.i1, projected.m1), (projected.lc2, projected.i2, projected.m2)),
        strict=True,
    ):
        # projection onto the link axis keeps mass, first moment along it, inertia about joint
        assert lc == pytest.approx(body.x_m, rel=1e-12)
        assert i + m * lc**2 == pytest.approx(
            body.inertia_com_kgm2 + m * (body.x_m**2 + body.y_m**2)
        )
    assert (projected.delta1, projected.delta2) == (0.0, 0.0)
    assert leg.l1 == segment_parameters(wearer).thigh.length_m
    assert 0.02 < bodies[1].offset_angle_rad < 0.1  # foot ahead of the shank axis: 1-6°


def test_exo_adds_its_mass_and_human_leg_is_exo_none():
    leg, human = combined_leg(PAPER_WEARER), human_leg(PAPER_WEARER)
    assert human == combined_leg(PAPER_WEARER, exo=None)
    assert leg.m1 - human.m1 == pytest.approx(DEFAULT_EXO.thigh_link_kg + DEFAULT_EXO.knee_motor_kg)
    assert leg.m2 - human.m2 == pytest.approx(DEFAULT_EXO.shank_link_kg + DEFAULT_EXO.foot_kg)
    assert DEFAULT_EXO.leg_mass_kg == pytest.approx(5.7)
    assert combined_leg(PAPER_WEARER, g=1.62).g == 1.62


def test_exo_only_leg():
    exo = ExoLinks(thigh_link_kg=2.0, knee_motor_kg=1.0, shank_link_kg=1.0, foot_kg=0.0)
    lengths = ExoLengths(thigh_m=0.517, shank_m=0.415, ankle_height_m=0.063)  # paper FK example
    leg = exo_only_leg(lengths, exo)
    assert (leg.m1, leg.l1, leg.m2) == (3.0, 0.517, 1.0)
    assert leg.lc1 == pytest.approx((2.0 * 0.517 / 2 + 1.0 * 0.517) / 3.0)
    assert leg.i1 == pytest.approx(
        2.0 * 0.517**2 / 12 + 2.0 * (leg.lc1 - 0.517 / 2) ** 2 + 1.0 * (0.517 - leg.lc1) ** 2
    )
    assert (leg.lc2, leg.i2) == pytest.approx((0.415 / 2, 0.415**2 / 12))
    seg = segment_parameters(PAPER_WEARER)
    assert exo_only_leg(PAPER_WEARER).l1 == seg.thigh.length_m == exo_only_leg(seg).l1
    with pytest.raises(ExoskeletonFitError, match=r"thigh length 300\.0 mm"):
        exo_only_leg(replace(lengths, thigh_m=0.30))


def test_composite_rejects_massless():
    with pytest.raises(ValueError, match="mass must be > 0"):
        composite([PlanarBody(0.0, 0.1, 0.0, 0.0)])


# --- Table 1 ------------------------------------------------------------------------------


def test_paper_wearer_fits_and_its_de_leva_twin_does_not():
    check_fits_exoskeleton(PAPER_WEARER)
    check_fits_exoskeleton(segment_parameters(PAPER_WEARER))
    with pytest.raises(ExoskeletonFitError, match=r"shank length 448\.7 mm outside 297-434 mm"):
        check_fits_exoskeleton(WearerBody(1.80, 75.16, table=DEFAULT_TABLE))


@pytest.mark.parametrize(
    ("height", "names"),
    [
        (2.2, ["shank length", "ankle height", "hip width"]),
        (1.4, ["thigh length", "ankle height", "hip width"]),
    ],
)
def test_wearer_outside_table1_names_all_dimensions(height, names):
    with pytest.raises(ExoskeletonFitError) as info:
        combined_leg(WearerBody(height, 80.0))
    message = str(info.value)
    for name in names:
        low, high = (round(v * 1e3) for v in TABLE1_RANGES_M[name])
        assert f"{name} " in message and f"outside {low}-{high} mm" in message
    assert message.count("outside") == len(names)
    combined_leg(WearerBody(height, 80.0), check_fit=False)  # the opt-out


@pytest.mark.parametrize("table", TABLES)
def test_fitting_height_range_endpoints(table):
    low, high = fitting_height_range(table, "male")
    assert 1.5 < low < 1.8 < high or table != "opensim_gait2354"
    for h in (low, high, low + 1e-6, high - 1e-6):
        check_fits_exoskeleton(WearerBody(h, 70.0, "male", table))
    for h in (low - 1e-4, high + 1e-4):
        with pytest.raises(ExoskeletonFitError):
            check_fits_exoskeleton(WearerBody(h, 70.0, "male", table))


def test_no_fitting_height_for_de_leva_female():
    # her thigh (0.212 H) needs H >= 1.77 m while her shank (0.249 H) needs H <= 1.74 m
    with pytest.raises(ExoskeletonFitError, match="no stature fits"):
        fitting_height_range("de_leva_1996", "female")


# --- bad input ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"height_m": math.nan}, r"WearerBody\.height_m .*\[1\.2, 2\.2\] m, got nan"),
        ({"height_m": 2.5}, r"WearerBody\.height_m .*got 2\.5"),
        ({"height_m": "1.8"}, r"WearerBody\.height_m"),
        ({"mass_kg": -70.0}, r"WearerBody\.mass_kg .*\[30\.0, 200\.0\] kg, got -70\.0"),
        ({"mass_kg": math.inf}, r"WearerBody\.mass_kg"),
        ({"table": "deleva"}, r"WearerBody\.table .*got 'deleva'; did you mean 'de_leva_1996'\?"),
        ({"table": "winter"}, r"did you mean 'winter_2009'\?"),
        ({"table": "gbt17245"}, r"WearerBody\.table must be one of"),
        ({"sex": "F"}, r"WearerBody\.sex must be one of \['male', 'female'\], got 'F'"),
    ],
)
def test_bad_wearer_input(kwargs, pattern):
    args = {"height_m": 1.8, "mass_kg": 75.0, **kwargs}
    with pytest.raises(ValueError, match=pattern):
        WearerBody(**args)


def test_bad_exo_input():
    with pytest.raises(ValueError, match=r"ExoLinks\.shank_link_kg .*got -1\.0"):
        ExoLinks(shank_link_kg=-1.0)
    with pytest.raises(ValueError, match=r"ExoLinks\.thigh_com_fraction"):
        ExoLinks(thigh_com_fraction=1.5)
    with pytest.raises(ValueError, match=r"ExoLengths\.ankle_height_m"):
        ExoLengths(0.45, 0.40, math.nan)


# --- OpenSim constants re-derived from the model file --------------------------------------


def _vec(text):
    return [float(v) for v in text.split()]


def _fmm_spline(xs, ys, t):
    """Cubic spline with OpenSim SimmSpline's end conditions (Forsythe, Malcolm, Moler):
    the third derivative at each end equals that of the cubic through the 4 end knots."""
    x, y = np.asarray(xs), np.asarray(ys)
    n, h = len(x), np.diff(x)

    def third_divided_difference(xx, yy):
        d = list(yy)
        for k in range(1, 4):
            d = [(d[j + 1] - d[j]) / (xx[j + k] - xx[j]) for j in range(len(d) - 1)]
        return d[0]

    a, rhs = np.zeros((n, n)), np.zeros(n)
    for i in range(1, n - 1):
        a[i, i - 1 : i + 2] = h[i - 1], 2 * (h[i - 1] + h[i]), h[i]
        rhs[i] = 6 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1])
    a[0, :2] = -1 / h[0], 1 / h[0]
    rhs[0] = 6 * third_divided_difference(x[:4], y[:4])
    a[-1, -2:] = -1 / h[-1], 1 / h[-1]
    rhs[-1] = 6 * third_divided_difference(x[-4:], y[-4:])
    m = np.linalg.solve(a, rhs)  # second derivatives at the knots
    i = int(np.clip(np.searchsorted(x, t) - 1, 0, n - 2))
    lo, hi, w = x[i], x[i + 1], h[i]
    return (
        m[i] * (hi - t) ** 3 / (6 * w) + m[i + 1] * (t - lo) ** 3 / (6 * w)
        + (y[i] / w - m[i] * w / 6) * (hi - t) + (y[i + 1] / w - m[i + 1] * w / 6) * (t - lo)
    )  # fmt: skip


@pytest.fixture(scope="module")
def osim():
    if not OSIM_FILE.is_file():
        pytest.skip(f"{OSIM_DIR} is absent")
    return ET.parse(OSIM_FILE).getroot()


def _joint(root, name):
    return root.find(f".//JointSet/objects/CustomJoint[@name='{name}']")


def _offset(joint, index):
    """(x, y) translation of a joint's parent (0) or child (1) offset frame; checks no rotation."""
    frame = joint.findall("frames/PhysicalOffsetFrame")[index]
    assert _vec(frame.findtext("orientation")) == [0.0, 0.0, 0.0]
    return tuple(_vec(frame.findtext("translation"))[:2])


def test_opensim_body_constants(osim):
    bodies = {b.get("name"): b for b in osim.iter("Body")}
    assert sum(float(b.findtext("mass")) for b in bodies.values()) == pytest.approx(
        OPENSIM_TOTAL_MASS_KG, abs=1e-9
    )
    for name, (mass, com, izz) in OPENSIM_BODIES.items():
        body = bodies[name]
        assert float(body.findtext("mass")) == mass
        assert tuple(_vec(body.findtext("mass_center"))[:2]) == com
        assert _vec(body.findtext("inertia"))[2] == izz  # [Ixx Iyy Izz ...], z mediolateral


def test_opensim_joint_constants(osim):
    assert _offset(_joint(osim, "ankle_r"), 0) == OPENSIM_ANKLE_IN_TIBIA_M
    assert _offset(_joint(osim, "subtalar_r"), 0) == OPENSIM_HEEL_IN_TALUS_M
    assert _offset(_joint(osim, "mtp_r"), 0) == OPENSIM_MTP_IN_CALCN_M
    for name in ("hip_r", "knee_r", "ankle_r", "subtalar_r", "mtp_r"):
        joint = _joint(osim, name)
        assert _offset(joint, 1) == (0.0, 0.0)  # the child body's origin is the joint centre
        assert all(float(v.text) == 0.0 for v in joint.iter("default_value"))
        assert all(float(v.text) == 0.0 for v in joint.iter("value"))  # constant axes unused
    knee = _joint(osim, "knee_r")
    assert _offset(knee, 0) == (0.0, 0.0)  # knee translation is in the femur frame
    axes = {a.get("name"): a for a in knee.iter("TransformAxis")}
    derived = []
    for axis_name in ("translation1", "translation2"):
        spline = axes[axis_name].find("SimmSpline")
        xs, ys = _vec(spline.findtext("x")), _vec(spline.findtext("y"))
        assert _fmm_spline(xs, ys, xs[3]) == pytest.approx(ys[3], abs=1e-15)  # interpolates
        derived.append(_fmm_spline(xs, ys, 0.0))  # full extension, knee_angle_r = 0
    assert tuple(derived) == pytest.approx(OPENSIM_KNEE_IN_FEMUR_M, abs=1e-10)


# --- proportions: the thigh's and the shank's length scales ------------------------------


@pytest.mark.parametrize("table", TABLES)
def test_length_scales_stretch_the_thigh_and_the_shank_only(table):
    height = 1.80 if table == "opensim_gait2354" else 1.70
    base = segment_parameters(WearerBody(height, 70.0, "male", table))
    scaled = segment_parameters(WearerBody(height, 70.0, "male", table, 0.9, 1.05))
    for name, k in (("thigh", 0.9), ("shank", 1.05)):
        b, s = getattr(base, name), getattr(scaled, name)
        assert s.length_m == pytest.approx(k * b.length_m, rel=1e-12)
        assert s.mass_kg == b.mass_kg  # the table's mass fraction of the body
        assert s.com_from_proximal_m / s.length_m == pytest.approx(
            b.com_from_proximal_m / b.length_m, rel=1e-12
        )
        assert s.com_offset_m == pytest.approx(k * b.com_offset_m, rel=1e-12, abs=0.0)
        # the radius of gyration the same fraction of the length
        rg_b, rg_s = (math.sqrt(x.inertia_com_kgm2 / x.mass_kg) for x in (b, s))
        assert rg_s / s.length_m == pytest.approx(rg_b / b.length_m, rel=1e-12)
    assert scaled.foot == base.foot
    for field in ("ankle_height_m", "hip_width_m", "foot_com_forward_m", "foot_com_below_ankle_m"):
        assert getattr(scaled, field) == getattr(base, field)
    assert segment_parameters(WearerBody(height, 70.0, "male", table, 1.0, 1.0)) == base


@pytest.mark.parametrize("name", ["thigh_length_scale", "shank_length_scale"])
@pytest.mark.parametrize("value", [0.7, 1.3, math.nan])
def test_a_length_scale_out_of_range_is_named(name, value):
    with pytest.raises(ValueError, match=rf"WearerBody\.{name} .*\[0\.8, 1\.2\]"):
        WearerBody(1.7, 70.0, **{name: value})


def test_fitting_height_range_follows_the_proportions():
    low, high = fitting_height_range("de_leva_1996", "male", 0.9, 1.0)
    # the thigh (0.2425 H x 0.9) binds from below, the shank (0.2493 H) from above as before
    assert low == pytest.approx(0.375 / (0.9 * 422.2 / 1741), rel=1e-9)
    assert high == pytest.approx(fitting_height_range("de_leva_1996", "male")[1], rel=1e-12)
    check_fits_exoskeleton(WearerBody(low + 1e-6, 70.0, "male", "de_leva_1996", 0.9))
    with pytest.raises(ExoskeletonFitError, match=r"male, thigh x 0\.9, shank x 1\).*thigh len"):
        check_fits_exoskeleton(WearerBody(low - 1e-4, 70.0, "male", "de_leva_1996", 0.9))


@pytest.mark.parametrize("table", ["de_leva_1996", "winter_2009"])
def test_fitting_fraction_is_the_share_of_draws_that_fit(table):
    """The grid count against draws checked one by one with check_fits_exoskeleton."""
    heights, thighs, shanks = (1.60, 1.74), (0.88, 1.04), (0.94, 1.04)
    fraction = fitting_fraction(table, "male", heights, thighs, shanks)
    rng = np.random.default_rng(7)
    n, fits = 4000, 0
    draws = (rng.uniform(*heights, n), rng.uniform(*thighs, n), rng.uniform(*shanks, n))
    for h, a, b in zip(*draws, strict=True):
        try:
            check_fits_exoskeleton(WearerBody(h, 70.0, "male", table, a, b))
            fits += 1
        except ExoskeletonFitError:
            pass
    assert 0.55 < fraction < 0.8  # some rejected, most kept
    assert fits / n == pytest.approx(fraction, abs=0.025)  # 3 standard errors of the count
    assert fitting_fraction(table, "male", (1.7, 1.7), (1.0, 1.0), (1.0, 1.0)) == 1.0
    assert fitting_fraction(table, "male", (1.6, 1.6), (0.85, 0.85), (1.0, 1.0)) == 0.0
