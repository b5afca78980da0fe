#!/usr/bin/env python3
"""Render ../shared/bench/cornell-box/mitsuba_scene.xml with Mitsuba 3 and time it.

Usage: tools/mitsuba_bench.py [--variant scalar_rgb|llvm_ad_rgb] [--spp 64]
                              [--threads 2] [--out mitsuba.exr] [--scene PATH]

Prints `mitsuba VARIANT spp=N threads=T seconds=S msamples_per_s=X` (render
time only, after a warm-up render for the JIT variants) and writes the image
as EXR, so that `ember compare` can set Ember's render against it. Needs
`pip install mitsuba`; `llvm_ad_rgb` also needs an LLVM shared library
(Debian: libllvm15; found automatically, or set DRJIT_LIBLLVM_PATH).
"""
import argparse
import glob
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_SCENE = os.path.join(HERE, "..", "..", "shared", "bench", "cornell-box", "mitsuba_scene.xml")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--variant", default="scalar_rgb")
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default="mitsuba.exr")
    ap.add_argument("--scene", default=DEFAULT_SCENE)
    a = ap.parse_args()
    if a.variant.startswith("llvm") and "DRJIT_LIBLLVM_PATH" not in os.environ:
        libs = sorted(glob.glob("/usr/lib/x86_64-linux-gnu/libLLVM-1*.so*"))
        if libs:
            os.environ["DRJIT_LIBLLVM_PATH"] = libs[-1]
    import mitsuba as mi
    import drjit as dr

    mi.set_variant(a.variant)
    dr.set_thread_count(a.threads)
    scene = mi.load_file(a.scene, spp=a.spp)
    if a.variant.startswith("llvm"):
        mi.render(scene, spp=a.spp)  # warm-up: JIT compilation
        dr.sync_thread()
    start = time.perf_counter()
    img = mi.render(scene, spp=a.spp)
    dr.sync_thread()
    seconds = time.perf_counter() - start
    mi.util.write_bitmap(a.out, img)
    w, h = scene.sensors()[0].film().crop_size()
    print(f"mitsuba {a.variant} spp={a.spp} threads={a.threads} seconds={seconds:.3f} "
          f"msamples_per_s={w * h * a.spp / seconds / 1e6:.3f}")


if __name__ == "__main__":
    sys.exit(main())
