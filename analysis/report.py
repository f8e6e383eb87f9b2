#!/usr/bin/python3
"""Duet results files → tables, paired statistics, the claim check and figures (analysis/README.md).

    /usr/bin/python3 analysis/report.py --paper-dir paper_results --out DIR results-n12.jsonl ...
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)  # the duet_analysis package beside this script, from any current directory

from duet_analysis.report import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(default_paper_dir=os.path.normpath(os.path.join(HERE, "..", "paper_results"))))
