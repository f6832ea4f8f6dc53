#!/usr/bin/env python3
"""Check uavsim recordings with the readers users rely on.

MCAP (Foxglove's `mcap` library + `mcap-protobuf-support`):
  - structure: summary section, statistics, chunk and message indexes, zstd chunks, the
    `uavsim` metadata record (mission, seed, N, T, each scheme's method and ASR);
  - lists channels and schemas; the channel set is exactly the one the plan and runs call for;
  - every Foxglove schema's protobuf descriptor equals the official one (PyPI
    `foxglove-schemas-protobuf`, and `google.protobuf`'s own for Timestamp/Duration);
  - decodes every message; converts each Foxglove message to Foxglove's JSON form and validates
    it against the official JSON Schema (npm `@foxglove/schemas`, Draft 2020-12);
  - log time = publish time = every timestamp inside the message = the slot's mission time
    round(n T / N * 1e9) ns (0 for the topics written once); per-channel sequences 1, 2, ...;
  - values against the plan file: P_S, P_J, zeta, positions, secrecy rate and harvested power
    (the plan's own per-slot arrays), I_M and I_E_max (recomputed by the independent
    tools/yardstick model), the UAV spheres (in their scheme's colour, one colour per scheme),
    frames (one /tf message per slot with every frame), trails, routes, point clouds, D, the
    disc, and with --runs every flown value, each run's true eavesdropper (once) and the LoS
    colours of the links.
  - with --layout: every topic, field and frame the Foxglove layout names is in the file, each
    scene tab shows one scheme and hides the other schemes' frames, and every panel has a title
    Foxglove and Lichtblick both show.
RRD (rerun-sdk, same minor version as the `rerun` crate):
  - application, recording and blueprint id, the recording's name and properties, no
    wall-clock `log_time` timeline, the `mission_time` and `slot` timelines agree with each
    other and with the MCAP;
  - every series' legend name carries its quantity, scheme and source; every scalar series,
    UAV position, trail and link against the plan (and --runs), the disc, the eavesdroppers
    (once each); the blueprint (tabs, 3D views with a Z-up camera, one plot per family);
  - prints a content digest that does not depend on Rerun's time-based row and chunk ids
    (blueprint included).

Exit status 0 when every check passes, 1 when any fails, 2 on usage errors.
"""
from __future__ import annotations

import argparse
import base64
import hashlib
import importlib
import json
import math
import os
import re
import struct
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "yardstick"))
import model as yardstick  # noqa: E402  (the independent numpy model of docs/model.md)

SCHEMES = ("FUJ", "GJT", "WoJ")
HAS_JAMMER = {"FUJ": True, "GJT": True, "WoJ": False}

# The MCAP message fields (src/record/proto.rs, from the tables of src/record/series.rs).
PLANNED_FIELDS = [
    "slot", "mission_time_s", "p_s_mw", "p_j_mw", "zeta", "main_bps_hz", "eve_bound_bps_hz",
    "secrecy_bps_hz", "smooth_secrecy_bps_hz", "harvested_mw", "codeword_rate_bps_hz",
    "secrecy_rate_bps_hz", "source_x", "source_y", "jammer_x", "jammer_y", "altitude",
]
FLOWN_FIELDS = [
    "run", "slot", "mission_time_s", "main_bps_hz", "eve_bps_hz", "secrecy_bps_hz",
    "harvested_mw", "connection_outage", "secrecy_outage", "zeta", "codeword_rate_bps_hz",
    "secrecy_rate_bps_hz", "transmitting", "los_source_destination", "los_jammer_destination",
    "los_source_eve", "los_jammer_eve", "eve_x", "eve_y",
]
LINKS = ["source_destination", "source_eve", "jammer_destination", "jammer_eve"]

# Rerun: plot families, and the legend symbol of each plotted quantity -> its field.
FAMILIES = ["secrecy_rate", "rates", "code", "outages", "powers", "zeta", "harvested"]
PLANNED_SYMBOLS = {"P_S": "p_s_mw", "P_J": "p_j_mw", "ζ": "zeta", "I_M": "main_bps_hz",
                   "I_E_max": "eve_bound_bps_hz", "secrecy rate": "secrecy_bps_hz",
                   "E_H": "harvested_mw", "R_B": "codeword_rate_bps_hz",
                   "R_S": "secrecy_rate_bps_hz"}
FLOWN_SYMBOLS = {"I_M": "main_bps_hz", "I_E": "eve_bps_hz", "secrecy rate": "secrecy_bps_hz",
                 "E_H": "harvested_mw", "connection outage": "connection_outage",
                 "secrecy outage": "secrecy_outage", "ζ": "zeta", "R_B": "codeword_rate_bps_hz",
                 "R_S": "secrecy_rate_bps_hz"}
SERIES_NAME = re.compile(r"^(?P<symbol>.+) · (?P<scheme>FUJ|GJT|WoJ) · (?P<source>plan|run \d+)$")

# Relative tolerance for values the Rust link model and the numpy yardstick compute
# independently (different operation order); values copied from the plan must match exactly.
MODEL_RTOL = 1e-9


class Checker:
    def __init__(self) -> None:
        self.passed = 0
        self.failures: list[str] = []

    def check(self, ok: bool, what: str) -> bool:
        if ok:
            self.passed += 1
        else:
            self.failures.append(what)
            if len(self.failures) <= 50:
                print(f"FAIL: {what}")
        return ok

    def close(self, label: str, a, b, rtol=0.0, atol=0.0) -> bool:
        a = float(a)
        b = float(b)
        ok = a == b or abs(a - b) <= atol + rtol * max(abs(a), abs(b))
        return self.check(ok, f"{label}: {a!r} != {b!r}")


# ----------------------------------------------------------------------------- inputs
class Expected:
    """What the recordings must hold, from the plan file (and the runs file if given)."""

    def __init__(self, plan_path: Path, runs_path: Path | None, seed: int | None):
        plan = json.loads(plan_path.read_text())
        if plan.get("format") != "uavsim-plan":
            raise SystemExit(f"{plan_path}: not a uavsim plan file")
        self.plan = plan
        self.mission = plan["mission"]
        self.seed = seed if seed is not None else int(self.mission["simulation"]["seed"])
        self.params = yardstick.Params.from_mission(self.mission)
        self.N = int(self.mission["time"]["slots"])
        self.T = float(self.mission["time"]["duration_s"])
        self.H = float(self.mission["geometry"]["altitude"])
        self.schemes = {}
        for s in plan["schemes"]:
            name = s["scheme"]
            pt = dict(
                p_s=np.asarray(s["p_s_mw"], float),
                p_j=np.asarray(s["p_j_mw"], float),
                zeta=np.asarray(s["zeta"], float),
                q_s=np.asarray(s["q_s"], float),
                q_j=np.asarray(s["q_j"], float),
            )
            i_m, i_e, smooth, e_h = yardstick.rates(self.params, name, pt)
            self.schemes[name] = dict(plan=s, pt=pt, i_m=i_m, i_e=i_e, smooth=smooth, e_h=e_h)
        self.runs = None
        if runs_path is not None:
            self.runs = {}
            for r in json.loads(runs_path.read_text()):
                self.runs[(r["scheme"], int(r["run"]))] = r

    def time_ns(self, n: int) -> int:
        # Rust: (n as f64 * (T / N) * 1e9).round(); Python's round-half-even differs only at
        # exact .5 ns, which n T / N * 1e9 never produces for these inputs.
        return int(math.floor(n * (self.T / self.N) * 1e9 + 0.5))

    def planned_value(self, name: str, field: str, n: int):
        """A planned quantity of the plan (exact) or of the yardstick (MODEL_RTOL)."""
        s = self.schemes[name]
        exact = {"p_s_mw": s["pt"]["p_s"], "p_j_mw": s["pt"]["p_j"], "zeta": s["pt"]["zeta"],
                 "secrecy_bps_hz": np.asarray(s["plan"]["isr_bps_hz"]),
                 "harvested_mw": np.asarray(s["plan"]["harvested_mw"]),
                 "codeword_rate_bps_hz": np.asarray(s["plan"]["codeword_rate_bps_hz"]),
                 "secrecy_rate_bps_hz": np.asarray(s["plan"]["secrecy_rate_bps_hz"])}
        if field in exact:
            return exact[field][n], 0.0
        return {"main_bps_hz": s["i_m"], "eve_bound_bps_hz": s["i_e"]}[field][n], MODEL_RTOL

    def featured(self, runs_of: dict) -> dict:
        """scheme -> featured (first recorded) run index."""
        return {name: min(ks) for name, ks in runs_of.items() if ks}


