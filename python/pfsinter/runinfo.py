"""What a run directory says about the run: its options and its scene.

Options come from the sweep's marker (sweep_done.json: the exact command, and the options
file it names), else from a sweep-style directory name (`a=1__b=x`). The scene comes from
the program when it says so (a `scene` column in timeseries.csv, or a `scene` key in a
run-info JSON file), else from the options, else from the grains (grains.csv, else the
first frame): two grains are a pair, a row of grains along x is a chain, anything else is a
packing (3D packings and 2D grids alike).
"""
import csv
import json
import os
import re

import numpy as np

MARKER = "sweep_done.json"
INFO_FILES = ("run_info.json", "run.json")

# The program's scenes by what a comparison or a summary plot shows for them.
KIND_OF_SCENE = {"two_particle": "pair", "chain": "chain", "block_chain": "chain",
                 "packing": "packing", "grid": "packing", "single": "single",
                 "embedded": "single", "planar": "single"}


def read_options_file(path):
    """{name: value} of an options file (`-name value` per line, `#` comments)."""
    out = {}
    with open(path) as f:
        for line in f:
            tok = line.split("#", 1)[0].split()
            if tok and tok[0].startswith("-"):
                out[tok[0][1:]] = " ".join(tok[1:])
    return out


def options_of_command(cmd):
    """{name: value} of a pfsinter command line (a list), options files read in place."""
    exe = next((i for i, c in enumerate(cmd) if os.path.basename(c).startswith("pfsinter")), -1)
    out = {}
    toks = cmd[exe + 1:]
    i = 0
    while i < len(toks):
        tok = toks[i]
        val = toks[i + 1] if i + 1 < len(toks) and not re.fullmatch(r"-[A-Za-z_]\w*", toks[i + 1]) \
            else ""
        i += 2 if val != "" else 1
        if not re.fullmatch(r"-[A-Za-z_]\w*", tok):
            continue
        name = tok[1:]
        if name == "options_file" and os.path.isfile(val):
            out.update(read_options_file(val))
        elif name != "output":
            out[name] = val
    return out


def run_options(run_dir):
    """The run's options as far as the directory tells them ({} when it does not)."""
    try:
        with open(os.path.join(run_dir, MARKER)) as f:
            return options_of_command(json.load(f)["command"])
    except (OSError, ValueError, KeyError, TypeError):
        pass
    name = os.path.basename(os.path.normpath(run_dir))
    pairs = [p.split("=", 1) for p in name.split("__")]
    if all(len(p) == 2 and re.fullmatch(r"[A-Za-z_]\w*", p[0]) for p in pairs):
        return dict(pairs)
    return {}


def _info_scene(run_dir):
    for name in INFO_FILES:
        try:
            with open(os.path.join(run_dir, name)) as f:
                scene = json.load(f).get("scene")
        except (OSError, ValueError, AttributeError):
            continue
        if scene:
            return str(scene)
    try:
        with open(os.path.join(run_dir, "timeseries.csv"), newline="") as f:
            row = next(csv.DictReader(f), None)
    except OSError:
        return None
    return row.get("scene") if row else None


def kind_from_positions(xyz):
    """'pair', 'chain' or 'packing' from the grains' positions (n × 3)."""
    xyz = np.asarray(xyz, dtype=float)
    if len(xyz) < 2:
        return "single"
    if len(xyz) == 2:
        return "pair"
    span = xyz.max(axis=0) - xyz.min(axis=0)
    # A chain: every grain on the x axis of the first and last, within a tenth of its length.
    return "chain" if span[0] > 0 and np.all(span[1:] <= 0.1 * span[0]) else "packing"


def scene_kind(run_dir, grains=None):
    """'pair', 'chain', 'packing' or 'single' (see the module's note on the sources), or
    None when nothing tells."""
    scene = _info_scene(run_dir) or run_options(run_dir).get("scene")
    if scene in KIND_OF_SCENE:
        return KIND_OF_SCENE[scene]
    if grains is None and os.path.exists(os.path.join(run_dir, "grains.csv")):
        from .grains import read_grains
        grains = read_grains(os.path.join(run_dir, "grains.csv"))
    if grains is not None and grains["time"].size:
        first = grains["time"] == grains["time"].min()
        return kind_from_positions(np.column_stack([grains[c][first] for c in "xyz"]))
    try:  # no grains.csv: the barycentres of the first frame's grains
        from . import measures
        from .reader import Run
        fields, _ = Run(run_dir).fields(0)
        bary = measures.grain_barycentres(fields, measures.grid_spacing(run_dir))
    except (OSError, ValueError, KeyError):
        return None
    return kind_from_positions([np.append(b, np.zeros(3 - b.size)) for b in bary.values()])
