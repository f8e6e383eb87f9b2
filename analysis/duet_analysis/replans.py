"""Replan causes (`replans.md` and the report's section): why motion planning failed, and where.

Every replan of a motion run (docs/design.md §6) has an entry in the record's `replan_log` with its cause
(results.REPLAN_CAUSES) and, for "collision", each IK solution's first contact. Records without a
log (older results files, task level) still load; their replans count as "not logged". Newer
collision entries also carry the failure atlas (`contacts`: which piece of the arm touched which
part of the scene first, and `nearest`: the colliding solution nearest the arm's configuration),
tabulated in the "Failure atlas" section when any entry has it.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import numpy as np

from .results import REPLAN_CAUSES, Dataset, ReplanEntry
from .tables import DASH

CAUSE_TITLES = {"unreachable": "unreachable", "collision": "collision (most frequent blocker)",
                "no_path": "no path", "injected": "injected"}
BLOCKER_TITLES = {"shelf": "shelf", "other_arm": "other arm", "self": "self", "objects": "object"}
BINS = 5  # five bands across the width (0.22 m for the paper's 1.1 m) and five of depth (0.10 m of 0.5 m)
DEFAULT_SHELF = (1.1, 0.5)  # the paper preset's width and depth (docs/design.md §3), when no header has a shelf


# The failure atlas's columns: what the arm's piece touched, grouped (docs/formats.md, replan_log).
# "walls" are the left, right and back walls with their front edges; "ceiling" has its front edge;
# "objects" are all object ids together; "other arm" any "robot j"; "self" another piece of the
# same arm (or what it carries). "other" (shown only when used) takes words of none of these.
ATLAS_COLUMNS = ("floor", "front edge of the floor", "walls", "ceiling", "table", "objects", "other arm", "self")
ATLAS_OTHER = "other"
ATLAS_PIECES = tuple(f"link {i}" for i in range(8)) + ("hand", "finger", "carried object")
_WALLS = ("left wall", "right wall", "back wall")
_FRONT = "front edge of the "


def split_contact(contact: str) -> Tuple[str, str]:
    """ "link 5 / front edge of the floor" -> ("link 5", "front edge of the floor")."""
    piece, _, what = contact.partition(" / ")
    return piece, what


def atlas_column(what: str) -> str:
    """The atlas column of what a piece touched (ATLAS_COLUMNS, or ATLAS_OTHER)."""
    if what == "floor" or what == _FRONT + "floor":
        return what
    bare = what[len(_FRONT):] if what.startswith(_FRONT) else what
    if bare in _WALLS:
        return "walls"
    if bare == "ceiling":
        return "ceiling"
    if what == "table":
        return "table"
    if re.fullmatch(r"object \d+", what):
        return "objects"
    if re.fullmatch(r"robot \d+", what):
        return "other arm"
    if what in ATLAS_PIECES or re.fullmatch(r"link \d+", what):
        return "self"
    return ATLAS_OTHER


def _piece_order(piece: str) -> Tuple[int, str]:
    return (ATLAS_PIECES.index(piece), "") if piece in ATLAS_PIECES else (len(ATLAS_PIECES), piece)


@dataclass
class Atlas:
    """First contacts by (piece, column) over collision replans: `replans` entries counted, `total`
    contacts in all."""

    counts: Dict[str, Dict[str, int]] = field(default_factory=dict)  # piece -> column -> count
    replans: int = 0

    def add(self, contact: str, n: int) -> None:
        piece, what = split_contact(contact)
        row = self.counts.setdefault(piece, {})
        col = atlas_column(what)
        row[col] = row.get(col, 0) + n

    @property
    def total(self) -> int:
        return sum(sum(row.values()) for row in self.counts.values())

    def pieces(self) -> List[str]:
        return sorted(self.counts, key=_piece_order)

    def columns(self) -> List[str]:
        used = any(ATLAS_OTHER in row for row in self.counts.values())
        return list(ATLAS_COLUMNS) + ([ATLAS_OTHER] if used else [])

    def share(self, piece: Optional[str], column: Optional[str]) -> float:
        """A cell's share of all counted contacts in % (None: the row's or column's total)."""
        total = self.total
        rows = [self.counts.get(piece, {})] if piece is not None else list(self.counts.values())
        n = sum(row.get(column, 0) if column is not None else sum(row.values()) for row in rows)
        return 100.0 * n / total if total else 0.0


@dataclass
class FailureAtlas:
    contacts: Atlas  # every colliding solution's first contact (replan_log[].contacts)
    nearest: Atlas  # one per replan: the nearest colliding solution's (replan_log[].nearest.contact)
    collision_replans: int  # collision replans in logged records
    without_contacts: int  # of those, entries without "contacts" (an older build, or no counts)


def _collision_entries(data: Dataset) -> List[ReplanEntry]:
    return [e for r in data.runs if r.replan_log for e in r.replan_log if e.cause == "collision"]


