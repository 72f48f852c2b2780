"""Run by franka-sim's own Python: its server of Franka's protocol bound to
127.0.0.1 (its command line binds every interface), with Franka's motion
limits and communication constraints enforced, no gripper. The arm's MJCF
comes from ``$FR3_MJCF``.

    python server.py
"""

import logging
import signal
import sys

from franka_sim import FrankaSimServer


def main() -> None:
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    server = FrankaSimServer(
        host="127.0.0.1", enable_gripper=False, enforce_comm_constraints=True, enforce_motion_limits=True
    )
    signal.signal(signal.SIGTERM, lambda *_: (server.stop(), sys.exit(0)))
    try:
        server.start()
    finally:
        server.stop()


if __name__ == "__main__":
    main()
