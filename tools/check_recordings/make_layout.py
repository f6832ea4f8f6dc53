#!/usr/bin/env python3
"""Write tools/foxglove-layout.json: a Foxglove layout that opens on the 3D scene (one tab per
scheme) beside the plots of the planned quantities. Run it after changing topics or fields;
check.py --layout verifies that every topic and field the layout names is in the recording."""
import json
from pathlib import Path

SCHEMES = ("FUJ", "GJT", "WoJ")
HAS_JAMMER = {"FUJ": True, "GJT": True, "WoJ": False}
COLORS = {"FUJ": "#1f77b4", "GJT": "#ff7f0e", "WoJ": "#2ca02c"}


def scene_panel(scheme):
    topics = {
        "/world/scene": {"visible": True},
        f"/{scheme}/plan/scene": {"visible": True},
        f"/{scheme}/plan/source_trail": {"visible": True, "type": "line", "lineWidth": 0.03,
                                         "gradient": ["#1f77b4ff", "#1f77b4ff"]},
        f"/{scheme}/run/0/scene": {"visible": True},
    }
    if HAS_JAMMER[scheme]:
        topics[f"/{scheme}/plan/jammer_trail"] = {"visible": True, "type": "line", "lineWidth": 0.03,
                                                   "gradient": ["#ff7f0eff", "#ff7f0eff"]}
    return {
        "cameraState": {
            "distance": 13, "perspective": True, "phi": 50, "thetaOffset": 20,
            "target": [0, 0, 0], "targetOffset": [0, 0, 0], "targetOrientation": [0, 0, 0, 1],
            "fovy": 45, "near": 0.01, "far": 1000,
        },
        "followMode": "follow-none",
        "followTf": "world",
        "scene": {"enableStats": False},
        "transforms": {},
        "topics": topics,
        "layers": {
            "grid": {"visible": True, "layerId": "foxglove.Grid", "frameId": "world",
                     "size": 10, "divisions": 10, "lineWidth": 1, "color": "#248eff40",
                     "position": [0, 0, 0], "rotation": [0, 0, 0], "order": 1, "label": "Grid"}
        },
        "publish": {"type": "point"},
        "imageMode": {},
    }


def plot_panel(title, series):
    return {
        "title": title,
        "paths": [
            {"value": path, "enabled": True, "timestampMethod": "receiveTime", "label": label,
             "color": color}
            for path, label, color in series
        ],
        "showXAxisLabels": True,
        "showYAxisLabels": True,
        "showLegend": True,
        "legendDisplay": "floating",
        "showPlotValuesInLegend": False,
        "isSynced": True,
        "xAxisVal": "timestamp",
        "sidebarDimension": 240,
    }


def plan_series(field, schemes=SCHEMES):
    return [(f"/{s}/plan/slot.{field}", f"{s} {field}", COLORS[s]) for s in schemes]


def main():
    config = {}
    tabs = []
    for s in SCHEMES:
        pid = f"3D!scene{s.lower()}"
        config[pid] = scene_panel(s)
        tabs.append({"title": f"{s} scene", "layout": pid})
    config["Tab!scenes"] = {"activeTabIdx": 0, "tabs": tabs}
    plots = [
        ("Plot!secrecy", "secrecy rate (bits/s/Hz): planned, and realised in run 0",
         plan_series("secrecy_bps_hz")
         + [(f"/{s}/run/0/slot.secrecy_bps_hz", f"{s} run 0", COLORS[s]) for s in SCHEMES]),
        ("Plot!rates", "I_M and I_E_max (bits/s/Hz)",
         plan_series("main_bps_hz") + plan_series("eve_bound_bps_hz")),
        ("Plot!powers", "P_S and P_J (mW)",
         plan_series("p_s_mw") + plan_series("p_j_mw", ("FUJ", "GJT"))),
        ("Plot!zeta", "power-splitting ratio zeta", plan_series("zeta")),
        ("Plot!harvested", "harvested power (mW)", plan_series("harvested_mw")),
    ]
    for pid, title, series in plots:
        config[pid] = plot_panel(title, series)

    def column(ids):
        if len(ids) == 1:
            return ids[0]
        return {"first": ids[0], "second": column(ids[1:]), "direction": "column",
                "splitPercentage": 100.0 / len(ids)}

    layout = {
        "configById": config,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 0.1},
        "layout": {"first": "Tab!scenes", "second": column([p[0] for p in plots]),
                   "direction": "row", "splitPercentage": 55},
    }
    out = Path(__file__).resolve().parent.parent / "foxglove-layout.json"
    out.write_text(json.dumps(layout, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
