"""The README's and docs/reproduction.md's reproduction tables are the committed files' numbers.

scripts/readme-tables.py prints them from paper_results/reproduction and reproduction-k300; every
block it prints must stand, verbatim, in docs/reproduction.md, and the headline claim's table in
README.md too.  A remade reproduction without remade tables fails here.
"""
import contextlib
import importlib.util
import io
import os

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")


def printed_blocks():
    spec = importlib.util.spec_from_file_location("readme_tables", os.path.join(ROOT, "scripts", "readme-tables.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    k30 = os.path.join(ROOT, "paper_results", "reproduction")
    k300 = os.path.join(ROOT, "paper_results", "reproduction-k300")
    blocks = {}
    for name, call in (("table K = 30", lambda: module.table(k30)), ("table K = 300", lambda: module.table(k300)),
                       ("statistics", lambda: module.stats(k30, k300)), ("claim", lambda: module.claim(k30, k300))):
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            call()
        blocks[name] = out.getvalue().strip()
    return blocks


def test_the_reproduction_tables_are_the_committed_numbers():
    text = open(os.path.join(ROOT, "docs", "reproduction.md"), encoding="utf-8").read()
    for name, block in printed_blocks().items():
        assert block in text, f"docs/reproduction.md: the {name} block differs from scripts/readme-tables.py's"


def test_the_front_page_claim_is_the_committed_claim():
    text = open(os.path.join(ROOT, "README.md"), encoding="utf-8").read()
    assert printed_blocks()["claim"] in text, "README.md: the headline table differs from the committed claim"


def test_the_front_page_is_a_front_page():
    lines = open(os.path.join(ROOT, "README.md"), encoding="utf-8").read().splitlines()
    assert len(lines) <= 300, f"README.md has {len(lines)} lines (at most 300)"
