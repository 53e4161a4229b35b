#!/usr/bin/python3
"""Builds variations of real building maps as worlds: crops, rotations, other resolutions.

Issue 18: robots' maps are not axis-aligned, and the system is judged on real maps it has
never seen. This script turns a map_server floor plan (PGM/PNG + YAML) into a new floor plan
plus a world file (`starts: auto`, `features: auto`):

  --crop X0 Y0 W H   window in world metres (map frame) before anything else
  --rotate DEG       counter-clockwise rotation about the window centre (the image grows to
                     hold the rotated plan; new pixels are unknown)
  --resolution R     resample to R m/cell (coarser or finer)

The map is first classified as map_server does (trinary: p = (255 - v) / 255, p >
occupied_thresh occupied, p < free_thresh free, else unknown; `negate` honoured) and written
back as 0 = occupied, 254 = free, 205 = unknown, so every output uses the default thresholds.
Rotation and resampling act on the class masks (bilinear over the masks): a cell is occupied
when at least a quarter of it is covered by occupied source (thin walls stay closed, they
thicken by at most one cell), else free when at least half of it is free, else unknown.

Without arguments it (re)builds the committed test set in test/data/worlds/ (see the README
there): `scripts/make_test_worlds.py`. A single world:
  scripts/make_test_worlds.py --src ../shared/worlds/real/willow.yaml --name willow_rot45 \
      --rotate 45 --out /tmp/worlds
Needs python3-numpy and python3-pil only.
"""
import argparse
import math
import os
import sys

import numpy as np
from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
REAL = os.path.normpath(os.path.join(ROOT, "..", "shared", "worlds", "real"))
if not os.path.isdir(REAL):
    REAL = "/work/shared/worlds/real"

OCC, FREE, UNKNOWN = 0, 254, 205

# The committed test set: (name, source map, crop [x0, y0, w, h] or None, rotation deg,
# resolution or None, features). Windows were chosen to hold corridors, offices with
# doorways, laser-ray artefacts into the unknown and (willow) a curved wall.
TEST_SET = [
    ("uwb_lab_crop15", "uwb_lab.yaml", (-3.2, -7.2, 15.0, 15.0), 0.0, None,
     dict(doors=6, extinguishers=2, distractors=2)),
    ("willow_crop15", "willow.yaml", (12.5, 0.0, 15.0, 15.0), 0.0, None,
     dict(doors=6, extinguishers=2, distractors=2)),
    ("willow_crop15_rot30", "willow.yaml", (12.5, 0.0, 15.0, 15.0), 30.0, None,
     dict(doors=6, extinguishers=2, distractors=2)),
    ("willow_crop15_rot45", "willow.yaml", (12.5, 0.0, 15.0, 15.0), 45.0, None,
     dict(doors=6, extinguishers=2, distractors=2)),
    ("malaga_campus_crop20", "malaga_campus.yaml", (12.4, -12.0, 20.0, 20.0), 0.0, None,
     dict(doors=6, extinguishers=2, distractors=2)),
    ("willow_10cm", "willow.yaml", None, 0.0, 0.10,
     dict(doors=20, extinguishers=4, distractors=2)),
    ("willow_10cm_rot30", "willow.yaml", None, 30.0, 0.10,
     dict(doors=20, extinguishers=4, distractors=2)),
]


def fail(msg):
    sys.stderr.write("make_test_worlds: %s\n" % msg)
    sys.exit(1)


def read_yaml_flat(path):
    """The flat key: value map_server YAML (no PyYAML needed)."""
    out = {}
    try:
        with open(path) as f:
            for line in f:
                line = line.split("#", 1)[0].strip()
                if not line or ":" not in line:
                    continue
                k, v = line.split(":", 1)
                out[k.strip()] = v.strip()
    except OSError as e:
        fail("%s: %s" % (path, e.strerror))
    return out


