"""Holonomic gait planner and kinematic simulation, on flat or uneven ground.

Shape rule: a command is ``(vx, vy, wz)`` in the body frame (m/s, m/s, rad/s,
``wz > 0`` counter-clockwise); a body pose is ``(x, y, z, roll, pitch, yaw)``
in the world frame with rotation ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``; feet are
``(n_legs, 3)`` in the world frame, joint angles ``(n_legs, 3)``, masks
``(n_legs,)``. A :class:`Trajectory` stacks them over ``T + 1`` rows.

The walk is the report's (section 3.2, equation 13; section 3.7): stance feet
stay where they are on the ground while the body translates and rotates about
its centre over them; a foot about to leave its workspace is lifted, swung and
put down. What this planner adds:

- look-ahead: each tick, the workspace boundary distance along every stance
  foot's motion (at ground height and at swing height) gives the stance time
  it has left; a leg steps before it runs out;
- footholds: chords of the workspace along the foot's motion under the
  current command are searched, and the foothold starts the longest stance
  (in time) centred on the chord, not merely the neutral point;
- stepping: legs take turns two places apart (0, 2, 4, 1, 3), so steps
  spread evenly over the cycle and consecutive swings are never by
  neighbours; a leg lifts only if the stance feet left keep the centre of
  mass ``min_margin`` inside their hull, so stability decides whether one or
  two legs are in the air. A leg that cannot lift is helped by another
  stepping to where it best props the body up;
- swings at servo speed: each tick a swing foot advances along its path
  (lift, move, lower; body frame) as far as ``servo_speed`` allows; it
  rises and is lowered vertically in the world (held over its lift-off and
  touchdown points while low), so the body moving on neither scuffs it
  along the ground nor lands it beside its foothold;
- hard limits: the body's motion each tick is scaled down (bisection) until
  every stance foot is reachable (also at swing height, so it can always
  lift), inside the joint limits, no joint moves faster than
  ``servo_speed``, the stance margin holds and the next leg due to step can
  still lift. The achieved velocity reports the scale.

On uneven ground (``terrain=``, a vectorised ``height(x, y)``) footholds and
swings follow the ground, and the body keeps ``stand_height`` above the plane
fitted to the footholds (level, or tilted with it). With legs disabled the
others crawl (:mod:`pentapod_kin.gait.crawl`). Every tunable is a field of
:class:`GaitParams`.

The package, one concept a file: ``state`` (what is reported), ``params``
(the tunables), ``stability`` (margin, hull, sway target), ``ground``
(terrain queries), ``walk`` (the planner's working arrays), ``body_motion``
(how far the body may move), ``swing`` (swing paths and their bookkeeping),
``footholds`` (look-ahead and foothold choice), ``stepping`` and ``crawl``
(the stepping strategies), ``planner`` (one tick, orchestrated),
``standing`` (stand up, sit down), ``posture`` (the sit/stand state machine)
and ``simulate``.
"""

from .crawl import crawl_robot
from .params import GaitParams
from .planner import Planner
from .posture import Posture, PostureMachine
from .simulate import simulate
from .stability import convex_hull, support_margin
from .standing import sit_down, stand_up
from .state import GaitState, Trajectory

__all__ = ["GaitParams", "GaitState", "Planner", "Posture", "PostureMachine", "Trajectory",
           "convex_hull", "crawl_robot", "simulate", "sit_down", "stand_up", "support_margin"]
