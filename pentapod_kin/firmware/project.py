"""Write the C project of the servo firmware for one robot and its servo map."""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from importlib import resources
from pathlib import Path

import numpy as np

from ..robot import Robot
from ..servo import ServoMap
from ..servo.interrupt import ATMEGA2560_INTERRUPT
from ..servo.servo_map import _check_servo_map

__all__ = ["ACOS_CLAMP_FLOAT", "LIMP_FRAMES", "RISE_TICK", "TEMPLATES", "render_config",
           "write_project"]

#: The C files copied unchanged into every project.
TEMPLATES = ("Makefile", "firmware.h", "main.c", "pwm.c", "link.c", "ik.c", "ikbench.c")

#: An acos argument within this of +-1 (relative) is on the reach boundary and
#: reachable: a few float32 roundings of the law of cosines (2**-17, 7.6e-6).
ACOS_CLAMP_FLOAT = 2.0**-17

#: The firmware's arctangent and arcsine: a straight line on each segment of
#: their argument's range cut by the float's exponent and top mantissa bits
#: (``ATAN_BITS`` and ``ASIN_BITS`` of them), from ``2**SEGMENT_EXP`` up; below
#: that, the argument itself (within ``2**(3 * SEGMENT_EXP) / 3``, 1.6e-7).
SEGMENT_EXP = -7
ATAN_BITS = 7
ASIN_BITS = 8

#: Timer tick (from the counter's wrap at the frame interrupt) at which every
#: pin rises: the first gap interrupt is armed ``lead_ticks`` before it, after
#: the frame interrupt (about 100 cycles) has armed it.
RISE_TICK = 48

#: 20 ms frames without a valid frame after which the pins go low (1.0 s).
LIMP_FRAMES = 50


def _floats(values: np.ndarray) -> str:
    """C initialiser of float32 values, each as its shortest round-tripping literal."""
    return ", ".join(f"{float(np.float32(v))!r}f" for v in np.ravel(values))


def _ints(values: np.ndarray) -> str:
    return ", ".join(str(int(v)) for v in np.ravel(values))


def _float_order(values: np.ndarray) -> np.ndarray:
    """ik.c's ``order()`` of float32 ``values``: integers that order like them."""
    u = np.asarray(values, dtype=np.float32).view(np.uint32).astype(np.int64)
    return np.where(u >> 31, -(u & 0x7FFFFFFF), u)


def _minimax_line(f: Callable[[float], float], fp_inverse: Callable[[float], float], u0: float,
                  u1: float) -> tuple[float, float]:
    """``(a0, a1)`` of the minimax line of convex or concave ``f`` on ``[u0, u1]``.

    The secant, moved by half its largest gap to the curve, at ``fp_inverse(slope)``.
    """
    slope = (f(u1) - f(u0)) / (u1 - u0)
    xi = fp_inverse(slope)
    return (f(u0) - slope * u0 + f(xi) - slope * xi) / 2.0, slope


def segment_table(kind: str) -> np.ndarray:
    """``(a0, a1)`` of each segment of the firmware's ``"atan"`` or ``"asin"`` table.

    On segment ``k`` (``[u0, u1)``, where the float32 bit pattern of ``u``
    shifted right by ``23 - bits`` is ``k`` past that of ``2**SEGMENT_EXP``),
    ``atan(u)`` (``u`` in ``[0, 1]``) or ``asin(u)`` (``u`` in ``[0, 1/sqrt(2)]``)
    is ``a0 + a1 * u``, the minimax line.
    """
    bits = {"atan": ATAN_BITS, "asin": ASIN_BITS}[kind]
    top = 1.0 if kind == "atan" else math.sqrt(0.5) * (1.0 + 2.0**-20)
    f = math.atan if kind == "atan" else math.asin
    # where f' = slope: 1 / (1 + xi^2) for atan, 1 / sqrt(1 - xi^2) for asin
    fp_inverse = ((lambda s: math.sqrt(1.0 / s - 1.0)) if kind == "atan"
                  else (lambda s: math.sqrt(1.0 - s**-2)))
    rows = []
    k = 0
    while True:
        u0 = math.ldexp(1.0 + (k % (1 << bits)) / (1 << bits), SEGMENT_EXP + (k >> bits))
        if u0 > top:
            break
        if u0 == 1.0:  # atan(1) alone (|y| = |x|): the tangent there
            rows.append((math.pi / 4.0 - 0.5, 0.5))
            break
        u1 = u0 + math.ldexp(1.0, SEGMENT_EXP + (k >> bits) - bits)
        rows.append(_minimax_line(f, fp_inverse, u0, u1))
        k += 1
    return np.array(rows)