def failure_atlas(data: Dataset) -> FailureAtlas:
    """The atlas over every collision replan of every run, all sizes and methods together."""
    contacts, nearest = Atlas(), Atlas()
    entries = _collision_entries(data)
    for e in entries:
        if e.contacts:
            contacts.replans += 1
            for key, n in e.contacts:
                contacts.add(key, n)
        if e.nearest is not None and e.nearest.contact:
            nearest.replans += 1
            nearest.add(e.nearest.contact, 1)
    return FailureAtlas(contacts, nearest, len(entries), sum(1 for e in entries if not e.contacts))


def _share(v: float) -> str:
    return DASH if v == 0 else f"{v:.1f}"


def _atlas_table(atlas: Atlas) -> List[str]:
    cols = atlas.columns()
    lines = ["| piece \\ touched | " + " | ".join(cols) + " | all |", "|---|" + "---:|" * (len(cols) + 1)]
    for piece in atlas.pieces():
        lines.append(f"| {piece} | " + " | ".join(_share(atlas.share(piece, c)) for c in cols) +
                     f" | {_share(atlas.share(piece, None))} |")
    lines.append("| all | " + " | ".join(_share(atlas.share(None, c)) for c in cols) + " | 100.0 |")
    return lines


def render_atlas(data: Dataset, heading: str = "##") -> List[str]:
    """The "Failure atlas" section's lines; none when no entry has contacts."""
    fa = failure_atlas(data)
    if fa.contacts.replans == 0:
        return []
    lines = [f"{heading} Failure atlas", "",
             f"What touched what first, over the collision replans' `contacts` (all sizes and methods together): "
             f"{fa.contacts.total} first contacts of the colliding IK solutions of {fa.contacts.replans} collision "
             f"replans. A row is the piece of the arm (or the object it carries), a column what it touched: the "
             f"shelf's floor, the floor's front edge (within the wall's thickness of the opening), the walls (left, "
             f"right and back, their front edges included), the ceiling (its front edge included), a place table, "
             f"the objects (all together), the other arm, or another piece of the same arm (self). A cell is its "
             f"share of all those first contacts, in %.", ""]
    if fa.without_contacts:
        lines += [f"{fa.without_contacts} of the {fa.collision_replans} collision replans carry no `contacts` "
                  f"(results of an older build) and are not counted.", ""]
    lines += _atlas_table(fa.contacts) + [""]
    if fa.nearest.replans:
        lines += [f"The nearest colliding solution's first contact (`nearest`: the one closest to the arm's "
                  f"configuration), one per replan, counted the same way over {fa.nearest.replans} collision "
                  f"replans; a cell is its share of them, in %.", ""]
        lines += _atlas_table(fa.nearest) + [""]
    return lines


@dataclass
class CauseCell:
    objects: int
    method: str
    label: str
    runs: int = 0
    replans: int = 0  # the records' `replans`
    not_logged: int = 0  # replans of records without replan_log
    causes: Dict[str, int] = field(default_factory=lambda: {c: 0 for c in REPLAN_CAUSES})
    blockers: Dict[str, int] = field(default_factory=dict)  # first contacts over the collision replans

    def top_blocker(self) -> Optional[Tuple[str, float]]:
        """The blocker with the most first contacts (ties: shelf, other arm, self, object) and its share."""
        total = sum(self.blockers.values())
        if total == 0:
            return None
        name = max(BLOCKER_TITLES, key=lambda b: (self.blockers.get(b, 0), -list(BLOCKER_TITLES).index(b)))
        return name, self.blockers.get(name, 0) / total


def cause_cells(data: Dataset) -> List[CauseCell]:
    cells = []
    for n in data.sizes():
        for m in data.methods_present():
            runs = data.group(n, m.name)
            if not runs:
                continue
            cell = CauseCell(n, m.name, m.label, runs=len(runs))
            for r in runs:
                cell.replans += r.replans
                if r.replan_log is None:
                    cell.not_logged += r.replans
                    continue
                for e in r.replan_log:
                    cell.causes[e.cause] += 1
                    if e.cause == "collision":
                        for b, k in e.blocker_totals().items():
                            cell.blockers[b] = cell.blockers.get(b, 0) + k
            cells.append(cell)
    return cells


def shelf_size(data: Dataset) -> Tuple[float, float]:
    """Width and depth of the shelf in the first header that has one."""
    for f in data.files:
        shelf = f.header.get("scene", {}).get("shelf") if isinstance(f.header.get("scene"), dict) else None
        if isinstance(shelf, dict):
            w, d = shelf.get("width"), shelf.get("depth")
            if all(isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0 for v in (w, d)):
                return float(w), float(d)
    return DEFAULT_SHELF


