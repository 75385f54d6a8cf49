"""Fixed gait scenarios, written out and compared: does a change keep the walk bit for bit?

Fifteen 600-tick ``simulate`` runs (six headings, a turn on the spot, a phone's changing
command, 20 mm blocks, a 10% incline, two crawls, a posed walk, the command watchdog and a
hexapod); their body, feet, angles and contacts go into one ``.npz``. Run the first command on
each checkout (a different ``PYTHONPATH``, or a different working tree), then compare::

    python bench/trajectory_scenarios.py write before.npz
    python bench/trajectory_scenarios.py write after.npz
    python bench/trajectory_scenarios.py compare before.npz after.npz

``compare`` prints each array that differs (its largest difference and first differing row)
and how many are bit for bit the same.
"""

import math
import sys

import numpy as np

import pentapod_kin as pk
from pentapod_kin import terrain
from pentapod_kin.gait import simulate

TICKS = 600
FIELDS = ("body", "feet", "angles", "contact")


def scenarios():
    """Name -> (robot, commands, simulate's keyword arguments)."""
    robot = pk.Robot()
    i = np.arange(TICKS)
    changing = np.stack([0.15 * np.cos(i / 50), 0.1 * np.sin(i / 70), 0.3 * np.sin(i / 90)], 1)

    def steady(vx, vy, wz):
        return np.tile([vx, vy, wz], (TICKS, 1))

    out = {}
    for deg in (0, 45, 90, 150, 210, 300):
        a = math.radians(deg)
        out[f"heading{deg}"] = (robot, steady(0.15 * math.cos(a), 0.15 * math.sin(a), 0.0), {})
    out["turn"] = (robot, steady(0.0, 0.0, 1.0), {})
    out["changing"] = (robot, changing, {})
    out["blocks"] = (robot, steady(0.1, 0.0, 0.0),
                     {"terrain": terrain.random_blocks(0.02, seed=0)})
    out["incline"] = (robot, steady(0.1, 0.0, 0.2), {"terrain": terrain.incline(0.1)})
    out["crawl0"] = (robot, steady(0.1, 0.0, 0.0), {"disabled_legs": (0,)})
    out["crawl3turn"] = (robot, steady(0.0, 0.0, 0.4), {"disabled_legs": (3,)})
    out["posed"] = (robot, steady(0.1, 0.05, 0.0),
                    {"poses": np.tile([0.01, 0.0, 0.01, 0.05, 0.0, 0.1], (TICKS, 1))})
    out["watchdog"] = (robot, steady(0.1, 0.0, 0.0), {"received": i < 200})
    out["hexapod"] = (pk.Robot(n_legs=6), changing, {})
    return out


def write(path):
    """Run every scenario and save its arrays to ``path``."""
    arrays = {}
    for name, (robot, commands, options) in scenarios().items():
        traj = simulate(robot, commands, **options)
        for field in FIELDS:
            arrays[f"{name}.{field}"] = np.asarray(getattr(traj, field))
    np.savez(path, **arrays)
    print(f"wrote {len(arrays)} arrays of {len(arrays) // len(FIELDS)} scenarios to {path}")


def compare(path_a, path_b):
    """Print how the arrays of two ``write`` files differ."""
    a, b = np.load(path_a), np.load(path_b)
    same = 0
    for key in a.files:
        x, y = a[key], b[key]
        if x.shape != y.shape:
            print(f"{key}: shape {x.shape} against {y.shape}")
        elif np.array_equal(x, y, equal_nan=True):
            same += 1
        elif x.dtype == np.bool_:
            print(f"{key}: {int(np.sum(x != y))} of {x.size} differ")
        else:
            rows = np.abs(x - y).reshape(len(x), -1)
            first = int(np.argmax(np.any(rows > 0, axis=1)))
            print(f"{key}: largest difference {np.nanmax(rows):.3g}, first in row {first}")
    print(f"{same} of {len(a.files)} arrays bit for bit the same")


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "write":
        write(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "compare":
        compare(sys.argv[2], sys.argv[3])
    else:
        sys.exit("usage: trajectory_scenarios.py write OUT.npz | compare A.npz B.npz")
