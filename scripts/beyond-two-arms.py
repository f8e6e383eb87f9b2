#!/usr/bin/python3
"""The two-arm twin of a three-arm instances file (docs/beyond.md): the same shelf,
objects and targets, with the middle arm removed (the outer arms keep their ids 1 and 2 in order,
their standbys, slots and reach grids). Runs pair by instance id across the two files, so that the
comparison is of the arms, not of the draws. The generator block is kept: it says how the objects
were drawn (by the three-arm scene)."""
import json
import sys


def main(argv):
    if len(argv) != 3:
        print("usage: beyond-two-arms.py THREE-ARM-INSTANCES.json OUT.json", file=sys.stderr)
        return 2
    with open(argv[1]) as f:
        doc = json.load(f)
    scene = doc["scene"]
    if len(scene["robots"]) != 3:
        print(f"{argv[1]}: /scene/robots: expected three arms, found {len(scene['robots'])}", file=sys.stderr)
        return 2
    outer = [scene["robots"][0], dict(scene["robots"][2], id=2)]
    scene["name"] = scene["name"] + "-outer"
    scene["robots"] = outer
    reach = scene["workspace"].get("reachable")
    if reach:
        scene["workspace"]["reachable"] = [reach[0], reach[2]]
    with open(argv[2], "w") as f:
        f.write(json.dumps(doc, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
