"""Remote control: the command wire format, its stream decoder and the controller.

The report's robot is driven from a phone that sends translation and rotation
at 10 Hz or more (FU1) over a Bluetooth serial link that may drop and come
back. This module is the robot's end of that link:

- :func:`encode` packs one :class:`Command` into a 20-byte frame;
- :class:`Decoder` is fed arbitrary chunks of a byte stream (or one frame per
  message, :meth:`Decoder.feed_frame`), yields the valid commands, resynchronises
  after garbage and counts, never raises on, every kind of bad input;
- :class:`Controller` feeds the decoded commands to a gait planner at the
  planner's ``dt``, clips them to what the robot can do, passes "no fresh
  command" to the planner's watchdog (which stops the robot when commands stop
  coming), and sits the robot down and stands it up again;
- :func:`encode_pulse_frame` / :func:`decode_pulse_frame` are the frame that
  forwards servo pulse widths to a robot's microcontroller;
- :func:`encode_pose` / :class:`PoseDecoder` are the pose frame, a second
  frame type carrying the body's pose offset (layout in
  :mod:`pentapod_kin.remote.pose_frame`); the walk frame is unchanged, and
  :meth:`Controller.submit_pose` hands a decoded pose to the planner.

Command frame (all multi-byte fields little-endian)::

    byte  0      0xA5             sync
    byte  1      0x5A             sync
    byte  2      15               LEN: bytes 3..17
    byte  3      mode             0 stop, 1 stand, 2 sit, 3 walk
    bytes 4-5    seq              uint16, +1 per frame, wraps 65535 -> 0
    bytes 6-9    vx               float32, m/s, body frame (forward)
    bytes 10-13  vy               float32, m/s, body frame (left)
    bytes 14-17  wz               float32, rad/s, > 0 counter-clockwise
    bytes 18-19  crc              CRC-16/CCITT-FALSE of bytes 2..17

CRC-16/CCITT-FALSE: polynomial 0x1021, initial value 0xFFFF, no reflection,
no final xor (check value 0x29B1 for ASCII ``123456789``). A frame is valid when
its CRC matches, ``|vx|, |vy| <= MAX_WIRE_SPEED``, ``|wz| <= MAX_WIRE_TURN_RATE``,
all three are finite, the mode is known, and every velocity is zero in the
stop, stand and sit modes. Its sequence number must be newer than the last
accepted one: ``(seq - last) mod 65536`` in ``1 .. 32767``; 0 is a repeat and
``32768 .. 65535`` stale. After ``session_timeout`` seconds without an accepted
frame any sequence number starts a new session (the sender restarted).

Shape rule: a velocity is ``(vx, vy, wz)``, shape ``(3,)``, body frame, SI.
"""

from .controller import Controller, Posture
from .decoder import Decoder, DecoderCounts
from .frame import (
    COMMAND_FRAME_SIZE,
    COMMAND_SYNC,
    MAX_WIRE_SPEED,
    MAX_WIRE_TURN_RATE,
    Command,
    Mode,
    crc16_ccitt_false,
    encode,
)
from .pose_frame import (
    MAX_WIRE_SHIFT,
    MAX_WIRE_TILT,
    MAX_WIRE_YAW,
    POSE_FRAME_SIZE,
    POSE_SYNC,
    PoseCommand,
    PoseDecoder,
    encode_pose,
)
from .pulse_frame import PULSE_SYNC, decode_pulse_frame, encode_pulse_frame

__all__ = [
    "COMMAND_FRAME_SIZE",
    "COMMAND_SYNC",
    "MAX_WIRE_SPEED",
    "MAX_WIRE_SHIFT",
    "MAX_WIRE_TILT",
    "MAX_WIRE_TURN_RATE",
    "MAX_WIRE_YAW",
    "POSE_FRAME_SIZE",
    "POSE_SYNC",
    "PULSE_SYNC",
    "Command",
    "Controller",
    "Decoder",
    "DecoderCounts",
    "Mode",
    "PoseCommand",
    "PoseDecoder",
    "Posture",
    "crc16_ccitt_false",
    "decode_pulse_frame",
    "encode",
    "encode_pose",
    "encode_pulse_frame",
]