# ----------------------------------------------------------------------------- MCAP
def official_file_descriptors():
    """name -> FileDescriptorProto (without json_name) of the official Foxglove schemas."""
    from google.protobuf import descriptor_pb2, duration_pb2, timestamp_pb2

    files = {}

    def add(file_desc):
        fdp = descriptor_pb2.FileDescriptorProto()
        file_desc.CopyToProto(fdp)
        files[fdp.name] = fdp

    add(timestamp_pb2.DESCRIPTOR)
    add(duration_pb2.DESCRIPTOR)
    import foxglove_schemas_protobuf

    pkg_dir = Path(foxglove_schemas_protobuf.__file__).parent
    for p in sorted(pkg_dir.glob("*_pb2.py")):
        mod = importlib.import_module(f"foxglove_schemas_protobuf.{p.stem}")
        add(mod.DESCRIPTOR)
    return files


def strip_json_names(fdp):
    fdp = type(fdp).FromString(fdp.SerializeToString())

    def strip(msg):
        for f in msg.field:
            f.ClearField("json_name")
        for nested in msg.nested_type:
            strip(nested)

    for m in fdp.message_type:
        strip(m)
    # Source info and options do not change the wire format or field meaning.
    fdp.ClearField("source_code_info")
    fdp.ClearField("options")
    return fdp


def to_foxglove_json(msg):
    """A decoded protobuf message in Foxglove's JSON form (every field present; time and
    duration as {sec, nsec}; enums as integers; bytes as base64)."""
    from google.protobuf.descriptor import FieldDescriptor as FD

    full = msg.DESCRIPTOR.full_name
    if full in ("google.protobuf.Timestamp", "google.protobuf.Duration"):
        return {"sec": msg.seconds, "nsec": msg.nanos}
    out = {}
    for field in msg.DESCRIPTOR.fields:
        value = getattr(msg, field.name)
        repeated = field.is_repeated if hasattr(field, "is_repeated") else field.label == FD.LABEL_REPEATED
        if field.type == FD.TYPE_MESSAGE:
            if repeated:
                out[field.name] = [to_foxglove_json(v) for v in value]
            elif msg.HasField(field.name):
                out[field.name] = to_foxglove_json(value)
        elif field.type == FD.TYPE_BYTES:
            conv = lambda b: base64.b64encode(b).decode()
            out[field.name] = [conv(v) for v in value] if repeated else conv(value)
        else:
            out[field.name] = list(value) if repeated else value
    return out


def load_json_schemas(path: Path):
    schemas = json.loads(path.read_text())
    from jsonschema import Draft202012Validator

    validators = {}
    for key, schema in schemas.items():
        Draft202012Validator.check_schema(schema)
        title = schema.get("title", key)
        validators[title] = Draft202012Validator(schema)
    return validators


