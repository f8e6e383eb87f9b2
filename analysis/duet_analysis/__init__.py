"""Duet's analysis: results files → the paper's Table I and II, paired statistics, the headline
claim check and Fig. 7 and 8 (Ahn, Kim, Nam, ICRA 2022, Section V). See analysis/README.md."""

from .results import Dataset, InputError, Run, load_paper_table, load_paper_tables, load_results

__all__ = ["Dataset", "InputError", "Run", "load_paper_table", "load_paper_tables", "load_results"]
