#!/usr/bin/python3
"""paper_results/beyond: SEARCH-L and MAKESPAN against the paper's methods, the duration model's
accuracy, and three arms against two (analysis/duet_analysis/beyond.py; docs/beyond.md).

    /usr/bin/python3 analysis/beyond.py --out DIR [--model M --check C] [--k300 DIR] [--regimes DIR] [--three DIR]
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # the duet_analysis package beside this script

from duet_analysis.beyond import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