def canonical(value):
    """JSON text of a value with floats written exactly (repr), keys sorted."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=True)


def expected_topics(exp: Expected, run_keys) -> dict:
    """topic -> schema name, for the schemes of the plan and the given (scheme, run) pairs."""
    topics = {"/world/scene": "foxglove.SceneUpdate", "/world/true_eve": "foxglove.SceneUpdate",
              "/world/true_eve/all_runs": "foxglove.SceneUpdate",
              "/world/points": "foxglove.PointCloud", "/tf": "foxglove.FrameTransforms"}
    for name in exp.schemes:
        topics[f"/{name}/plan/route"] = "foxglove.SceneUpdate"
        topics[f"/{name}/plan/scene"] = "foxglove.SceneUpdate"
        topics[f"/{name}/plan/points"] = "foxglove.PointCloud"
        topics[f"/{name}/plan/source_trail"] = "foxglove.PosesInFrame"
        if HAS_JAMMER[name]:
            topics[f"/{name}/plan/jammer_trail"] = "foxglove.PosesInFrame"
        topics[f"/{name}/plan/slot"] = "uavsim.PlannedSlot"
    for name, k in run_keys:
        topics[f"/{name}/run/{k}/scene"] = "foxglove.SceneUpdate"
        topics[f"/{name}/run/{k}/slot"] = "uavsim.FlownSlot"
    return topics


def check_metadata(c: Checker, exp: Expected, reader, info: dict) -> None:
    meta = {m.name: m.metadata for m in reader.iter_metadata()}
    um = meta.get("uavsim", {})
    c.check(bool(um), "metadata record 'uavsim' present")
    c.check(um.get("mission") == exp.mission["name"], f"metadata mission {um.get('mission')!r}")
    c.check(um.get("seed") == str(exp.seed), f"metadata seed {um.get('seed')!r}")
    c.check(um.get("slots") == str(exp.N), f"metadata slots {um.get('slots')!r}")
    for name, s in exp.schemes.items():
        c.close(f"metadata {name}.asr_bps_hz", um.get(f"{name}.asr_bps_hz", "nan"), s["plan"]["asr_bps_hz"])
        c.check(um.get(f"{name}.method") == s["plan"]["method"], f"metadata {name}.method")
    info["recording_id"] = um.get("recording_id", "")
    info["metadata"] = um


def check_schemas(c: Checker, summary) -> None:
    from google.protobuf import descriptor_pb2

    official = official_file_descriptors()
    for sid, sc in sorted(summary.schemas.items()):
        c.check(sc.encoding == "protobuf", f"schema {sc.name} encoding protobuf")
        fds = descriptor_pb2.FileDescriptorSet.FromString(sc.data)
        if sc.name.startswith("foxglove."):
            for fdp in fds.file:
                ref = official.get(fdp.name)
                if not c.check(ref is not None, f"{sc.name}: {fdp.name} is an official file"):
                    continue
                c.check(strip_json_names(fdp) == strip_json_names(ref),
                        f"{sc.name}: {fdp.name} differs from the official descriptor")
        else:
            names = {"uavsim.PlannedSlot": PLANNED_FIELDS, "uavsim.FlownSlot": FLOWN_FIELDS}.get(sc.name)
            ok = names is not None and len(fds.file) == 1
            if ok:
                msg = [m for m in fds.file[0].message_type if f"uavsim.{m.name}" == sc.name]
                ok = len(msg) == 1 and [f.name for f in msg[0].field] == names
            c.check(ok, f"{sc.name}: fields as documented")


def check_mcap(c: Checker, exp: Expected, path: Path, schemas_path: Path) -> dict:
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    print(f"== MCAP {path} ({path.stat().st_size} bytes)")
    info = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        summary = reader.get_summary()
        c.check(summary is not None, "MCAP has a summary section")
        if summary is None:
            return info
        stats = summary.statistics
        c.check(stats is not None, "MCAP summary has statistics")
        c.check(len(summary.chunk_indexes) > 0, "MCAP has chunk indexes (chunked, indexed)")
        for ci in summary.chunk_indexes:
            c.check(ci.compression == "zstd", f"chunk at {ci.chunk_start_offset} is zstd ({ci.compression!r})")
            c.check(len(ci.message_index_offsets) > 0, f"chunk at {ci.chunk_start_offset} has message indexes")
        print(f"library: {header.library!r}, profile: {header.profile!r}, "
              f"{stats.message_count} messages in {stats.chunk_count} chunks")
        check_metadata(c, exp, reader, info)

        topics = {}
        for cid, ch in sorted(summary.channels.items()):
            sc = summary.schemas.get(ch.schema_id)
            topics[ch.topic] = sc.name if sc else None
            c.check(ch.message_encoding == "protobuf", f"{ch.topic} message encoding protobuf")
        print(f"{len(summary.schemas)} schemas, {len(topics)} channels")
        run_keys = set()
        for topic in topics:
            parts = topic.split("/")
            if len(parts) == 5 and parts[2] == "run":
                run_keys.add((parts[1], int(parts[3])))
        if exp.runs is not None:
            c.check(run_keys == set(exp.runs), f"run topics for {sorted(run_keys)}, expected {sorted(exp.runs)}")
        want = expected_topics(exp, run_keys)
        c.check(set(topics) == set(want),
                f"channel set: missing {sorted(set(want) - set(topics))}, "
                f"extra {sorted(set(topics) - set(want))}")
        for t, s in want.items():
            if t in topics:
                c.check(topics[t] == s, f"{t} has schema {topics[t]}, expected {s}")
        info["runs"] = sorted(run_keys)
        info["topics"] = topics
        check_schemas(c, summary)
        by_topic = decode_all(c, reader, stats, load_json_schemas(schemas_path), info)
    check_mcap_values(c, exp, by_topic, info)
    return info


def decode_all(c: Checker, reader, stats, validators, info) -> dict:
    """topic -> [(log time, Foxglove JSON)] in file order; checks sequences, times, schemas."""
    digest = hashlib.sha256()
    seq = defaultdict(int)
    by_topic = defaultdict(list)
    count = 0
    for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
        count += 1
        seq[channel.topic] += 1
        c.check(message.sequence == seq[channel.topic], f"{channel.topic} sequence {message.sequence}")
        c.check(message.log_time == message.publish_time, f"{channel.topic}: log time = publish time")
        as_json = to_foxglove_json(decoded)
        if schema.name.startswith("foxglove."):
            v = validators.get(schema.name)
            if c.check(v is not None, f"official JSON Schema for {schema.name}"):
                errors = sorted(v.iter_errors(as_json), key=lambda e: list(e.path))
                c.check(not errors, f"{channel.topic} @ {message.log_time}: {schema.name} "
                        f"invalid: {errors[0].message if errors else ''}")
        by_topic[channel.topic].append((message.log_time, as_json))
        digest.update(canonical([channel.topic, message.sequence, message.log_time,
                                 message.publish_time, as_json]).encode())
    c.check(count == stats.message_count, f"decoded {count} of {stats.message_count} messages")
    info["digest"] = digest.hexdigest()
    print(f"decoded {count} messages")
    return by_topic


def stamp_ns(ts) -> int:
    return ts["sec"] * 1_000_000_000 + ts["nsec"]


def entity_map(scene):
    return {e["id"]: e for e in scene["entities"]}


def sphere_at(e):
    p = e["spheres"][0]["pose"]["position"]
    return p["x"], p["y"], p["z"]


def rgb(col):
    return col["r"], col["g"], col["b"]


def cloud_points(msg):
    """[(x, y, z, r, g, b, a)] of a foxglove.PointCloud (float32 xyz, uint8 rgba)."""
    offsets = {f["name"]: (f["offset"], f["type"]) for f in msg["fields"]}
    data = base64.b64decode(msg["data"])
    out = []
    for start in range(0, len(data), msg["point_stride"]):
        p = data[start:start + msg["point_stride"]]
        xyz = [struct.unpack_from("<f", p, offsets[k][0])[0] for k in ("x", "y", "z")]
        rgba = [p[offsets[k][0]] for k in ("red", "green", "blue", "alpha")]
        out.append((*xyz, *rgba))
    return out


def f32(v) -> float:
    return struct.unpack("<f", struct.pack("<f", v))[0]


def eve_discs(mission: dict) -> list:
    """Every eavesdropper's disc (centre, radius), in the mission's order: the
    [[eavesdropper]] entries, or geometry.eve_estimate / eve_radius."""
    if mission.get("eavesdropper"):
        return [(e["estimate"], float(e["radius"])) for e in mission["eavesdropper"]]
    g = mission["geometry"]
    return [(g["eve_estimate"], float(g["eve_radius"]))]


def check_world(c: Checker, exp: Expected, by_topic) -> None:
    wD = exp.mission["geometry"]["destination"]
    discs = eve_discs(exp.mission)
    names = (["eve_estimate_disc"] if len(discs) == 1
             else [f"eve_estimate_disc_{k + 1}" for k in range(len(discs))])
    world = by_topic.get("/world/scene", [])
    if not c.check([t for t, _ in world] == [0], "/world/scene: one message at time 0"):
        return
    ents = entity_map(world[0][1])
    outlines = []
    if c.check({"destination", "zone", *names} <= set(ents), f"/world/scene entities {sorted(ents)}"):
        c.check(sphere_at(ents["destination"]) == (wD[0], wD[1], 0.0), "D position")
        for name, (wE, RE) in zip(names, discs):
            disc = ents[name]
            cyl = disc["cylinders"][0]
            p = cyl["pose"]["position"]
            c.check((p["x"], p["y"]) == (wE[0], wE[1]), f"{name} centred on its w_E_hat")
            c.close(f"{name} diameter", cyl["size"]["x"], 2 * RE)
            c.check(0 < cyl["color"]["a"] < 1, f"{name}: the disc fill is translucent")
            pts = disc["lines"][0]["points"]
            outlines.append(len(pts))
            c.check(all(abs(math.hypot(q["x"] - wE[0], q["y"] - wE[1]) - RE) < 1e-12 for q in pts),
                    f"{name} outline at distance R_E from its w_E_hat")
    cloud = by_topic.get("/world/points", [])
    if c.check([t for t, _ in cloud] == [0], "/world/points: one message at time 0") and outlines:
        pts = cloud_points(cloud[0][1])
        c.check(pts[0][:3] == (f32(wD[0]), f32(wD[1]), 0.0), "/world/points: D first")
        at = 1
        for (wE, RE), count in zip(discs, outlines):
            c.check(pts[at][:3] == (f32(wE[0]), f32(wE[1]), 0.0), "/world/points: w_E_hat, then its outline")
            ring = pts[at + 1: at + 1 + count]
            c.check(len(ring) == count and all(abs(math.hypot(q[0] - wE[0], q[1] - wE[1]) - RE) < 1e-5 for q in ring),
                    "/world/points: the disc outline")
            at += 1 + count
        c.check(at == len(pts), f"/world/points: D and every disc ({len(pts)} points)")


def check_frames(c: Checker, exp: Expected, by_topic) -> None:
    slot_times = [exp.time_ns(n) for n in range(exp.N)]
    tf = by_topic.get("/tf", [])
    c.check([t for t, _ in tf] == slot_times, "/tf: one FrameTransforms message per slot")
    want = {f"{name}/{node}" for name in exp.schemes
            for node in (("source", "jammer") if HAS_JAMMER[name] else ("source",))}
    for n, (t, m) in enumerate(tf):
        frames = {tr["child_frame_id"]: tr for tr in m["transforms"]}
        c.check(set(frames) == want and len(m["transforms"]) == len(want),
                f"/tf n={n}: every scheme's frames once ({sorted(frames)})")
        for child, tr in frames.items():
            c.check(stamp_ns(tr["timestamp"]) == t and tr["parent_frame_id"] == "world",
                    f"/tf n={n} {child} timestamp and parent")
            name, node = child.split("/")
            if name in exp.schemes and n < exp.N:
                q = exp.schemes[name]["pt"]["q_s" if node == "source" else "q_j"][n]
                p = tr["translation"]
                c.check((p["x"], p["y"], p["z"]) == (q[0], q[1], exp.H), f"/tf n={n} {child} translation")


def check_planned_slots(c: Checker, exp: Expected, name: str, slots) -> None:
    s = exp.schemes[name]
    pt, plan = s["pt"], s["plan"]
    for n, (t, m) in enumerate(slots):
        label = f"/{name}/plan/slot n={n}"
        c.check(m["slot"] == n, f"{label}: slot field")
        c.close(f"{label} mission_time_s", m["mission_time_s"], t * 1e-9, rtol=1e-15)
        for field in ("p_s_mw", "p_j_mw", "zeta", "secrecy_bps_hz", "harvested_mw",
                      "main_bps_hz", "eve_bound_bps_hz", "codeword_rate_bps_hz",
                      "secrecy_rate_bps_hz"):
            want, rtol = exp.planned_value(name, field, n)
            c.close(f"{label} {field}", m[field], want, rtol=rtol)
        c.close(f"{label} harvested vs yardstick", m["harvested_mw"], s["e_h"][n], rtol=MODEL_RTOL)
        for field, want in (("source_x", pt["q_s"][n][0]), ("source_y", pt["q_s"][n][1]),
                            ("jammer_x", pt["q_j"][n][0]), ("jammer_y", pt["q_j"][n][1]),
                            ("altitude", exp.H)):
            c.close(f"{label} {field}", m[field], want)
        c.close(f"{label} secrecy = [I_M - I_E_max]_+", m["secrecy_bps_hz"],
                max(m["main_bps_hz"] - m["eve_bound_bps_hz"], 0.0), atol=1e-12)
        c.close(f"{label} smooth = I_M - I_E_max", m["smooth_secrecy_bps_hz"],
                m["main_bps_hz"] - m["eve_bound_bps_hz"], atol=1e-12)
    c.close(f"{name} ASR from the recorded secrecy rates",
            float(np.mean([m["secrecy_bps_hz"] for _, m in slots])) if slots else float("nan"),
            plan["asr_bps_hz"], rtol=1e-12)


def check_plan_scene(c: Checker, exp: Expected, name: str, by_topic, colours: dict) -> None:
    pt = exp.schemes[name]["pt"]
    H = exp.H
    wD = exp.mission["geometry"]["destination"]
    routes = by_topic.get(f"/{name}/plan/route", [])
    if c.check([t for t, _ in routes] == [0], f"/{name}/plan/route: one message at time 0"):
        ents = entity_map(routes[0][1])
        nodes = [("source", "q_s")] + ([("jammer", "q_j")] if HAS_JAMMER[name] else [])
        c.check(set(ents) == {f"{n}_route" for n, _ in nodes}, f"/{name}/plan/route entities")
        for node, key in nodes:
            e = ents.get(f"{node}_route")
            if e is not None:
                route = [(p["x"], p["y"], p["z"]) for p in e["lines"][0]["points"]]
                c.check(route == [(q[0], q[1], H) for q in pt[key]], f"{name} {node} route")
                colours.setdefault(name, set()).add(rgb(e["lines"][0]["color"]))
    scenes = by_topic.get(f"/{name}/plan/scene", [])
    clouds = by_topic.get(f"/{name}/plan/points", [])
    for n, (t, scene) in enumerate(scenes):
        ents = entity_map(scene)
        for e in scene["entities"]:
            c.check(stamp_ns(e["timestamp"]) == t and e["frame_id"] == "world",
                    f"/{name}/plan/scene {e['id']} timestamp and frame")
        qs, qj = pt["q_s"][n], pt["q_j"][n]
        want = {"source", "link_source_destination"}
        if HAS_JAMMER[name]:
            want |= {"jammer", "link_jammer_destination"}
        if not c.check(set(ents) == want, f"/{name}/plan/scene n={n} entities {sorted(ents)}"):
            continue
        c.check(sphere_at(ents["source"]) == (qs[0], qs[1], H), f"{name} n={n} source sphere")
        c.check(ents["source"]["texts"][0]["text"] == f"S · {name}", f"{name} source label")
        colours.setdefault(name, set()).add(rgb(ents["source"]["spheres"][0]["color"]))
        link = ents["link_source_destination"]["lines"][0]["points"]
        c.check([(p["x"], p["y"], p["z"]) for p in link] == [(qs[0], qs[1], H), (wD[0], wD[1], 0.0)],
                f"{name} n={n} S-D link endpoints")
        want_cloud = [(f32(qs[0]), f32(qs[1]), f32(H))]
        if HAS_JAMMER[name]:
            c.check(sphere_at(ents["jammer"]) == (qj[0], qj[1], H), f"{name} n={n} jammer sphere")
            colours[name].add(rgb(ents["jammer"]["spheres"][0]["color"]))
            want_cloud.append((f32(qj[0]), f32(qj[1]), f32(H)))
        got = [p[:3] for p in cloud_points(clouds[n][1])] if n < len(clouds) else None
        c.check(got == want_cloud, f"/{name}/plan/points n={n}: the UAVs")
    for node, key in [("source", "q_s")] + ([("jammer", "q_j")] if HAS_JAMMER[name] else []):
        for n, (t, m) in enumerate(by_topic.get(f"/{name}/plan/{node}_trail", [])):
            poses = [(p["position"]["x"], p["position"]["y"], p["position"]["z"]) for p in m["poses"]]
            c.check(stamp_ns(m["timestamp"]) == t and m["frame_id"] == "world", f"{name} {node} trail stamp")
            c.check(poses == [(q[0], q[1], H) for q in pt[key][: n + 1]], f"{name} {node} trail n={n}")


def ref_eves(ref: dict) -> list:
    """A flown run's true eavesdroppers (the first, then the others), as tuples."""
    return [tuple(ref["eve_position"])] + [tuple(w) for w in ref.get("other_eve_positions", [])]


