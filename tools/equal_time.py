#!/usr/bin/env python3
"""Equal-time error of the path tracer's sampling strategies.

Usage: tools/equal_time.py SCENE [--seconds 20] [--ref-spp 4096] [--depth 5]
                           [--camera ID] [--scale 0.5] [--threads 2] [--ember PATH]

Every variant estimates the same light transport, paths of at most depth+2
segments with Russian roulette off:
  uniform   no NEE, uniform hemisphere sampling,    --max-depth depth+1
  cosine    no NEE, cosine-weighted sampling,       --max-depth depth+1
  mis       NEE + BRDF sampling, MIS (power),       --max-depth depth
(NEE gathers light at the last vertex, so it reaches one segment further.)
The reference is the MIS variant at --ref-spp. Each variant is first timed at
a few samples per pixel, then rendered with the spp that fills --seconds, and
compared with the reference: relative RMSE (RMS error over the RMS of the
reference, on luminance) and `ember compare`'s block figures. Prints a
markdown table. Needs numpy and OpenEXR (pip install numpy OpenEXR).
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

import numpy as np
import OpenEXR

HERE = os.path.dirname(os.path.abspath(__file__))


def read_exr(path):
    with OpenEXR.File(path) as f:
        rgb = f.channels()["RGB"].pixels if "RGB" in f.channels() else np.dstack(
            [f.channels()[c].pixels for c in "RGB"])
    return np.asarray(rgb, dtype=np.float64)


def render(a, out, spp, variant):
    cmd = [a.ember, "render", a.scene, "--out", out, "--spp", str(spp), "--no-rr",
           "--threads", str(a.threads)]
    if a.camera:
        cmd += ["--camera", a.camera]
    if a.scale:
        cmd += ["--scale", str(a.scale)]
    if variant == "uniform":
        cmd += ["--no-nee", "--sampling", "uniform", "--max-depth", str(a.depth + 1)]
    elif variant == "cosine":
        cmd += ["--no-nee", "--sampling", "cosine", "--max-depth", str(a.depth + 1)]
    else:
        cmd += ["--nee", "--sampling", "brdf", "--max-depth", str(a.depth)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"ember failed: {' '.join(cmd)}\n{r.stderr}")
    m = re.search(r"rendered (\S+) .*seconds=([0-9.]+)", r.stderr + r.stdout)
    return os.path.join(out, m.group(1)), float(m.group(2))


def luminance(img):
    return 0.2126 * img[..., 0] + 0.7152 * img[..., 1] + 0.0722 * img[..., 2]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--ref-spp", type=int, default=4096)
    ap.add_argument("--depth", type=int, default=5)
    ap.add_argument("--camera")
    ap.add_argument("--scale", type=float)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--ember", default=os.path.join(HERE, "..", "target", "release", "ember"))
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="equal_time_")
    ref_path, ref_s = render(a, os.path.join(tmp, "ref"), a.ref_spp, "mis")
    ref = read_exr(ref_path)
    ref_l = luminance(ref)
    print(f"reference: mis, {a.ref_spp} spp, {ref_s:.1f} s, depth {a.depth}\n")
    print("| variant | spp | seconds | rel. RMSE | lum_ratio | block_mre (16) |")
    print("|---|---|---|---|---|---|")
    for v in ["uniform", "cosine", "mis"]:
        _, s8 = render(a, os.path.join(tmp, v + "_cal"), 8, v)
        spp = max(1, int(round(a.seconds / (s8 / 8))))
        path, secs = render(a, os.path.join(tmp, v), spp, v)
        img_l = luminance(read_exr(path))
        rel_rmse = np.sqrt(np.mean((img_l - ref_l) ** 2)) / np.sqrt(np.mean(ref_l ** 2))
        c = subprocess.run([a.ember, "compare", path, ref_path], capture_output=True, text=True).stdout
        lr = re.search(r"lum_ratio=([0-9.]+)", c).group(1)
        mre = re.search(r"block_mre=([0-9.]+)", c).group(1)
        print(f"| {v} | {spp} | {secs:.1f} | {rel_rmse:.4f} | {lr} | {mre} |")


if __name__ == "__main__":
    sys.exit(main())
