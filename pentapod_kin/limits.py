"""The package's size and rate limits, in one place.

Every entry point (the command line, :meth:`Robot.from_dict
<pentapod_kin.robot.Robot.from_dict>` and the robot file loader,
:func:`pentapod_kin.gait.simulate`, :func:`pentapod_kin.design.sweep`, the
workspace plot, the animation writer and the teleop server) checks the sizes
that drive its work against these limits *before* it starts, and refuses a
value beyond them with one line naming the value and the accepted range (see
:mod:`pentapod_kin._scalars` for the rule). Each limit is sized so that a
legitimate use is never refused and a hostile or mistyped one cannot exhaust
the machine's time or memory.

Speeds have the command frame's own limits,
:data:`pentapod_kin.remote.MAX_WIRE_SPEED` (2 m/s) and
:data:`~pentapod_kin.remote.MAX_WIRE_TURN_RATE` (2 pi rad/s); a command within
them but beyond what the robot can do walks as fast as the robot can.
"""

from __future__ import annotations

__all__ = [
    "CLIENT_TIMEOUT_S",
    "CONTROL_IDLE_S",
    "HTTP_TIMEOUT_S",
    "LONG_RUN_TICKS",
    "MAX_ANIMATION_FRAMES",
    "MAX_CONNECTIONS",
    "MAX_CONNECTIONS_PER_ADDRESS",
    "MAX_DESIGN_DURATION",
    "MAX_FPS",
    "MAX_GRID_POINTS",
    "MAX_JSON_BYTES",
    "MAX_JSON_DEPTH",
    "MAX_JSON_INT_DIGITS",
    "MAX_LEGS",
    "MAX_LENGTH",
    "MAX_MESSAGE_BYTES",
    "MAX_SIM_DT",
    "MAX_SWEEP_DESIGNS",
    "MAX_TELEOP_DT",
    "MAX_TICKS",
    "MAX_TRAJECTORY_BYTES",
    "MIN_DESIGN_DURATION",
    "MIN_LENGTH",
    "MIN_FPS",
    "MIN_SIM_DT",
    "MIN_TELEOP_DT",
    "TELEOP_DT_HEADROOM",
]

#: Most legs a robot may have: far beyond any walking robot, and small enough
#: that deriving a robot's defaults and planning its walk stay quick.
MAX_LEGS = 64

#: Longest body radius and leg segment (coxa, femur, tibia) of a robot, metres:
#: seven times the default leg. Deriving a robot's default stance searches a
#: 1 mm grid over the leg's reach, under a second for 64 such legs.
MAX_LENGTH = 1.0

#: Shortest body radius and leg segment, metres: a millimetre, far below any
#: real leg. Much shorter, the kinematics' fixed tolerances (the boundary's
#: 1e-6 m) are no longer small against the leg, and the default stance's
#: arithmetic overflows (a femur of 1e-302 m).
MIN_LENGTH = 1e-3

#: Largest robot (or servo map) JSON file read, bytes. A 64-leg robot with every
#: array written out is about 20 kB.
MAX_JSON_BYTES = 1 << 20

#: Deepest nesting of arrays and objects in such a file; the deepest field of a
#: robot (``joint_limits``) is 3 deep inside the top-level object.
MAX_JSON_DEPTH = 16

#: Most digits of an integer in such a file: every count the package reads
#: fits in far fewer, and a longer one is refused before it becomes a number.
MAX_JSON_INT_DIGITS = 18

#: Most ticks of one simulated walk. :func:`pentapod_kin.gait.simulate` holds
#: the whole trajectory in memory: one million ticks are 2.8 hours of robot
#: time at the default ``dt = 0.01`` and, for the default five-legged robot,
#: under 400 MB.
MAX_TICKS = 1_000_000

#: Most memory a simulated trajectory may take, bytes (about 375 bytes a tick
#: for five legs, 3.7 kB for 64): a many-legged robot reaches this before
#: :data:`MAX_TICKS`.
MAX_TRAJECTORY_BYTES = 1 << 30

#: A simulation of this many ticks or more says it will take a while and shows
#: its progress (the planner runs a few thousand ticks a second).
LONG_RUN_TICKS = 30_000

#: The accepted control tick of ``simulate``, seconds: a finer tick is no more
#: accurate (servos are commanded at 50 Hz), a coarser one steps the planner
#: too far per tick for its swing and servo-speed limits.
MIN_SIM_DT = 1e-4
MAX_SIM_DT = 0.1

#: The accepted animation frame rates, frames per second, and the most frames
#: one animation may have (3,000 frames: 200 s of walk at the default 15 fps;
#: each frame takes tens of milliseconds to draw).
MIN_FPS = 1.0
MAX_FPS = 60.0
MAX_ANIMATION_FRAMES = 3000

#: Most points of one grid that the workspace plot (each leg counted) or a
#: terrain's height map evaluates: the default robot's maps at 1.1 mm, half
#: the default step, take about 420 MB at this limit.
MAX_GRID_POINTS = 2_000_000

#: Most designs one design sweep evaluates: each walks for seconds of simulated
#: time, so 10,000 designs already take hours.
MAX_SWEEP_DESIGNS = 10_000

#: The accepted control period of the teleop server, seconds. Below
#: ``MIN_TELEOP_DT`` (500 Hz) no machine keeps up with the planner and the
#: network; above ``MAX_TELEOP_DT`` (10 Hz) the 0.25 s command watchdog would
#: act on one or two ticks.
MIN_TELEOP_DT = 0.002
MAX_TELEOP_DT = 0.1

#: Shortest and longest walk that measures a design's speed, seconds: the speed
#: is the mean over the walk's second half, and a shorter walk holds only the
#: start-up; a design walks several times per heading, so ten minutes each
#: (thirty times the default) is already an hour per design.
MIN_DESIGN_DURATION = 1.0
MAX_DESIGN_DURATION = 600.0

#: Largest WebSocket message the teleop server reads, bytes; a bigger one
#: closes its connection. A command frame is 20 bytes: anything between is
#: dropped and counted.
MAX_MESSAGE_BYTES = 1024

#: Connections one client address may hold on the teleop server at once: a
#: browser opens up to six for a page, plus the WebSocket; more from one
#: address are closed at once.
MAX_CONNECTIONS_PER_ADDRESS = 16

#: Connections the teleop server holds at once, from every address together.
MAX_CONNECTIONS = 128

#: Seconds a teleop connection may take to send its request headers and, for
#: the WebSocket, finish the handshake; an HTTP connection is closed this long
#: after it opened (a browser reconnects for the next file it needs).
HTTP_TIMEOUT_S = 10.0

#: Seconds without a frame after which the controlling teleop client loses
#: control to a client that waits (a phone put down, a page left open).
CONTROL_IDLE_S = 30.0

#: Seconds a teleop client may leave the server's pings unanswered before it
#: is disconnected; the server pings every third of that.
CLIENT_TIMEOUT_S = 10.0

#: The teleop server also times the planner's warm-up ticks on this machine and
#: refuses a ``dt`` shorter than this many times the mean tick: the rest of the
#: period serves the clients.
TELEOP_DT_HEADROOM = 4.0
