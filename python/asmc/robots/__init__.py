"""Real arms through their own protocols (extras: ``pip install 'asmc[franka]'``).

- :mod:`asmc.robots.franka`: a Franka (FR3, Panda) through libfranka's
  Python bindings (``pylibfranka``), joint-velocity control at 1 kHz around
  :class:`asmc.Driver`.
- :mod:`asmc.robots.franka_sim`: ``franka-sim``, a server of Franka's
  protocol on MuJoCo, in an environment of its own, started on 127.0.0.1.
- :mod:`asmc.robots.virtual`: a virtual plate that turns a measured tool
  pose into a wrench, where the robot has no sensor (a test fixture).
"""
