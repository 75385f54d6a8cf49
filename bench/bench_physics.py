"""Physics speed: simulated seconds per wall second, planner in the loop, beside bare mj_step.

The default robot walks 10 s forward at 0.1 m/s closed loop
(:func:`pentapod_kin.physics.closed_loop`: planner tick, contacts and
re-anchoring, servo targets, ten 1 ms physics steps a tick with the
recorder's contact, slip and torque bookkeeping; the ball feet rolling, and
again held still as point feet). In the same run the same
scene is stepped bare (``mujoco.mj_step`` only, servos holding the stand) for
as many steps. The numba compile is warmed up first. Run::

    python bench/bench_physics.py
"""

import time

import numpy as np

import pentapod_kin as pk
from pentapod_kin import physics
from pentapod_kin.gait import GaitParams, Planner

SECONDS, DT = 10.0, 0.01


def main() -> None:
    import mujoco

    robot = pk.Robot()
    commands = np.tile([0.1, 0.0, 0.0], (round(SECONDS / DT), 1))
    point_feet = GaitParams(foot_radius=0.0)
    physics.closed_loop(robot, commands[:50], DT)  # warm up numba and MuJoCo
    physics.closed_loop(robot, commands[:50], DT, params=point_feet)
    start = time.perf_counter()
    physics.closed_loop(robot, commands, DT)
    loop = time.perf_counter() - start
    start = time.perf_counter()
    physics.closed_loop(robot, commands, DT, params=point_feet)
    held = time.perf_counter() - start

    planner = Planner(robot, DT)
    start = time.perf_counter()
    for c in commands:
        planner.step(c)
    plan = time.perf_counter() - start

    scene = physics.build_scene(robot)
    model, data = scene.model, scene.data
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    data.ctrl[:] = data.qpos[scene.joint_qpos]
    steps = round(SECONDS / physics.scene.TIMESTEP)
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data)
    bare = time.perf_counter() - start
    print(f"closed loop (planner + physics + recording): {SECONDS / loop:6.1f} x real time "
          f"({loop:.2f} s for {SECONDS:g} s)")
    print(f"the same, point feet (no roll):              {SECONDS / held:6.1f} x real time")
    print(f"planner alone (no physics):                  {SECONDS / plan:6.1f} x real time")
    print(f"bare mj_step, same scene:                    {SECONDS / bare:6.1f} x real time "
          f"({steps} steps in {bare:.2f} s)")
    print(f"closed loop / bare: {loop / bare:.1f} times the bare stepping's wall time")


if __name__ == "__main__":
    main()