def location_bins(data: Dataset) -> Tuple[Dict[int, np.ndarray], np.ndarray, np.ndarray, Dict[int, int]]:
    """Per N: replan entries per (y band, x band), all methods together; the x and y band edges; and
    per N how many entries lie outside the shelf (counted in the nearest edge band)."""
    width, depth = shelf_size(data)
    xs = np.linspace(-width / 2, width / 2, BINS + 1)
    ys = np.linspace(0.0, depth, BINS + 1)
    grids: Dict[int, np.ndarray] = {}
    outside: Dict[int, int] = {}
    for n in data.sizes():
        grid = np.zeros((BINS, BINS), dtype=int)
        out = 0
        for r in (r for r in data.runs if r.objects == n and r.replan_log):
            for e in r.replan_log:
                i = min(BINS - 1, max(0, int(math.floor((e.x - xs[0]) / (xs[1] - xs[0])))))
                j = min(BINS - 1, max(0, int(math.floor((e.y - ys[0]) / (ys[1] - ys[0])))))
                out += not (xs[0] <= e.x <= xs[-1] and ys[0] <= e.y <= ys[-1])
                grid[j, i] += 1
        grids[n] = grid
        outside[n] = out
    return grids, xs, ys, outside


def _band(lo: float, hi: float) -> str:
    def f(v: float) -> str:
        v = 0.0 if abs(v) < 5e-13 else v
        return f"{v:.2f}".replace("-", "−")
    return f"{f(lo)} … {f(hi)}"


def _causes_cell(cell: CauseCell, cause: str) -> str:
    n = cell.causes[cause]
    if cause != "collision" or n == 0:
        return str(n)
    top = cell.top_blocker()
    return f"{n} ({DASH})" if top is None else f"{n} ({BLOCKER_TITLES[top[0]]} {top[1] * 100:.0f} %)"


def render_replans(data: Dataset, heading: str = "#") -> str:
    cells = cause_cells(data)
    logged = any(r.replan_log is not None for r in data.runs)
    lines = [f"{heading} Replan causes", ""]
    lines += ["Why motion planning failed, counted over every replan of every run (DESIGN §6), from the records' "
              "`replan_log`. **unreachable**: no IK solution inside the joint limits for any grasp candidate; "
              "**collision**: solutions exist but every one collides, and the most frequent blocker is the one that "
              "was the first contact of the most solutions, summed over the cell's collision replans (shelf, "
              "other arm, self, or an object), with its share of those first contacts; **no path**: a goal, but "
              "no RRTConnect path within the iteration budget; **injected**: a test's failure model.", ""]
    if not logged:
        lines += ["These results carry no `replan_log` (older results files, or task level): the causes are not "
                  "known.", ""]
        return "\n".join(lines)
    any_unlogged = any(c.not_logged for c in cells)
    head = ["N", "method", "runs", "replans"] + [CAUSE_TITLES[c] for c in REPLAN_CAUSES]
    align = ["---:", "---", "---:", "---:"] + ["---" if c == "collision" else "---:" for c in REPLAN_CAUSES]
    if any_unlogged:
        head.append("not logged")
        align.append("---:")
    lines += ["| " + " | ".join(head) + " |", "|" + "|".join(align) + "|"]
    for c in cells:
        row = [str(c.objects), c.label, str(c.runs), str(c.replans)] + [_causes_cell(c, x) for x in REPLAN_CAUSES]
        if any_unlogged:
            row.append(str(c.not_logged))
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    if any_unlogged:
        lines += ["\"not logged\": replans of records without `replan_log` (results of an older build).", ""]
    grids, xs, ys, outside = location_bins(data)
    width, depth = xs[-1] - xs[0], ys[-1]
    lines += [f"{heading}# Where the failed objects stand", "",
              f"Replan entries per bin of the failed object's position (x, y), all methods together: x across the "
              f"shelf's {width:g} m width in {BINS} bands of {width / BINS:.2f} m, y into its {depth:g} m depth in "
              f"{BINS} bands of {depth / BINS:.2f} m (y = 0 is the open front; the back wall is at the top, as seen "
              f"from above with the robots below).", ""]
    for n, grid in grids.items():
        lines += [f"N = {n}: {int(grid.sum())} replan entries" +
                  (f" ({outside[n]} outside the shelf, counted in the nearest band)" if outside[n] else "") + ".", ""]
        lines.append("| y (m) \\ x (m) | " + " | ".join(_band(xs[i], xs[i + 1]) for i in range(BINS)) + " |")
        lines.append("|---|" + "---:|" * BINS)
        for j in reversed(range(BINS)):
            tag = " (back)" if j == BINS - 1 else " (front)" if j == 0 else ""
            lines.append(f"| {_band(ys[j], ys[j + 1])}{tag} | " + " | ".join(str(v) for v in grid[j]) + " |")
        lines.append("")
    lines += render_atlas(data, heading + "#")
    return "\n".join(lines)
