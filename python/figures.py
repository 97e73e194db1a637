#!/usr/bin/env python3
"""Every figure a pfsinter run supports, as PNG; says which it skipped and why.

usage: /usr/bin/python3 python/figures.py [--max-frames N] RUN_DIR [OUT_DIR]

OUT_DIR defaults to RUN_DIR/figures. Figures: grains (label map, first and last frame), mu,
energy (free energy, mass drift), neck, strain, density, coordination (vs density, with
German's relation), velocity_profile (from grains.csv). Frames are subsampled to at most
N (default 40) for the measures that read fields. Each PNG is written under a temporary
name and renamed into place. Exit 1 with one line on a run directory it cannot read.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


def main(argv):
    max_frames = 40
    if argv[:1] == ["--max-frames"]:
        try:
            max_frames = int(argv[1])
            if max_frames < 1:
                raise ValueError
        except (IndexError, ValueError):
            print("figures: error: --max-frames needs a positive integer", file=sys.stderr)
            return 1
        argv = argv[2:]
    if len(argv) not in (1, 2) or argv[0].startswith("-"):
        print(__doc__, file=sys.stderr)
        return 1
    run_dir = argv[0]
    out_dir = argv[1] if len(argv) > 1 else os.path.join(run_dir, "figures")
    if not os.path.isdir(run_dir):
        print(f"figures: error: run directory '{run_dir}' does not exist", file=sys.stderr)
        return 1
    if not os.path.exists(os.path.join(run_dir, "fields.xmf")):
        print(f"figures: error: '{run_dir}' holds no fields.xmf (not a pfsinter output "
              "directory, or written without output)", file=sys.stderr)
        return 1
    from pfsinter.figures import make_all
    try:
        made, skipped = make_all(run_dir, out_dir, max_frames)
    except (OSError, ValueError, KeyError) as e:
        print(f"figures: error: {run_dir}: {e}", file=sys.stderr)
        return 1
    print(f"figures: {len(made)} made, {len(skipped)} skipped, in {out_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
