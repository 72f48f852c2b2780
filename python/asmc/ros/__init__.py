"""asmc in a ROS 2 system (``pip install 'asmc[ros]'``): the controller as a
lifecycle node (:mod:`asmc.ros.node`, ``asmc-ros``), the simulation as a
ROS 2 robot (:mod:`asmc.ros.robot`, ``asmc-sim serve SCENARIO --ros``), and
the topics they share (:mod:`asmc.ros.topics`). See docs/robots.md.

Nothing here imports ROS 2 until it is used: ``import asmc.ros`` works
without it.
"""
