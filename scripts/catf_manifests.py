"""Reads catf's data manifests (data/manifests/*.txt) as catf does: one "MAP TRACKS" pair per
line, paths relative to the manifest, `#` to the end of a line a comment. Shared by the scripts
that need a manifest's files (table1_report.py, filter_sweep.py)."""
import os


def entries(manifest):
    """The manifest's (map, tracks) pairs, as paths from here."""
    pairs = []
    for line in open(manifest):
        words = line.split("#", 1)[0].split()
        if len(words) >= 2:
            pairs.append(tuple(os.path.normpath(os.path.join(os.path.dirname(manifest), w)) for w in words[:2]))
    return pairs