def check_run(c: Checker, exp: Expected, name: str, k: int, by_topic) -> tuple | None:
    """Checks run k of scheme `name`; returns its eavesdroppers' positions (a slot's message
    and links carry the strongest of them in that slot)."""
    pt = exp.schemes[name]["pt"]
    H = exp.H
    wD = exp.mission["geometry"]["destination"]
    slots = by_topic.get(f"/{name}/run/{k}/slot", [])
    scenes = by_topic.get(f"/{name}/run/{k}/scene", [])
    ref = exp.runs.get((name, k)) if exp.runs is not None else None
    several = len(eve_discs(exp.mission)) > 1
    seen = []
    for n, ((t, m), (_, scene)) in enumerate(zip(slots, scenes)):
        label = f"/{name}/run/{k} n={n}"
        c.check(m["run"] == k and m["slot"] == n, f"{label}: run and slot fields")
        w = (m["eve_x"], m["eve_y"])
        c.check(several or not seen or seen[0] == w, f"{label}: one eavesdropper per run")
        if w not in seen:
            seen.append(w)
        if ref is not None:
            fs = ref["slots"][n]
            for fld in ("main_bps_hz", "eve_bps_hz", "secrecy_bps_hz", "harvested_mw"):
                c.close(f"{label} {fld}", m[fld], fs[fld])
            c.check(m["transmitting"] == fs["transmitting"], f"{label} transmitting")
            for fld in ("connection_outage", "secrecy_outage"):
                c.close(f"{label} {fld}", m[fld], 1.0 if fs[fld] else 0.0)
            for l in LINKS:
                c.check(m[f"los_{l}"] == fs["los"][l], f"{label} LoS {l}")
            c.check(w == ref_eves(ref)[fs.get("eve_index", 0)], f"{label} eve position (the strongest)")
        # A slot in outage delivers nothing, and only a transmitting slot is in outage.
        outage = m["connection_outage"] == 1.0 or m["secrecy_outage"] == 1.0
        c.check(not outage or (m["transmitting"] and m["secrecy_bps_hz"] == 0.0),
                f"{label}: an outage is a transmitting slot that delivers 0")
        ents = entity_map(scene)
        want = {f"link_{l}" for l in LINKS if HAS_JAMMER[name] or not l.startswith("jammer")}
        if not c.check(set(ents) == want, f"{label} scene entities {sorted(ents)}"):
            continue
        qs, qj = pt["q_s"][n], pt["q_j"][n]
        ends = {
            "source_destination": [(qs[0], qs[1], H), (wD[0], wD[1], 0.0)],
            "source_eve": [(qs[0], qs[1], H), (w[0], w[1], 0.0)],
            "jammer_destination": [(qj[0], qj[1], H), (wD[0], wD[1], 0.0)],
            "jammer_eve": [(qj[0], qj[1], H), (w[0], w[1], 0.0)],
        }
        for l, pts in ends.items():
            e = ents.get(f"link_{l}")
            if e is None:
                continue
            line = e["lines"][0]
            c.check([(p["x"], p["y"], p["z"]) for p in line["points"]] == pts, f"{label} {l} endpoints")
            col = line["color"]
            # LoS links green, NLoS links red (docs/viewing.md).
            c.check((col["g"] > col["r"]) if m[f"los_{l}"] else (col["r"] > col["g"]),
                    f"{label} {l} coloured {'LoS' if m[f'los_{l}'] else 'NLoS'}")
    if ref is not None:
        return tuple(ref_eves(ref))
    return tuple(seen) if seen else None


