"""semmap on a robot: recorded bags (:mod:`semmap.ros.ingest`, through rosbags, ROS 1 and
ROS 2) and a live ROS 1 node (:mod:`semmap.ros.node`, on Debian's rospy).

The submodules are imported by the commands that use them: :mod:`semmap.ros.node` needs
rospy, which only the system Python has (see :mod:`semmap.ros.rospath`)."""
