#!/usr/bin/env python3
"""rviz for the scenario (two_masters.launch rviz:=true): writes a copy of the rviz config
with the view framed on the run's world, then runs rviz with it.

The fixed frame "map" is master1's start pose, so the world's centre in that frame depends on
the world's extent and master1's start: both are read from the world files (built-in name or
path to a .world.yaml / map_server .yaml). Worlds with `starts: auto` (or unreadable ones)
keep the template's view. With --perception false the (empty) stereo image displays are left
out. Usage (as a node; roslaunch appends __name/__log, which go on to rviz):
  rviz_scenario.py --world lab_20x20 --perception false --template two_masters.rviz --out DIR
"""
import argparse
import math
import os
import sys

import yaml


def pgm_size(path):
    """Width, height of a binary or ASCII PGM (header only)."""
    with open(path, "rb") as f:
        data = f.read(4096)
    tokens, i = [], 0
    while len(tokens) < 3 and i < len(data):
        if data[i:i + 1] == b"#":
            while i < len(data) and data[i:i + 1] not in (b"\n", b"\r"):
                i += 1
        elif data[i:i + 1].isspace():
            i += 1
        else:
            j = i
            while j < len(data) and not data[j:j + 1].isspace():
                j += 1
            tokens.append(data[i:j])
            i = j
    if len(tokens) < 3 or tokens[0] not in (b"P5", b"P2"):
        raise ValueError("%s: not a PGM" % path)
    return int(tokens[1]), int(tokens[2])


def world_frame(world, worlds_dir):
    """(centre_x, centre_y, extent) of the world in master1's start frame, or None."""
    path = world if os.path.isfile(world) else os.path.join(worlds_dir, world + ".world.yaml")
    with open(path) as f:
        w = yaml.safe_load(f)
    if "image" in w and "map" not in w:  # a map_server yaml used as a world
        map_path, m = path, w
    else:
        map_path = os.path.join(os.path.dirname(path), w["map"])
        with open(map_path) as f:
            m = yaml.safe_load(f)
    starts = w.get("starts")
    if not isinstance(starts, dict) or "master1" not in starts:
        return None
    px, py, pth = (list(starts["master1"]) + [0.0, 0.0, 0.0])[:3]
    width, height = pgm_size(os.path.join(os.path.dirname(map_path), m["image"]))
    res = float(m["resolution"])
    ox, oy = float(m["origin"][0]), float(m["origin"][1])
    cx, cy = ox + width * res / 2.0 - px, oy + height * res / 2.0 - py
    c, s = math.cos(-pth), math.sin(-pth)
    return c * cx - s * cy, s * cx + c * cy, max(width, height) * res


def frame_config(cfg, world, worlds_dir, perception, fps=None, slaves=None):
    vm = cfg["Visualization Manager"]
    if slaves is not None:  # the displays of slaves that are not in the run would show errors
        absent = ["slave%d " % i for i in range(slaves + 1, 9)]
        for d in vm["Displays"]:
            if any(d.get("Name", "").startswith(a) for a in absent):
                d["Enabled"] = False
    if fps:
        vm.setdefault("Global Options", {})["Frame Rate"] = int(fps)
    if not perception:
        vm["Displays"] = [d for d in vm["Displays"] if d.get("Class") != "rviz/Image"]
    try:
        framed = world_frame(world, worlds_dir)
    except (OSError, KeyError, ValueError, TypeError, yaml.YAMLError) as e:
        sys.stderr.write("rviz_scenario: cannot frame world %s (%s); template view kept\n" % (world, e))
        framed = None
    if framed:
        x, y, extent = framed
        view = vm["Views"]["Current"]
        view["Focal Point"] = {"X": round(x, 2), "Y": round(y, 2), "Z": 0}
        view["Distance"] = round(1.4 * extent, 1)
    return cfg


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--world", required=True)
    ap.add_argument("--perception", default="true")
    ap.add_argument("--template", required=True)
    ap.add_argument("--worlds-dir", default=None)
    ap.add_argument("--fps", type=int, default=None, help="rviz frame rate (template: 30)")
    ap.add_argument("--slaves", type=int, default=None, help="slaves in the run (slave1..N)")
    ap.add_argument("--out", default=os.environ.get("ROS_HOME", "/tmp"))
    ap.add_argument("--dry-run", action="store_true", help="write the config, print its path")
    args, rest = ap.parse_known_args(argv)
    worlds_dir = args.worlds_dir or os.path.join(os.path.dirname(os.path.abspath(args.template)),
                                                 "..", "worlds")
    with open(args.template) as f:
        cfg = yaml.safe_load(f)
    cfg = frame_config(cfg, args.world, worlds_dir, args.perception.lower() in ("1", "true", "yes"),
                       args.fps, args.slaves)
    os.makedirs(args.out, exist_ok=True)
    out = os.path.join(args.out, "rviz_%s.rviz" % os.path.splitext(os.path.basename(args.world))[0])
    with open(out, "w") as f:
        yaml.safe_dump(cfg, f, default_flow_style=False, sort_keys=False)
    if args.dry_run:
        print(out)
        return 0
    os.execvp("rviz", ["rviz", "-d", out] + rest)
    return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