def check_eavesdroppers(c: Checker, by_topic, eves: dict, featured: dict) -> None:
    """Each distinct (run, position) once in all_runs; the featured runs' in /world/true_eve."""
    def spheres(topic):
        msgs = by_topic.get(topic, [])
        if not c.check([t for t, _ in msgs] == [0], f"{topic}: one message at time 0"):
            return []
        return [(e["texts"][0]["text"], sphere_at(e)[:2]) for e in msgs[0][1]["entities"]]

    distinct = defaultdict(set)
    for (name, k), ws in eves.items():
        for w in ws or ():
            distinct[(k, w)].add(name)
    all_runs = spheres("/world/true_eve/all_runs")
    c.check(len(all_runs) == len(distinct), f"all_runs: {len(all_runs)} eavesdroppers, {len(distinct)} distinct")
    got = {(int(re.search(r"run (\d+)", text).group(1)), pos) for text, pos in all_runs}
    c.check(got == set(distinct), "all_runs: every run's eavesdropper, labelled with its run")
    want_featured = {(k, w) for (k, w), names in distinct.items()
                     if all(featured.get(n) == k for n in names)}
    got_featured = {(int(re.search(r"run (\d+)", t).group(1)), p) for t, p in spheres("/world/true_eve")}
    c.check(got_featured == want_featured, f"/world/true_eve: the featured runs' eavesdroppers {sorted(got_featured)}")


def check_mcap_values(c: Checker, exp: Expected, by_topic, info) -> None:
    slot_times = [exp.time_ns(n) for n in range(exp.N)]
    for topic, msgs in by_topic.items():
        once = topic in ("/world/scene", "/world/points", "/world/true_eve",
                         "/world/true_eve/all_runs") or topic.endswith("/plan/route")
        if not once:
            c.check([t for t, _ in msgs] == slot_times, f"{topic}: one message per slot at n T / N")
    check_world(c, exp, by_topic)
    check_frames(c, exp, by_topic)
    colours = {}
    for name in exp.schemes:
        check_planned_slots(c, exp, name, by_topic.get(f"/{name}/plan/slot", []))
        check_plan_scene(c, exp, name, by_topic, colours)
    for name, cs in colours.items():
        c.check(len(cs) == 1, f"{name}: one colour for its UAVs and routes ({cs})")
    info["scheme_rgb"] = {name: next(iter(cs)) for name, cs in colours.items() if len(cs) == 1}
    firsts = [next(iter(cs)) for cs in colours.values() if cs]
    c.check(len(set(firsts)) == len(firsts), f"each scheme its own colour ({firsts})")
    eves = {}
    for name, k in info.get("runs", []):
        if c.check(name in exp.schemes, f"run {k} of {name} has a plan"):
            eves[(name, k)] = check_run(c, exp, name, k, by_topic)
    runs_of = defaultdict(list)
    for name, k in info.get("runs", []):
        runs_of[name].append(k)
    check_eavesdroppers(c, by_topic, eves, exp.featured(runs_of))


