"""scripts/cut_cases.py: recordings cut into the benchmark's 40-frame cases, frames renumbered
1..40, windows with nobody at their frame 10 left out; catf reads the result as cases."""

import csv
import json
import subprocess
import sys

from conftest import SOURCE, run_catf


def cut(out, rec, *flags):
    return subprocess.run([sys.executable, str(SOURCE / "scripts" / "cut_cases.py"), str(out), str(rec), *flags],
                          capture_output=True, text=True, check=True).stdout


def test_cases_of_forty_frames(tmp_path):
    # Track 1 at frames 0..99, track 2 at 120..139: frames 100..119 hold nobody.
    rec = tmp_path / "rec.csv"
    rows = ["track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width"]
    rows += [f"1,{f},{100 * f},car,{f * 0.5},0,5,0,0,4.5,1.8" for f in range(0, 100)]
    rows += [f"2,{f},{100 * f},car,{f * 0.5},3,5,0,0,4.5,1.8" for f in range(120, 140)]
    rec.write_text("\n".join(rows) + "\n")
    out = tmp_path / "X_val.csv"
    # Windows at frames 0, 40 and 80 (the last one that fits ends at 119), each present at 9, 49, 89.
    assert "3 cases" in cut(out, rec)
    cases = list(csv.DictReader(out.open()))
    assert {r["case_id"] for r in cases} == {"1", "2", "3"}
    first = [r for r in cases if r["case_id"] == "1"]
    assert sorted(int(r["frame_id"]) for r in first) == list(range(1, 41))
    assert [r["timestamp_ms"] for r in first[:2]] == ["100", "200"]
    # Every 10 frames: starts 0..100, and the one at 100 (present 109, nobody there) is left out.
    assert "10 cases" in cut(out, rec, "--every", "10")
    stats = json.loads(run_catf("dataset", "stats", "--tracks", out, "--json"))
    assert stats["recordings"] == 10
