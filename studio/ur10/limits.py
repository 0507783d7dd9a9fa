"""What a program may command a UR-10 (CB3): speeds, accelerations and payload, in one place.

The exported URScript program and the RTDE back end scale the same full speeds by a
fraction; a first run goes at :data:`FIRST_RUN_SPEED` of them.
"""

from __future__ import annotations

import math

#: ``--speed 1``: the leading joint at the UR-10's slowest joint limit (base and shoulder,
#: 2.16 rad/s), so every joint stays within its own; the TCP at 1 m/s.
MOVEJ_SPEED = 2.16
MOVEJ_ACCELERATION = 4.0
MOVEL_SPEED = 1.0
MOVEL_ACCELERATION = 2.0
#: A cautious fraction of the full speeds for a first run on a real arm.
FIRST_RUN_SPEED = 0.25
#: The UR-10's rated payload, kg.
MAX_PAYLOAD = 10.0

#: The UR-10 (CB3) joint speed limits, rad/s: 120 deg/s for base and shoulder, 180 deg/s for
#: the elbow and the wrists (Universal Robots, UR10 technical specifications). The URDF's
#: own limits (2.16, 2.16, 3.15, 3.2, 3.2, 3.2) are a little above these.
JOINT_SPEED_LIMITS = tuple(math.radians(v) for v in (120.0, 120.0, 180.0, 180.0, 180.0, 180.0))
#: Joint acceleration limits, rad/s^2. The arm itself has none (only torque limits): this is
#: the value Universal Robots' MoveIt configuration (ur_moveit_config, joint_limits.yaml)
#: gives every joint for time parameterisation, "chosen conservatively"; PolyScope's movej
#: accelerations are of the same order (our exported programs use MOVEJ_ACCELERATION).
JOINT_ACCELERATION_LIMITS = (5.0,) * 6