# ----------------------------------------------------------------------------- layout
def check_layout(c: Checker, layout_path: Path, mcap_info: dict) -> None:
    """Every topic, field and frame the Foxglove layout names is in the recording (run topics
    may be absent when the recording holds no runs); each scene tab shows one scheme's topics
    and hides the other schemes' frames; every panel has a title in `foxglovePanelTitle` (the
    toolbar title of Foxglove and Lichtblick)."""
    layout = json.loads(layout_path.read_text())
    topics = mcap_info.get("topics", {})
    fields = {"uavsim.PlannedSlot": PLANNED_FIELDS, "uavsim.FlownSlot": FLOWN_FIELDS}
    has_runs = bool(mcap_info.get("runs"))
    frames = {f"{s}/{n}" for s in SCHEMES for n in ("source", "jammer")
              if f"/{s}/plan/slot" in topics and (n == "source" or HAS_JAMMER[s])}
    panels = layout["configById"]

    def reachable(node):
        if isinstance(node, str):
            yield node
            for tab in panels.get(node, {}).get("tabs", []) if node.startswith("Tab!") else []:
                yield from reachable(tab["layout"])
        elif isinstance(node, dict):
            yield from reachable(node["first"])
            yield from reachable(node["second"])

    shown = list(reachable(layout["layout"]))
    c.check(any(p.startswith("3D!") for p in shown), "layout shows a 3D panel")
    c.check(any(p.startswith("Plot!") for p in shown), "layout shows plots")
    for pid in shown:
        cfg = panels.get(pid)
        if not c.check(cfg is not None, f"layout panel {pid} has a config"):
            continue
        if not pid.startswith("Tab!"):
            c.check(bool(cfg.get("foxglovePanelTitle")), f"layout {pid}: a panel title (foxglovePanelTitle)")
        if pid.startswith("3D!"):
            check_layout_scene(c, pid, cfg, topics, frames, has_runs)
        if pid.startswith("Plot!"):
            for path in cfg["paths"]:
                topic, _, field = path["value"].partition(".")
                check_layout_colour(c, pid, path, mcap_info.get("scheme_rgb", {}))
                if "/run/" in topic and not has_runs:
                    continue
                ok = topic in topics and field in fields.get(topics[topic], [])
                c.check(ok, f"layout {pid}: {path['value']} is a recorded field")


# Share of white in a scheme's light shade (src/record/series.rs LIGHT_TINT).
LIGHT_TINT = 0.5


def check_layout_colour(c: Checker, pid, path, scheme_rgb) -> None:
    """A plot series is drawn in its scheme's colour (as the recording draws the scheme) or in
    that colour's light shade (to a unit of 8-bit rounding)."""
    scheme = path["value"].split("/")[1]
    rgb_ = scheme_rgb.get(scheme)
    if rgb_ is None:
        return
    col = path.get("color", "#000000").lstrip("#")
    got = [int(col[i:i + 2], 16) for i in (0, 2, 4)]
    shades = {"full": [v * 255 for v in rgb_],
              "light": [(v * (1 - LIGHT_TINT) + LIGHT_TINT) * 255 for v in rgb_]}
    ok = any(all(abs(g - w) <= 1 for g, w in zip(got, want)) for want in shades.values())
    c.check(ok, f"layout {pid}: {path['value']} colour #{col} is {scheme}'s")
    label = path.get("label", "")
    c.check(f" · {scheme} · " in label, f"layout {pid}: label {label!r} names quantity, scheme and source")


def check_layout_scene(c: Checker, pid, cfg, topics, frames, has_runs) -> None:
    visible = [t for t, v in cfg["topics"].items() if v.get("visible", True)]
    for topic in cfg["topics"]:
        c.check(topic in topics or ("/run/" in topic and not has_runs),
                f"layout {pid}: topic {topic} is recorded")
    schemes = {t.split("/")[1] for t in visible if t.split("/")[1] in SCHEMES}
    c.check(len(schemes) == 1, f"layout {pid}: shows one scheme's topics ({sorted(schemes)})")
    for key, v in cfg.get("transforms", {}).items():
        if key.startswith("frame:"):
            c.check(key[6:] in frames or key[6:] == "world", f"layout {pid}: frame {key[6:]} is in /tf")
    shown_frames = {f for f in frames if cfg.get("transforms", {}).get(f"frame:{f}", {}).get("visible", True)}
    c.check(all(f.split("/")[0] in schemes for f in shown_frames),
            f"layout {pid}: only its scheme's frames are visible ({sorted(shown_frames)})")


# ----------------------------------------------------------------------------- Rerun import
def check_rerun_import(c: Checker, exp: Expected, mcap_path: Path, mcap_info: dict) -> None:
    """Rerun imports the same MCAP: `rerun mcap convert` succeeds, every topic becomes an
    entity, Foxglove FrameTransforms become Transform3D rows, the point clouds become Points3D
    (what its 3D view can draw), and the uavsim protobuf messages decode to the plan's values."""
    import subprocess
    import tempfile

    import rrd_reader

    rerun_cli = Path(sys.executable).parent / "rerun"
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "imported.rrd"
        proc = subprocess.run(
            [str(rerun_cli), "mcap", "convert", str(mcap_path), "-o", str(out),
             "--timeline-type", "duration", "--application-id", "uavsim-mcap-import"],
            capture_output=True, text=True)
        if not c.check(proc.returncode == 0 and out.is_file(),
                       f"rerun mcap convert failed: {proc.stderr[-2000:]}"):
            return
        from rerun.experimental import RrdReader

        reader = RrdReader(out)
        entities = set()
        transforms = 0
        points = defaultdict(int)
        planned = defaultdict(dict)
        for chunk in reader.stream().to_chunks():
            entities.add(chunk.entity_path)
            for entity, static, times, comps in rrd_reader.rows_of(chunk):
                if entity == "/tf" and "Transform3D:translation" in comps:
                    transforms += len(comps["Transform3D:translation"])
                if "Points3D:positions" in comps:
                    points[entity] += len(comps["Points3D:positions"])
                msg = comps.get("uavsim.PlannedSlot:message")
                if msg:
                    for m in msg:
                        planned[entity.split("/")[1]][m.get("slot") or 0] = m
        print(f"rerun mcap convert: {len(entities)} entities")
    missing = set(mcap_info.get("topics", {})) - entities
    c.check(not missing, f"Rerun's MCAP import lacks entities {sorted(missing)}")
    want_tf = exp.N * sum(2 if HAS_JAMMER[n] else 1 for n in exp.schemes)
    c.check(transforms == want_tf, f"Rerun's MCAP import: {transforms} Transform3D rows, expected {want_tf}")
    # D, then each disc's centre and its 65-point outline.
    want_points = 1 + 66 * len(eve_discs(exp.mission))
    c.check(points.get("/world/points", 0) == want_points,
            f"Rerun's MCAP import: /world/points as Points3D ({points.get('/world/points')}, expected {want_points})")
    for name, s in exp.schemes.items():
        uavs = 2 if HAS_JAMMER[name] else 1
        c.check(points.get(f"/{name}/plan/points", 0) == exp.N * uavs,
                f"Rerun's MCAP import: /{name}/plan/points as Points3D")
        got = planned.get(name, {})
        c.check(sorted(got) == list(range(exp.N)), f"Rerun's MCAP import: {name} planned slots")
        for n, m in got.items():
            c.close(f"Rerun's MCAP import {name} n={n} secrecy", m.get("secrecy_bps_hz") or 0.0,
                    s["plan"]["isr_bps_hz"][n])
            c.close(f"Rerun's MCAP import {name} n={n} p_s_mw", m.get("p_s_mw") or 0.0, s["pt"]["p_s"][n])


