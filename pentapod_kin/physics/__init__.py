"""The gait in MuJoCo: position servos, pinned contact settings, terrain, open and closed loop.

Needs the ``physics`` extra (``pip install '.[physics]'``: MuJoCo, Pillow for
GIFs and imageio-ffmpeg for MP4s). The package imports without it, and the servo model
(:mod:`~pentapod_kin.physics.servo_model`) works without it; MuJoCo is
imported when a scene is first built.

- :func:`servo_model`: a catalogue servo as a position loop clipped at its
  stall torque, back-EMF damping and reflected rotor inertia;
- :func:`build_scene`: :func:`pentapod_kin.models.to_mjcf` unchanged, plus
  the servos, the contact settings (:data:`CONTACT`: elliptic cone,
  impratio 10) and the ground of :mod:`pentapod_kin.terrain`;
- :func:`open_loop` and :func:`closed_loop`: a planned walk replayed, or a
  planner ticked against the simulator with foot contacts and the measured
  body pose fed back (and, optionally, the servos' static deflection fed
  forward, :class:`Compliance`);
- :class:`PhysicsRun`: per-tick arrays and :meth:`~PhysicsRun.summary`,
  :meth:`~PhysicsRun.failures` (the report's qualification, :data:`LIMITS`);
- :func:`render_animation`: an offscreen animation, GIF or MP4 by the file's
  suffix (:func:`render_gif` always GIF).

>>> from pentapod_kin.physics import servo_model
>>> servo_model("SG90").servo.name
'SG90'
"""

from .compliance import Compliance
from .render import ANIMATION_SUFFIXES, render_animation, render_frames, render_gif
from .results import LIMITS, PhysicsRun, stance_phases
from .runs import closed_loop, open_loop
from .scene import CONTACT, Scene, build_scene
from .servo_model import ServoModel, rated_step_time, servo_model

__all__ = ["ANIMATION_SUFFIXES", "CONTACT", "LIMITS", "Compliance", "PhysicsRun", "Scene",
           "ServoModel", "build_scene", "closed_loop", "open_loop", "rated_step_time",
           "render_animation", "render_frames", "render_gif", "servo_model", "stance_phases"]
