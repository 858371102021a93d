"""How the venv reaches Debian's ROS 1 Python packages.

Debian builds rospy and the message packages (``python3-rospy``, ``python3-nav-msgs``,
...) for the system Python, into ``/usr/lib/python3/dist-packages``; semmap's venv runs
another 3.11 build (same ABI), which does not see that folder.  :func:`import_rospy`
*appends* it (or ``$SEMMAP_ROS_PYTHONPATH``, a ``:``-separated list) to ``sys.path`` of
the process that needs ROS, the ``semmap ros`` node and its tests, so the venv's own
packages (numpy, PyYAML, ...) still come first and nothing is installed into the venv.
"""

from __future__ import annotations

import os
import sys
from types import SimpleNamespace

from kb.errors import SemmapError

__all__ = ["RosError", "import_rospy", "DEFAULT_PATH"]

DEFAULT_PATH = "/usr/lib/python3/dist-packages"


class RosError(SemmapError):
    """ROS is not installed, no master answers, or a message cannot be used."""


def import_rospy() -> SimpleNamespace:
    """rospy and the message modules the node uses, as one namespace.

    Raises:
        RosError: rospy or a message package is not installed.
    """
    for folder in os.environ.get("SEMMAP_ROS_PYTHONPATH", DEFAULT_PATH).split(os.pathsep):
        if folder and folder not in sys.path:
            sys.path.append(folder)
    try:
        import rosgraph
        import rospy
        from geometry_msgs.msg import Point, PoseStamped, PoseWithCovarianceStamped
        from nav_msgs.msg import OccupancyGrid
        from sensor_msgs.msg import LaserScan
        from std_msgs.msg import ColorRGBA, String
        from visualization_msgs.msg import Marker, MarkerArray
    except ImportError as exc:
        raise RosError(f"ROS 1 for Python is not installed ({exc}): run `make ros` (Debian's python3-rospy and "
                       "message packages)") from None
    return SimpleNamespace(rospy=rospy, rosgraph=rosgraph, Point=Point, PoseStamped=PoseStamped,
                           PoseWithCovarianceStamped=PoseWithCovarianceStamped, OccupancyGrid=OccupancyGrid,
                           LaserScan=LaserScan, ColorRGBA=ColorRGBA, String=String, Marker=Marker,
                           MarkerArray=MarkerArray)