# ----------------------------------------------------------------------------- RRD
def check_rrd_identity(c: Checker, exp: Expected, rec, mcap_info) -> None:
    c.check(rec.application_id == "uavsim", f"application id {rec.application_id!r}")
    rid_prefix = f"uavsim-{exp.mission['name']}-seed{exp.seed}-"
    c.check(rec.recording_id.startswith(rid_prefix), f"recording id {rec.recording_id!r}")
    c.check(rec.blueprint_id == rec.recording_id, f"blueprint id {rec.blueprint_id!r} = the recording id")
    if mcap_info and mcap_info.get("recording_id"):
        c.check(rec.recording_id == mcap_info["recording_id"], "recording id = the MCAP's")
    # ViewDir codes: Up 1, Down 2, Right 3, Left 4, Forward 5, Back 6; Z-up is (Right, Forward, Up).
    c.check(rec.static_value("/world", "ViewCoordinates:xyz") == [[3, 5, 1]],
            f"rrd world is right-handed Z-up ({rec.static_value('/world', 'ViewCoordinates:xyz')})")
    c.check("log_time" not in rec.timelines, f"no wall-clock log_time timeline ({sorted(rec.timelines)})")
    c.check({"mission_time", "slot"} <= rec.timelines, f"mission_time and slot timelines ({sorted(rec.timelines)})")
    for slot, t in rec.slot_times.items():
        c.check(0 <= slot < exp.N and t == exp.time_ns(slot), f"rrd slot {slot} at mission_time {t}")
    # The recording's name and properties (the Sources and selection panels show them).
    c.check(rec.static_value("/__properties", "RecordingInfo:name") == [exp.mission["name"]],
            f"recording name {rec.static_value('/__properties', 'RecordingInfo:name')!r}")
    props = {e.split("/")[-1]: comps for e, comps in rec.static.items() if e.startswith("/__properties/")}
    mission = props.get("mission", {})
    for key, want in (("mission", exp.mission["name"]), ("seed", str(exp.seed)), ("slots", str(exp.N))):
        c.check(mission.get(key) == [want], f"property mission.{key} = {mission.get(key)!r}")
    for name, s in exp.schemes.items():
        p = props.get(name, {})
        c.check(p.get("method") == [s["plan"]["method"]], f"property {name}.method {p.get('method')!r}")
        c.check(p.get("asr_bps_hz") is not None and float(p["asr_bps_hz"][0]) == s["plan"]["asr_bps_hz"],
                f"property {name}.asr_bps_hz {p.get('asr_bps_hz')!r}")


def check_rrd_names(c: Checker, exp: Expected, rec) -> dict:
    """Every plot entity's series names: quantity, scheme and source. Returns
    entity -> [(field, source)] in instance order."""
    layout = {}
    for entity, comps in sorted(rec.static.items()):
        if not entity.startswith("/plots/"):
            continue
        _, _, family, scheme, source = entity.split("/")
        names = comps.get("SeriesLines:names")
        if not c.check(bool(names), f"{entity}: series names"):
            continue
        c.check(family in FAMILIES and scheme in exp.schemes, f"{entity}: a family and a scheme")
        fields = []
        for name in names:
            m = SERIES_NAME.match(name)
            symbols = PLANNED_SYMBOLS if source == "plan" else FLOWN_SYMBOLS
            ok = m is not None and m["scheme"] == scheme and m["symbol"] in symbols
            c.check(ok, f"{entity}: series name {name!r} carries quantity, scheme and source")
            if ok:
                want_source = "plan" if source == "plan" else None
                c.check(want_source is None or m["source"] == "plan", f"{entity}: {name!r} source")
                fields.append((symbols[m["symbol"]], m["source"]))
        colours = comps.get("SeriesLines:colors", [])
        c.check(len(colours) == len(names), f"{entity}: a colour per series")
        layout[entity] = fields
    return layout


def check_rrd_plots(c: Checker, exp: Expected, rec, layout: dict) -> None:
    for name in exp.schemes:
        plotted = {f for e, fs in layout.items() if e.split("/")[3] == name and e.endswith("/plan")
                   for f, _ in fs}
        want = set(PLANNED_SYMBOLS.values()) - (set() if HAS_JAMMER[name] else {"p_j_mw"})
        c.check(plotted == want, f"rrd {name}: every planned quantity plotted ({sorted(plotted)})")
    for entity, fields in layout.items():
        series = rec.series(entity, "Scalars:scalars")
        if not c.check(sorted(series) == list(range(exp.N)), f"{entity}: one row per slot"):
            continue
        scheme = entity.split("/")[3]
        for n in range(exp.N):
            row = series[n]
            if not c.check(len(row) == len(fields), f"{entity} n={n}: {len(row)} values, {len(fields)} names"):
                continue
            for value, (field, source) in zip(row, fields):
                if source == "plan":
                    want, rtol = exp.planned_value(scheme, field, n)
                    c.close(f"rrd {entity} {field} n={n}", value, want, rtol=rtol)
                elif exp.runs is not None:
                    k = int(source.split()[1])
                    ref = exp.runs.get((scheme, k))
                    if c.check(ref is not None, f"{entity}: run {k} is in --runs"):
                        c.close(f"rrd {entity} run {k} {field} n={n}", value, ref["slots"][n][field])


def check_rrd_scene(c: Checker, exp: Expected, rec) -> None:
    g = exp.mission["geometry"]
    for name, s in exp.schemes.items():
        pt = s["pt"]
        nodes = [("source", "q_s")] + ([("jammer", "q_j")] if HAS_JAMMER[name] else [])
        for node, key in nodes:
            pos = rec.series(f"/world/{name}/{node}", "Points3D:positions")
            trail = rec.series(f"/world/{name}/{node}/trail", "LineStrips3D:strips")
            c.check(sorted(pos) == list(range(exp.N)), f"rrd /world/{name}/{node}: a position per slot")
            route = rec.static_value(f"/world/{name}/{node}/route", "LineStrips3D:strips")
            c.check(route is not None and np.array_equal(np.float32(route[0]),
                                                         np.float32([[q[0], q[1], exp.H] for q in pt[key]])),
                    f"rrd /world/{name}/{node}/route")
            for n in range(exp.N):
                q = pt[key][n]
                want_p = np.float32([q[0], q[1], exp.H])
                c.check(n in pos and np.array_equal(np.float32(pos[n][0]), want_p),
                        f"rrd /world/{name}/{node} n={n} at {pos.get(n)}")
                want_t = np.float32([[p[0], p[1], exp.H] for p in pt[key][: n + 1]])
                got_t = trail.get(n)
                c.check(got_t is not None and len(got_t) == 1 and np.array_equal(np.float32(got_t[0]), want_t),
                        f"rrd /world/{name}/{node}/trail n={n}")
        labels = rec.static_value(f"/world/{name}/labels", "Points3D:labels")
        c.check(labels == [f"{n[0].upper()} · {name}" for n, _ in nodes], f"rrd {name} labels {labels}")
        if not HAS_JAMMER[name]:
            c.check(f"/world/{name}/jammer" not in rec.temporal, f"rrd: no jammer in {name}")
    for k, (wE, RE) in enumerate(eve_discs(exp.mission)):
        path = "/world/eve_estimate" if k == 0 else f"/world/eve_estimate/e{k + 1}"
        outline = rec.static_value(f"{path}/outline", "LineStrips3D:strips")
        if c.check(outline is not None and len(outline) == 1, f"rrd {path} outline present"):
            pts = np.asarray(outline[0], float)
            r = np.hypot(pts[:, 0] - wE[0], pts[:, 1] - wE[1])
            c.check(bool(np.all(np.abs(r - RE) < 1e-5)), f"rrd {path} radius R_E")
        half = rec.static_value(f"{path}/disc", "Ellipsoids3D:half_sizes")
        c.check(half is not None and abs(half[0][0] - RE) < 1e-6, f"rrd {path} filled disc {half}")
    dest = rec.static_value("/world/destination", "Points3D:positions")
    c.check(dest is not None and np.allclose(dest[0], [*g["destination"], 0.0]), "rrd D position")


