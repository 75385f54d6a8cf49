"""How close to its limits the physics crawl sits: each single disabled leg, perturbed.

As ``bench/physics_spread.py`` does for the incline: every crawl case
(8 s at 0.1 m/s, then 4 s at 0.5 rad/s) at friction 0.88, 0.9 and 0.92 and
0.98, 1 and 1.02 of its length, closed loop with the qualification's crawl
gait (:func:`~pentapod_kin.physics.qualification.run_case`); prints, per
disabled leg, how many of the nine runs qualify, and the worst of their tilt
and slips::

    python bench/crawl_spread.py
"""

from pentapod_kin.physics.qualification import CASES, run_case

FRICTIONS = (0.88, 0.9, 0.92)
LENGTHS = (0.98, 1.0, 1.02)


def main():
    total = 0
    for leg in range(5):
        case = CASES[f"crawl-leg{leg}"]
        runs = [run_case(case, seconds=case.seconds * length, friction=friction)
                for friction in FRICTIONS for length in LENGTHS]
        passed = sum(not run.failures() for run in runs)
        total += passed
        s = [run.summary() for run in runs]
        tilt = max(x["max_roll_pitch_deg"] for x in s)
        largest = max(x["slip_max_mm"] for x in s)
        median = [x["slip_median_mm"] for x in s]
        planned = [x["planned_distance_m"] for x in s]
        print(f"leg {leg} disabled: {passed} of {len(runs)} qualify; tilt at most {tilt:.2f} deg, "
              f"slip at most {largest:.1f} mm, median {min(median):.2f}-{max(median):.2f} mm; "
              f"planned {min(planned):.3f}-{max(planned):.3f} m", flush=True)
    print(f"{total} of {5 * len(FRICTIONS) * len(LENGTHS)} qualify")


if __name__ == "__main__":
    main()