def load_plan(yaml_path):
    """Returns (classes uint8 array with row 0 = top, resolution, origin (x, y))."""
    y = read_yaml_flat(yaml_path)
    for key in ("image", "resolution"):
        if key not in y:
            fail("%s: %s: missing" % (yaml_path, key))
    try:
        res = float(y["resolution"])
        origin = [float(v) for v in y.get("origin", "[0, 0, 0]").strip("[]").split(",")]
        occ_t = float(y.get("occupied_thresh", 0.65))
        free_t = float(y.get("free_thresh", 0.196))
        negate = y.get("negate", "0") in ("1", "true", "True")
    except ValueError as e:
        fail("%s: %s" % (yaml_path, e))
    if len(origin) > 2 and abs(origin[2]) > 1e-9:
        fail("%s: origin: a rotated map (yaw != 0) is not supported" % yaml_path)
    img_path = os.path.join(os.path.dirname(yaml_path), y["image"])
    try:
        img = Image.open(img_path)
    except OSError as e:
        fail("%s: image: %s" % (yaml_path, e))
    a = np.asarray(img.convert("RGB") if img.mode not in ("L", "I;16", "I") else img)
    if a.ndim == 3:
        a = a[:, :, :3].mean(axis=2)
    a = a.astype(np.float64)
    if a.max() > 255:
        a = a / 257.0
    p = a / 255.0 if negate else (255.0 - a) / 255.0
    cls = np.full(a.shape, UNKNOWN, np.uint8)
    cls[p > occ_t] = OCC
    cls[p < free_t] = FREE
    return cls, res, (origin[0], origin[1])


def bilinear(mask, xs, ys):
    """Samples a float mask (row 0 = top) at pixel coordinates (xs, ys); outside = 0."""
    h, w = mask.shape
    pad = np.pad(mask, 1)
    x = np.clip(xs + 1.0 - 0.5, 0, w + 1 - 1e-9)
    y = np.clip(ys + 1.0 - 0.5, 0, h + 1 - 1e-9)
    x0 = np.floor(x).astype(np.int64)
    y0 = np.floor(y).astype(np.int64)
    x1 = np.minimum(x0 + 1, w + 1)
    y1 = np.minimum(y0 + 1, h + 1)
    fx, fy = x - x0, y - y0
    return ((1 - fx) * (1 - fy) * pad[y0, x0] + fx * (1 - fy) * pad[y0, x1] +
            (1 - fx) * fy * pad[y1, x0] + fx * fy * pad[y1, x1])


