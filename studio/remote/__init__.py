"""The robot as its own process behind an MQTT broker (teachin-mqtt/1, see docs/mqtt.md).

:class:`MqttRobot` (the studio side) and :class:`RobotServer` (the robot side)
meet on ``teachin/v1/{cell}/...``; without a broker the studio keeps using the
in-process simulator and needs none of this.
"""

from studio.remote.client import MqttRobot, RobotUnavailable, connect_robot
from studio.remote.server import RobotServer

__all__ = ["MqttRobot", "RobotServer", "RobotUnavailable", "connect_robot"]
