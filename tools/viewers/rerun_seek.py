#!/usr/bin/env python3
"""Write a small Rerun blueprint (.rbl) that opens a uavsim .rrd at a mission time and tab.

The Rerun viewer has no command-line option to start at a time, and ignores a time panel
merged from a second blueprint file when it takes a `--screenshot-to` shot (seen with 0.36.3:
a shot asked for the middle showed the cursor where the recording's own blueprint puts it).
What it does follow is its newest data. So rerun-screenshot.sh opens the recording cut after
the slot at TIME (the Rerun CLI's `rerun rrd split` on the `slot` timeline: slots 0..n and
every static thing), and this blueprint, of the same store id, sets the time panel to follow
the newest data, which puts the cursor at slot n: the recording as a user watching the
mission live sees it at that time. The tab is looked up by name in the recording's blueprint.

    rerun_seek.py FILE.rrd OUT.rbl TIME_S [TAB]

It writes OUT.rbl with a random store id; `rerun rrd route --recording-id <the recording id>`
then gives it the recording's blueprint id (rerun-screenshot.sh does both). Prints that id, the
schemes' colours (the recording's `colour` properties, for check_png.py; on a scheme's tab only
that scheme's) and the slot at which to cut the recording (n + 1), or `end` when TIME is in the
last slot (the whole recording is shown).
"""
import sys
from pathlib import Path

import rerun as rr
import rerun_bindings as bindings
from rerun.blueprint.archetypes import ContainerBlueprint, TimePanelBlueprint

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "check_recordings"))
import rrd_reader  # noqa: E402

# Scheme names: the tabs that show one scheme only.
SCHEMES = ("FUJ", "GJT", "WoJ")


def main(argv):
    if len(argv) not in (3, 4):
        raise SystemExit(__doc__)
    rrd, out, time_s = Path(argv[0]), Path(argv[1]), float(argv[2])
    tab = argv[3] if len(argv) == 4 else None
    rec = rrd_reader.read(rrd)
    slots = sorted((t, n) for n, t in rec.slot_times.items() if t is not None)
    if not slots:
        raise SystemExit(f"{rrd}: no slots on the mission_time timeline")
    at = min(max(int(round(time_s * 1e9)), slots[0][0]), slots[-1][0])
    # The slot whose start is at or before `at`; the recording is cut after it.
    slot = max(n for t, n in slots if t <= at)
    cut = "end" if slot == slots[-1][1] else str(slot + 1)
    stream = rr.RecordingStream._from_native(
        bindings.new_blueprint(application_id=rec.application_id, make_default=False,
                               make_thread_default=False, default_enabled=True))
    stream.set_time("blueprint", sequence=1)
    stream.log("time_panel", TimePanelBlueprint(timeline="mission_time", play_state="following"))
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
    print(rec.recording_id, ",".join(colours), cut)


if __name__ == "__main__":
    main(sys.argv[1:])
