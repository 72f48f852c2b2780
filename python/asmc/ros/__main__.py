"""``python -m asmc.ros``: the node (:func:`asmc.ros.node.main`)."""

import sys

from asmc.ros.node import main

if __name__ == "__main__":
    sys.exit(main())