def check_rrd_runs(c: Checker, exp: Expected, rec, mcap_info) -> list:
    """The runs the .rrd holds (from its plot entities' names), their links and eavesdroppers."""
    runs = set()
    for entity, comps in rec.static.items():
        if entity.startswith("/plots/") and not entity.endswith("/plan"):
            for name in comps.get("SeriesLines:names", []):
                m = SERIES_NAME.match(name)
                if m and m["source"].startswith("run "):
                    runs.add((m["scheme"], int(m["source"].split()[1])))
    runs = sorted(runs)
    if mcap_info is not None and "runs" in mcap_info:
        c.check(runs == mcap_info["runs"], f"rrd runs {runs} = the MCAP's")
    if exp.runs is not None:
        c.check(runs == sorted(exp.runs), "rrd holds every run of --runs")
        for name in exp.schemes:
            ks = sorted(k for n, k in exp.runs if n == name)
            if ks:
                check_rrd_links(c, exp, rec, name, ks)
        eves = {}
        for (name, k), ref in exp.runs.items():
            for w in ref_eves(ref):
                eves.setdefault((k, w), set()).add(name)
        got = []
        for entity in ("/world/true_eve/featured", "/world/true_eve/other_runs"):
            pos = rec.static_value(entity, "Points3D:positions", [])
            labels = rec.static_value(entity, "Points3D:labels", [])
            got += [(int(re.search(r"run (\d+)", l).group(1)), tuple(np.float32(p[:2])))
                    for p, l in zip(pos, labels)]
        want = sorted((k, tuple(np.float32(w))) for k, w in eves)
        c.check(sorted(got) == want, f"rrd: each run's true eavesdropper once ({len(got)} drawn, {len(want)} distinct)")
    return runs


def check_rrd_links(c: Checker, exp: Expected, rec, name: str, ks: list) -> None:
    links = [l for l in LINKS if HAS_JAMMER[name] or not l.startswith("jammer")]
    for entity, runs in ((f"/world/{name}/run_{ks[0]}/links", ks[:1]),
                         (f"/world/{name}/other_runs/links", ks[1:])):
        if not runs:
            continue
        colours = rec.series(entity, "LineStrips3D:colors")
        c.check(sorted(colours) == list(range(exp.N)), f"rrd {entity}: a row per slot")
        for n in range(exp.N):
            got = colours.get(n, [])
            ok = len(got) == len(runs) * len(links)
            i = 0
            for k in runs:
                los = exp.runs[(name, k)]["slots"][n]["los"]
                for l in links:
                    if ok:
                        r_, g_, b_, a_ = rrd_reader_unpack(got[i])
                        ok &= (g_ > r_) if los[l] else (r_ > g_)
                    i += 1
            c.check(ok, f"rrd {entity} n={n}: links coloured by LoS (runs {runs})")


def rrd_reader_unpack(packed):
    import rrd_reader

    return rrd_reader.unpack_rgba(packed)


def check_rrd_blueprint(c: Checker, exp: Expected, rec) -> None:
    import rrd_reader

    views, containers = rrd_reader.blueprint_views(rec)
    classes = defaultdict(int)
    for v in views.values():
        classes[v.get("class")] += 1
    n = len(exp.schemes)
    c.check(classes["3D"] == 1 + n, f"blueprint: {classes['3D']} 3D views (all schemes + one per scheme)")
    c.check(classes["TimeSeries"] == len(FAMILIES) * (1 + n), f"blueprint: {classes['TimeSeries']} plots")
    tabs = [cn for cn in containers.values() if cn.get("container_kind") == 4 or cn.get("container_kind") == "Tabs"]
    names = {cn.get("display_name") for cn in containers.values()}
    c.check(set(exp.schemes) <= names and "all schemes" in names, f"blueprint: a tab per scheme ({sorted(map(str, names))})")
    for path, v in views.items():
        if v.get("class") == "3D":
            eye = v["properties"].get("EyeControls3D", {})
            up = eye.get("EyeControls3D:eye_up")
            c.check(up == [0.0, 0.0, 1.0], f"blueprint {v.get('name')}: camera Z up ({up})")
        if v.get("class") == "TimeSeries":
            c.check(re.search(r"\(.+\)$", v.get("name", "")) is not None,
                    f"blueprint plot {v.get('name')!r} names its unit")
    del tabs


def check_rrd(c: Checker, exp: Expected, path: Path, mcap_info: dict | None) -> dict:
    import rrd_reader

    print(f"== RRD {path} ({path.stat().st_size} bytes)")
    rec = rrd_reader.read(path)
    info = {"digest": rec.digest}
    print(f"stores: {rec.stores_summary}, {rec.rows} rows")
    check_rrd_identity(c, exp, rec, mcap_info)
    layout = check_rrd_names(c, exp, rec)
    check_rrd_scene(c, exp, rec)
    check_rrd_plots(c, exp, rec, layout)
    info["runs"] = check_rrd_runs(c, exp, rec, mcap_info)
    check_rrd_blueprint(c, exp, rec)
    return info


# ----------------------------------------------------------------------------- main
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--plan", type=Path, required=True, help="the plan file (JSON)")
    ap.add_argument("--runs", type=Path, help="the recorded runs (JSON list of flown runs)")
    ap.add_argument("--seed", type=int, help="the Monte Carlo seed of the runs [default: the mission's]")
    ap.add_argument("--mcap", type=Path)
    ap.add_argument("--rrd", type=Path)
    ap.add_argument("--no-rerun-import", action="store_true",
                    help="skip converting the MCAP with `rerun mcap convert`")
    ap.add_argument("--layout", type=Path, help="a Foxglove layout to check against the MCAP")
    ap.add_argument("--json-schemas", type=Path,
                    default=Path(os.environ.get("FOXGLOVE_JSON_SCHEMAS", "")),
                    help="the official Foxglove JSON Schemas (made by run.sh)")
    args = ap.parse_args(argv)
    if args.mcap is None and args.rrd is None:
        ap.error("give --mcap and/or --rrd")
    exp = Expected(args.plan, args.runs, args.seed)
    c = Checker()
    mcap_info = None
    if args.mcap is not None:
        if not args.json_schemas.is_file():
            ap.error("--json-schemas (or FOXGLOVE_JSON_SCHEMAS) must name the schema file")
        mcap_info = check_mcap(c, exp, args.mcap, args.json_schemas)
        print(f"mcap content digest: {mcap_info.get('digest', '-')}")
        if args.layout is not None:
            check_layout(c, args.layout, mcap_info)
        if not args.no_rerun_import:
            check_rerun_import(c, exp, args.mcap, mcap_info)
    if args.rrd is not None:
        rrd_info = check_rrd(c, exp, args.rrd, mcap_info)
        print(f"rrd content digest: {rrd_info['digest']}")
    failed = len(c.failures)
    if failed > 50:
        print(f"... and {failed - 50} more failures")
    print(f"checks: {c.passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
