#!/usr/bin/env python3
"""Write tools/foxglove-layout.json: a Foxglove layout for uavsim's MCAP recordings.

- One tab per scheme with its 3D scene: the ground (D, the estimated eavesdropper and its
  disc, the zone), the scheme's routes, UAVs, trails and planned links, and the featured run
  (run 0)'s eavesdropper and links coloured by LoS state. Each tab hides the other schemes'
  /tf frames, and frame labels (the UAVs carry their own); the camera looks down on the zone.
- Beside it, one plot per quantity family with its unit: secrecy rate, I_M and I_E, the
  wiretap code R_B and R_S, run 0's connection and secrecy outages, P_S and P_J, ζ, E_H. Series are named like the Rerun legends ("P_J · FUJ · plan"), plans in the
  scheme's colour, run 0 in a lighter shade of it; legends sit left of the plot, not over it.
- Panel titles in `foxglovePanelTitle` (the toolbar title of Foxglove and Lichtblick; the
  Plot panel's own `title` key, which Lichtblick ignores, is set too).

Run it after changing topics, fields or scheme colours (src/record/series.rs): check.py
--layout verifies that every topic, field and frame it names is in a recording, and that
the plans' colours are the recording's scheme colours.
"""
import json
from pathlib import Path

SCHEMES = ("FUJ", "GJT", "WoJ")
HAS_JAMMER = {"FUJ": True, "GJT": True, "WoJ": False}
# src/record/series.rs: scheme_rgb (full) and LIGHT_TINT = 0.5 (light).
RGB = {"FUJ": (31, 119, 180), "GJT": (255, 127, 14), "WoJ": (148, 103, 189)}
LIGHT_TINT = 0.5
# The featured run of the layout's scenes and plots.
RUN = 0


def hex_colour(scheme, light=False):
    t = LIGHT_TINT if light else 0.0
    c = [round((v / 255 * (1 - t) + t) * 255) for v in RGB[scheme]]
    return "#{:02x}{:02x}{:02x}".format(*c)


def scene_panel(scheme):
    full = hex_colour(scheme) + "ff"
    trail = {"visible": True, "type": "line", "lineWidth": 0.04, "gradient": [full, full]}
    topics = {
        "/world/scene": {"visible": True},
        "/world/true_eve": {"visible": True},
        f"/{scheme}/plan/route": {"visible": True},
        f"/{scheme}/plan/scene": {"visible": True},
        f"/{scheme}/plan/source_trail": dict(trail),
        f"/{scheme}/run/{RUN}/scene": {"visible": True},
    }
    if HAS_JAMMER[scheme]:
        topics[f"/{scheme}/plan/jammer_trail"] = dict(trail)
    # Per-frame visibility (the world frame's axes would sit on D); frame labels are a scene
    # setting.
    transforms = {"frame:world": {"visible": False}}
    for other in SCHEMES:
        for node in ("source", "jammer") if HAS_JAMMER[other] else ("source",):
            transforms[f"frame:{other}/{node}"] = {"visible": other == scheme}
    return {
        "foxglovePanelTitle": f"scene · {scheme}",
        "cameraState": {
            "distance": 14, "perspective": True, "phi": 40, "thetaOffset": 0,
            "target": [0, 0, 0], "targetOffset": [0, 0, 0], "targetOrientation": [0, 0, 0, 1],
            "fovy": 45, "near": 0.01, "far": 1000,
        },
        "followMode": "follow-none",
        "followTf": "world",
        "scene": {"enableStats": False, "transforms": {"showLabel": False, "editable": False}},
        "transforms": transforms,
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
        "foxglovePanelTitle": title,
        "title": title,
        "paths": [
            {"value": path, "enabled": True, "timestampMethod": "receiveTime", "label": label,
             "color": color}
            for path, label, color in series
        ],
        "showXAxisLabels": True,
        "showYAxisLabels": True,
        "showLegend": True,
        "legendDisplay": "left",
        "showPlotValuesInLegend": False,
        "isSynced": True,
        "xAxisVal": "timestamp",
        "sidebarDimension": 170,
    }


def plan(field, symbol, light=False, schemes=SCHEMES):
    return [(f"/{s}/plan/slot.{field}", f"{symbol} · {s} · plan", hex_colour(s, light)) for s in schemes]


def run(field, symbol, light=True):
    return [(f"/{s}/run/{RUN}/slot.{field}", f"{symbol} · {s} · run {RUN}", hex_colour(s, light))
            for s in SCHEMES]


def plots():
    jammers = tuple(s for s in SCHEMES if HAS_JAMMER[s])
    return [
        ("Plot!secrecy", "secrecy rate (bits/s/Hz)",
         plan("secrecy_bps_hz", "secrecy rate") + run("secrecy_bps_hz", "secrecy rate")),
        ("Plot!rates", "I_M and I_E (bits/s/Hz)",
         plan("main_bps_hz", "I_M") + plan("eve_bound_bps_hz", "I_E_max", light=True)),
        ("Plot!code", "wiretap code R_B, R_S (bits/s/Hz)",
         plan("codeword_rate_bps_hz", "R_B") + plan("secrecy_rate_bps_hz", "R_S", light=True)),
        ("Plot!outages", "outages (1 = outage)",
         run("connection_outage", "connection outage", light=False)
         + run("secrecy_outage", "secrecy outage")),
        ("Plot!powers", "P_S and P_J (mW)",
         plan("p_s_mw", "P_S") + plan("p_j_mw", "P_J", light=True, schemes=jammers)),
        ("Plot!zeta", "power-splitting ratio ζ (1)", plan("zeta", "ζ")),
        ("Plot!harvested", "harvested power E_H (mW)",
         plan("harvested_mw", "E_H") + run("harvested_mw", "E_H")),
    ]


def main():
    config = {}
    tabs = []
    for s in SCHEMES:
        pid = f"3D!scene{s.lower()}"
        config[pid] = scene_panel(s)
        tabs.append({"title": f"{s} scene", "layout": pid})
    config["Tab!scenes"] = {"activeTabIdx": 0, "tabs": tabs}
    panels = plots()
    for pid, title, series in panels:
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
        "layout": {"first": "Tab!scenes", "second": column([p[0] for p in panels]),
                   "direction": "row", "splitPercentage": 55},
    }
    out = Path(__file__).resolve().parent.parent / "foxglove-layout.json"
    out.write_text(json.dumps(layout, indent=2, ensure_ascii=False) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
