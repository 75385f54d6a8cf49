"""Render the exported MJCF of the default robot with MuJoCo's offscreen renderer.

Needs the ``reference`` extra (``pip install '.[reference]'``) and, on a machine
without a display, OSMesa (Debian: ``apt-get install libosmesa6``)::

    MUJOCO_GL=osmesa python examples/render_model.py    # writes model_mujoco.png

The robot stands at the MJCF's ``stand`` keyframe (the neutral stance, feet on
the floor).
"""

import os

os.environ.setdefault("MUJOCO_GL", "osmesa")

import mujoco
from PIL import Image

import pentapod_kin as pk
from pentapod_kin import models

robot = pk.Robot()
model = mujoco.MjModel.from_xml_string(models.to_mjcf(robot, servo="MG996R"))
data = mujoco.MjData(model)
mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
mujoco.mj_forward(model, data)

camera = mujoco.MjvCamera()
camera.lookat[:] = (0.0, 0.0, 0.5 * robot.stand_height)
camera.distance, camera.azimuth, camera.elevation = 0.75, 125.0, -30.0
renderer = mujoco.Renderer(model, height=480, width=640)
try:
    renderer.update_scene(data, camera=camera)
    pixels = renderer.render()
finally:
    renderer.close()
Image.fromarray(pixels).save("model_mujoco.png")
print("wrote model_mujoco.png")