def _table_rows(name: str, table: np.ndarray) -> list[str]:
    return [f"const float {name}[{len(table)}][2] PROGMEM = {{",
            *(f"    {{{_floats(row)}}}," for row in table), "};"]


def _ik_rows(robot: Robot) -> list[str]:
    """One C initialiser of ``ik_leg_t`` per leg (see ik.c)."""
    clamp = 1.0 + ACOS_CLAMP_FLOAT
    b, c = robot.femur, robot.tibia
    rows = []
    for leg in range(robot.n_legs):
        gamma = math.remainder(float(robot.mount_angles[leg]), 2.0 * math.pi)
        hip = robot.hip_positions[leg]
        # |cos alpha| <= clamp as a range of d2 (the triangle inequality, the
        # same test as |cos c| <= clamp); d2 > 0 as well, at the hip no angle
        d2_lo = max(b * b + c * c - clamp * 2.0 * b * c, float(np.finfo(np.float32).tiny))
        d2_hi = b * b + c * c + clamp * 2.0 * b * c
        values = [hip[0], hip[1], hip[2], gamma, robot.coxa,
                  b * b + c * c, b * b - c * c, (b - c) ** 2, (b + c) ** 2,
                  d2_lo, d2_hi, 1.0 / (2.0 * b * c)]
        # the hip angle's octant (y < 0, x < 0, |y| > |x|) as its base angle plus
        # the mount angle, wrapped to (-pi, pi] (ik.c's OCTANT_BASE)
        base = np.array([0.0, 0.5, 1.0, 0.5, 0.0, -0.5, -1.0, -0.5]) * math.pi + gamma
        base = np.where(base > math.pi, base - 2.0 * math.pi,
                        np.where(base <= -math.pi, base + 2.0 * math.pi, base))
        rows.append(f"    {{{_floats(np.array(values))},\n"
                    f"     {{{_ints(_float_order(robot.joint_limits[leg]))}}},\n"
                    f"     {{{_floats(base)}}}}},")
    return rows


