#!/usr/bin/python3
"""A duet study folder → the regime report: per-axis figures, regimes.md, claims.md, regimes.json
(analysis/README.md, "Regime report").

    /usr/bin/python3 analysis/regimes.py --study DIR [--out DIR/report] [--paper-dir paper_results]
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)  # the duet_analysis package beside this script, from any current directory

from duet_analysis.regimes import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(default_paper_dir=os.path.normpath(os.path.join(HERE, "..", "paper_results"))))
