"""``pk.forward`` against Pinocchio on the exported URDF, in the same run (not a test).

Run from the repository root with the ``reference`` extra installed::

    python bench/bench_models.py            # --poses 200000 --repeat 5

Both sides compute every foot of the default robot from joint angles:

- **one pose**: one ``pk.forward(robot, angles)`` call on a ``(5, 3)`` pose, against
  one ``pinocchio.forwardKinematics(model, data, q)`` plus
  ``pinocchio.updateFramePlacements(model, data)`` on the model built from
  ``models.to_urdf(robot)`` (the feet are then in ``data.oMf``; reading them out
  in Python is timed on a third line);
- **per pose over a batch**: one ``pk.forward`` call on ``(N, 5, 3)`` angles
  (Numba, on every core from 1024 poses), against the same two Pinocchio calls
  in a Python loop over the N joint vectors, the way a Python user calls
  Pinocchio (it has no batch call); and the NumPy baseline of
  :mod:`pentapod_kin.baselines` beside them.

Each figure is the best of ``--repeat`` rounds. The CPU is named by
:func:`pentapod_kin.benchmark.machine` (model name, family and model numbers), and the
load average is printed with it: the batch figure needs idle cores.
"""

import argparse
import os
import platform
import timeit

import numpy as np
import pinocchio as pin

import pentapod_kin as pk
from pentapod_kin import models
from pentapod_kin.baselines import NumpyKinematics
from pentapod_kin.benchmark import machine


def _best_ns(stmt, number: int, repeat: int) -> float:
    """Best time of one call of ``stmt`` in ns, over ``repeat`` rounds of ``number`` calls."""
    return min(timeit.repeat(stmt, number=number, repeat=repeat)) / number * 1e9


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=200_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    robot = pk.Robot()
    model = pin.buildModelFromXML(models.to_urdf(robot))
    data = model.createData()
    feet_frames = [model.getFrameId(f"leg{i}_foot") for i in range(robot.n_legs)]
    lim = robot.joint_limits
    rng = np.random.default_rng(0)
    angles = lim[..., 0] + rng.uniform(size=(args.poses, robot.n_legs, 3)) * (lim[..., 1]
                                                                             - lim[..., 0])
    q = models.to_joint_positions(robot, angles)
    one, one_q = angles[0].copy(), q[0].copy()
    numpy_baseline = NumpyKinematics(robot)

    def pin_one(x: np.ndarray = one_q) -> None:
        pin.forwardKinematics(model, data, x)
        pin.updateFramePlacements(model, data)

    def pin_one_read(x: np.ndarray = one_q) -> np.ndarray:
        pin_one(x)
        return np.array([data.oMf[f].translation for f in feet_frames])

    def pin_loop() -> None:
        for x in q:
            pin.forwardKinematics(model, data, x)
            pin.updateFramePlacements(model, data)

    pin_one_read()
    assert np.abs(pin_one_read() - pk.forward(robot, one)).max() < 1e-12
    pk.forward(robot, angles)  # compile and warm the thread pool

    pk_one = _best_ns(lambda: pk.forward(robot, one), 20_000, args.repeat)
    pin_1 = _best_ns(pin_one, 20_000, args.repeat)
    pin_1_read = _best_ns(pin_one_read, 20_000, args.repeat)
    pk_batch = _best_ns(lambda: pk.forward(robot, angles), 1, args.repeat) / args.poses
    np_batch = _best_ns(lambda: numpy_baseline.forward(angles), 1, args.repeat) / args.poses
    pin_batch = _best_ns(pin_loop, 1, min(args.repeat, 3)) / args.poses

    print(f"CPU: {machine()}; Python {platform.python_version()}, NumPy {np.__version__}, "
          f"Pinocchio {pin.__version__}; default robot (5 legs, 15 joints), best of "
          f"{args.repeat} rounds; load average {os.getloadavg()[0]:.1f}")
    print("one pose (ns per call):")
    print(f"  pk.forward                                   {pk_one:10.0f}")
    print(f"  pinocchio forwardKinematics + updateFrames   {pin_1:10.0f}   "
          f"{pin_1 / pk_one:.2f}x pk.forward")
    print(f"  ... and reading the 5 feet out of data.oMf   {pin_1_read:10.0f}   "
          f"{pin_1_read / pk_one:.2f}x pk.forward")
    print(f"{args.poses} poses (ns per pose; Pinocchio in a Python loop, one pose a call):")
    print(f"  pk.forward, one batch call                   {pk_batch:10.1f}")
    print(f"  NumPy baseline (pentapod_kin.baselines)      {np_batch:10.1f}   "
          f"{np_batch / pk_batch:.1f}x pk.forward")
    print(f"  pinocchio forwardKinematics + updateFrames   {pin_batch:10.1f}   "
          f"{pin_batch / pk_batch:.1f}x pk.forward")


if __name__ == "__main__":
    main()