def render_config(robot: Robot, servo_map: ServoMap) -> dict[str, str]:
    """Render the generated files: the robot's and its servos' constants for the C code.

    Parameters
    ----------
    robot : Robot
    servo_map : ServoMap
        Calibration of ``robot``'s servos.

    Returns
    -------
    dict of str to str
        ``config.h`` and ``config.c`` by name.

    Raises
    ------
    TypeError
        If ``servo_map`` is not a ServoMap or ``robot`` not a Robot.
    ValueError
        If ``servo_map`` is for another robot, or the robot has more than 15
        channels (PORTA and 7 bits of PORTC).
    """
    _check_servo_map(servo_map)
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a Robot, got {type(robot).__name__}")
    if servo_map.robot != robot:
        raise ValueError(f"servo_map is for {servo_map.robot!r}, not for robot {robot!r}")
    n_ch = servo_map.n_channels
    if n_ch > 15:
        raise ValueError(f"the firmware drives at most 15 channels, got {n_ch}")
    model = ATMEGA2560_INTERRUPT
    joint = np.argsort(servo_map.channels.ravel())  # joint (flat) of each channel
    gain = servo_map._gain.ravel()[joint]
    bias = servo_map._bias.ravel()[joint]
    lo = np.ceil(servo_map.pulse_range_us[..., 0].reshape(-1)[joint])
    hi = np.floor(servo_map.pulse_range_us[..., 1].reshape(-1)[joint])
    pins = ", ".join(f"X({c})" for c in range(n_ch))
    header = "\n".join([
        "/* Generated by pentapod_kin.firmware from a Robot and its ServoMap. */",
        "#ifndef CONFIG_H", "#define CONFIG_H", "",
        f"#define N_LEGS {robot.n_legs}u", f"#define N_CH {n_ch}u",
        f"#define PIN_TABLE {pins}",
        f"#define RISE_TICK {RISE_TICK}u", f"#define LEAD_TICKS {model.lead_ticks}u",
        f"#define GROUP_GAP_TICKS {model.group_gap_ticks}u",
        f"#define LIMP_FRAMES {LIMP_FRAMES}u", "",
        "extern const ik_leg_t IK_LEG[N_LEGS];",
        f"#define SEGMENT_EXP ({SEGMENT_EXP})", f"#define ATAN_BITS {ATAN_BITS}u",
        f"#define ASIN_BITS {ASIN_BITS}u",
        f"#define ATAN_SEGMENTS {len(segment_table('atan'))}u",
        f"#define ASIN_SEGMENTS {len(segment_table('asin'))}u",
        "extern const float ATAN_TABLE[ATAN_SEGMENTS][2]; /* in flash */",
        "extern const float ASIN_TABLE[ASIN_SEGMENTS][2]; /* in flash */",
        "extern const uint8_t CHANNEL_OF_JOINT[N_LEGS][3];",
        "extern const float SERVO_GAIN[N_CH], SERVO_BIAS[N_CH];",
        "extern const uint16_t PULSE_LO[N_CH], PULSE_HI[N_CH];", "", "#endif", ""])
    source = "\n".join([
        "/* Generated by pentapod_kin.firmware from a Robot and its ServoMap. */",
        "#include <avr/pgmspace.h>", '#include "firmware.h"', "",
        "const ik_leg_t IK_LEG[N_LEGS] = {", *_ik_rows(robot), "};",
        "const uint8_t CHANNEL_OF_JOINT[N_LEGS][3] = {",
        *(f"    {{{_ints(row)}}}," for row in servo_map.channels), "};",
        f"const float SERVO_GAIN[N_CH] = {{{_floats(gain)}}};",
        f"const float SERVO_BIAS[N_CH] = {{{_floats(bias)}}};",
        f"const uint16_t PULSE_LO[N_CH] = {{{_ints(lo)}}};",
        f"const uint16_t PULSE_HI[N_CH] = {{{_ints(hi)}}};", "",
        *_table_rows("ATAN_TABLE", segment_table("atan")),
        *_table_rows("ASIN_TABLE", segment_table("asin")), ""])
    return {"config.h": header, "config.c": source}


def write_project(robot: Robot, servo_map: ServoMap, out_dir: str | os.PathLike[str]) -> Path:
    """Write the firmware's C project into ``out_dir``, created if missing.

    ``make -C out_dir`` then builds ``firmware.elf`` with avr-gcc and avr-libc
    alone; the folder can be copied anywhere first.

    Parameters
    ----------
    robot : Robot
    servo_map : ServoMap
        Calibration of ``robot``'s servos.
    out_dir : str or path-like
        Folder to write into; existing files of the same names are replaced.

    Returns
    -------
    Path
        ``out_dir``.

    Raises
    ------
    TypeError, ValueError
        As :func:`render_config`; TypeError also if ``out_dir`` is not a path.
    """
    files = render_config(robot, servo_map)
    if not isinstance(out_dir, (str, os.PathLike)):
        raise TypeError(f"out_dir must be a path, got {type(out_dir).__name__}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    templates = resources.files(__package__).joinpath("templates")
    for name in TEMPLATES:
        (out / name).write_text(templates.joinpath(name).read_text(encoding="utf-8"),
                                encoding="utf-8")
    for name, text in files.items():
        (out / name).write_text(text, encoding="utf-8")
    return out