def area_resample(mask, k):
    """Mean of a mask over k x k blocks (k integer >= 2); the border blocks are padded."""
    h, w = mask.shape
    H, W = -(-h // k), -(-w // k)
    pad = np.zeros((H * k, W * k))
    pad[:h, :w] = mask
    return pad.reshape(H, k, W, k).mean(axis=(1, 3))


def transform(cls, res, origin, crop, rotate_deg, new_res):
    """Returns (classes, resolution, origin) of the cropped / rotated / resampled plan."""
    h, w = cls.shape
    ox, oy = origin
    if crop is not None:
        x0, y0, cw, ch = crop
        c0 = int(round((x0 - ox) / res))
        c1 = int(round((x0 + cw - ox) / res))
        r_bot = int(round((y0 - oy) / res))  # rows counted from the bottom
        r_top = int(round((y0 + ch - oy) / res))
        if c0 < 0 or r_bot < 0 or c1 > w or r_top > h or c1 <= c0 or r_top <= r_bot:
            fail("--crop %s lies outside the map (%.2f x %.2f m at (%.2f, %.2f))" %
                 (crop, w * res, h * res, ox, oy))
        cls = cls[h - r_top:h - r_bot, c0:c1]
        ox, oy = ox + c0 * res, oy + r_bot * res
        h, w = cls.shape
    occ = (cls == OCC).astype(np.float64)
    fre = (cls == FREE).astype(np.float64)
    out_res = new_res if new_res else res
    if abs(rotate_deg) > 1e-9 or abs(out_res - res) > 1e-12:
        # World centre of the window, and the output grid around the rotated window.
        cx, cy = ox + 0.5 * w * res, oy + 0.5 * h * res
        a = math.radians(rotate_deg)
        ca, sa = math.cos(a), math.sin(a)
        hw, hh = 0.5 * w * res, 0.5 * h * res
        ex = abs(ca) * hw + abs(sa) * hh
        ey = abs(sa) * hw + abs(ca) * hh
        if abs(rotate_deg) < 1e-9:
            ex, ey = hw, hh
        k = out_res / res
        if abs(rotate_deg) < 1e-9 and k >= 2 and abs(k - round(k)) < 1e-9:
            # Pure integer down-sampling: exact block means.
            k = int(round(k))
            occ, fre = area_resample(occ, k), area_resample(fre, k)
            W, H = occ.shape[1], occ.shape[0]
            nox, noy = ox, oy + h * res - H * out_res
        else:
            W = int(math.ceil(2 * ex / out_res))
            H = int(math.ceil(2 * ey / out_res))
            nox, noy = cx - 0.5 * W * out_res, cy - 0.5 * H * out_res
            # Supersample each output cell (s x s) when it is coarser than the source.
            s = max(1, int(math.ceil(out_res / res)))
            acc_o = np.zeros((H, W))
            acc_f = np.zeros((H, W))
            jj, ii = np.meshgrid(np.arange(W), np.arange(H))
            for sy in range(s):
                for sx in range(s):
                    # World point of this sample (row ii counted from the top).
                    wx = nox + (jj + (sx + 0.5) / s) * out_res
                    wy = noy + (H - ii - (sy + 0.5) / s) * out_res
                    # Inverse rotation about the centre into the source window.
                    dx, dy = wx - cx, wy - cy
                    sxw = cx + ca * dx + sa * dy
                    syw = cy - sa * dx + ca * dy
                    px = (sxw - ox) / res
                    py = h - (syw - oy) / res
                    acc_o += bilinear(occ, px, py)
                    acc_f += bilinear(fre, px, py)
            occ, fre = acc_o / (s * s), acc_f / (s * s)
        ox, oy = nox, noy
    out = np.full(occ.shape, UNKNOWN, np.uint8)
    out[fre >= 0.5] = FREE
    out[occ >= 0.25] = OCC
    return out, out_res, (ox, oy)


def write_world(out_dir, name, cls, res, origin, feats, source, note):
    os.makedirs(out_dir, exist_ok=True)
    Image.fromarray(cls, mode="L").save(os.path.join(out_dir, name + ".png"), optimize=True)
    with open(os.path.join(out_dir, name + ".yaml"), "w") as f:
        f.write("image: %s.png\nresolution: %.4f\norigin: [%.4f, %.4f, 0.0]\nnegate: 0\n"
                "occupied_thresh: 0.65\nfree_thresh: 0.196\n" % (name, res, origin[0], origin[1]))
    with open(os.path.join(out_dir, name + ".world.yaml"), "w") as f:
        f.write("# %s: %s (scripts/make_test_worlds.py)\n" % (source, note))
        f.write("name: %s\nmap: %s.yaml\nwall_height: 2.8\nstarts: auto\n" % (name, name))
        f.write("features: {mode: auto, seed: 7, doors: %d, extinguishers: %d, distractors: %d}\n"
                % (feats["doors"], feats["extinguishers"], feats["distractors"]))
    free = int((cls == FREE).sum())
    print("%-22s %4d x %-4d cells of %.3f m, free %.0f m^2, %s" %
          (name, cls.shape[1], cls.shape[0], res, free * res * res,
           os.path.join(out_dir, name + ".png")))


def describe(crop, rot, res):
    parts = []
    if crop:
        parts.append("crop x %.2f..%.2f, y %.2f..%.2f m" % (crop[0], crop[0] + crop[2], crop[1],
                                                          crop[1] + crop[3]))
    if rot:
        parts.append("rotated %+g deg about the window centre" % rot)
    if res:
        parts.append("resampled to %.3f m" % res)
    return ", ".join(parts) or "copy"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--src", help="map_server YAML of the source map")
    ap.add_argument("--name", help="name of the output world")
    ap.add_argument("--crop", nargs=4, type=float, metavar=("X0", "Y0", "W", "H"))
    ap.add_argument("--rotate", type=float, default=0.0, metavar="DEG")
    ap.add_argument("--resolution", type=float, metavar="R")
    ap.add_argument("--doors", type=int, default=20)
    ap.add_argument("--extinguishers", type=int, default=4)
    ap.add_argument("--distractors", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "test", "data", "worlds"))
    args = ap.parse_args()
    if args.resolution is not None and not (0.005 <= args.resolution <= 1.0):
        fail("--resolution must be in [0.005, 1] m")
    if args.src:
        if not args.name:
            fail("--name is required with --src")
        cls, res, origin = load_plan(args.src)
        out, r, o = transform(cls, res, origin, args.crop, args.rotate, args.resolution)
        feats = dict(doors=args.doors, extinguishers=args.extinguishers,
                     distractors=args.distractors)
        write_world(args.out, args.name, out, r, o, feats, os.path.basename(args.src),
                    describe(args.crop, args.rotate, args.resolution))
        return
    if not os.path.isdir(REAL):
        fail("the real maps are not at %s" % REAL)
    for name, src, crop, rot, new_res, feats in TEST_SET:
        cls, res, origin = load_plan(os.path.join(REAL, src))
        out, r, o = transform(cls, res, origin, crop, rot, new_res)
        write_world(args.out, name, out, r, o, feats, "../shared/worlds/real/" + src,
                    describe(crop, rot, new_res))


if __name__ == "__main__":
    main()
