#!/usr/bin/python3
"""Replays exported duet trajectories through an independent Panda model and checks them (analysis/README.md).

    /usr/bin/python3 analysis/replay.py [--instances FILE ...] [--results FILE ...] [--json OUT] TRAJ_DIR_OR_FILES...
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)  # the duet_analysis package beside this script, from any current directory

from duet_analysis.replay import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
