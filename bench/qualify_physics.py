"""The report's qualification in physics, every case at full length, per servo class.

Every :data:`pentapod_kin.physics.qualification.CASES` case (12 headings 30 deg
apart for 1 m at 0.1 m/s, turning 90 deg both ways, the 10% incline, 20 mm
blocks closed loop with the kinematic terrain test's maneuver, its time
against flat ground and the checks the same maneuver fails on flat ground,
each single disabled leg crawling, the watchdog stop), closed loop on the
default robot, for DS3218, MG996R and SG90-class servos.
Prints one Markdown table row per case (a few minutes a servo)::

    python bench/qualify_physics.py [SERVO ...] [--servo-speed RAD_S] [--compliance]

``--servo-speed`` plans for servos that slower (``Robot(servo_speed=...)``;
5.236 rad/s is 0.2 s per 60 deg); ``--compliance`` feeds the servos' static
deflection forward (``closed_loop(..., compliance=True)``).
"""

import argparse
import dataclasses

import pentapod_kin as pk
from pentapod_kin.physics.qualification import CASES, run_case

COLUMNS = ("case", "planned", "achieved", "heading err deg", "roll/pitch deg",
           "slip max/median mm", "tracking deg", "peak torque N m", "stall stance s",
           "overspeed share", "result")


def row(name, run):
    s = run.summary()
    turning = abs(s["planned_turn_deg"]) > 30 and s["planned_distance_m"] < 0.05
    planned = (f"{s['planned_turn_deg']:.0f} deg" if turning
               else f"{s['planned_distance_m']:.3f} m")
    achieved = (f"{s['achieved_turn_deg']:.0f} deg" if turning
                else f"{s['achieved_distance_m']:.3f} m")
    heading = "-" if s["heading_error_deg"] is None else f"{s['heading_error_deg']:.1f}"
    failures = run.failures()
    cells = (name, planned, achieved, heading, f"{s['max_roll_pitch_deg']:.2f}",
             f"{s['slip_max_mm']:.1f} / {s['slip_median_mm']:.1f}",
             f"{s['stance_tracking_error_deg']:.2f}", f"{s['peak_torque_nm']:.2f}",
             f"{s['stall_time_stance_s']:.3f}", f"{s['overspeed_tick_share']:.2f}",
             "pass" if not failures else "FAIL: " + ", ".join(failures))
    return "| " + " | ".join(cells) + " |"


def main(servos, servo_speed=None, compliance=False):
    robot = pk.Robot() if servo_speed is None else pk.Robot(servo_speed=servo_speed)
    for servo in servos:
        print(f"\n{servo}, planned at {robot.servo_speed:.3f} rad/s\n\n| " + " | ".join(COLUMNS)
              + " |\n|" + "---|" * len(COLUMNS))
        for name in CASES:
            run = run_case(name, servo, robot=robot, compliance=compliance)
            print(row(name, run), flush=True)
            if name == "blocks-20mm":
                flat = run_case(dataclasses.replace(CASES[name], terrain=None), servo,
                                robot=robot, compliance=compliance)
                # which of the blocks' failures the maneuver has without the blocks
                checks = ", ".join(flat.failures()) or "pass"
                ratio = flat.progress(robot.body_radius) / run.progress(robot.body_radius)
                print(f"|  blocks time against flat ground: {ratio:.2f}"
                      f" (the rule: at most 1.25); the maneuver on flat ground: {checks} |",
                      flush=True)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("servos", nargs="*", default=["DS3218", "MG996R", "SG90"])
    parser.add_argument("--servo-speed", type=float, help="Robot.servo_speed, rad/s")
    parser.add_argument("--compliance", action="store_true",
                        help="feed the servos' static deflection forward")
    args = parser.parse_args()
    main(args.servos, args.servo_speed, args.compliance)
