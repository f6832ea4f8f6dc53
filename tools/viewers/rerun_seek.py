#!/usr/bin/env python3
"""Write a small Rerun blueprint (.rbl) that opens a uavsim .rrd at a mission time and tab.

The Rerun viewer has no command-line option to start at a time: it opens a recording on its
blueprint, which uavsim writes paused at the start. This tool writes a blueprint of the same
store id holding only a time panel and the active tab, so the viewer, given both files
(`rerun FILE.rrd seek.rbl`), merges it over the recording's own blueprint: the time panel
plays, looping over a selection of half a slot at TIME, so the cursor stays in slot n; the
tab is looked up by name in the recording's blueprint.

    rerun_seek.py FILE.rrd OUT.rbl TIME_S [TAB]

It writes OUT.rbl with a random store id; `rerun rrd route --recording-id <the recording id>`
then gives it the recording's blueprint id (rerun-screenshot.sh does both). Prints that id and
the schemes' colours (the recording's `colour` properties, for check_png.py; on a scheme's
tab only that scheme's).
"""
import sys
from pathlib import Path

import rerun as rr
import rerun_bindings as bindings
from rerun.blueprint.archetypes import ContainerBlueprint, TimePanelBlueprint
from rerun.datatypes import AbsoluteTimeRange

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "check_recordings"))
import rrd_reader  # noqa: E402

# Scheme names: the tabs that show one scheme only.
SCHEMES = ("FUJ", "GJT", "WoJ")
# Playback speed while looping over the selection (fast: the cursor reaches it at once).
LOOP_SPEED = 50.0


def main(argv):
    if len(argv) not in (3, 4):
        raise SystemExit(__doc__)
    rrd, out, time_s = Path(argv[0]), Path(argv[1]), float(argv[2])
    tab = argv[3] if len(argv) == 4 else None
    rec = rrd_reader.read(rrd)
    times = sorted(t for t in rec.slot_times.values() if t is not None)
    if not times:
        raise SystemExit(f"{rrd}: no slots on the mission_time timeline")
    slot_ns = times[1] - times[0] if len(times) > 1 else 1_000_000
    at = min(max(int(round(time_s * 1e9)), times[0]), times[-1])
    # The slot whose start is at or before `at`, and half a slot after it.
    start = max(t for t in times if t <= at)
    stream = rr.RecordingStream._from_native(
        bindings.new_blueprint(application_id=rec.application_id, make_default=False,
                               make_thread_default=False, default_enabled=True))
    stream.set_time("blueprint", sequence=1)
    stream.log("time_panel", TimePanelBlueprint(
        timeline="mission_time", play_state="playing", loop_mode="selection",
        playback_speed=LOOP_SPEED,
        time_selection=AbsoluteTimeRange(start, start + slot_ns // 2)))
    if tab is not None:
        _, containers = rrd_reader.blueprint_views(rec)
        tabs = [p for p, c in containers.items() if c.get("display_name") == tab]
        roots = [p for p, c in containers.items()
                 if any(ch.strip("/") == tabs[0].strip("/") for ch in c.get("contents") or [])] if tabs else []
        if not tabs or not roots:
            names = sorted(str(c.get("display_name")) for c in containers.values())
            raise SystemExit(f"{rrd}: no tab {tab!r} in its blueprint (containers: {names})")
        stream.log(roots[0].lstrip("/"), ContainerBlueprint.from_fields(active_tab=tabs[0].lstrip("/")))
    bindings.save_blueprint(str(out), stream.to_native())
    # The colours the shot must show: every scheme's, or on a scheme's own tab that scheme's.
    colours = [rec.static[e]["colour"][0] for e in sorted(rec.static)
               if e.startswith("/__properties/") and "colour" in rec.static[e]
               and (tab is None or tab not in SCHEMES or e.endswith("/" + tab))]
    print(rec.recording_id, ",".join(colours))


if __name__ == "__main__":
    main(sys.argv[1:])
