#!/usr/bin/env python3
"""Check uavsim recordings with the readers users rely on.

MCAP (Foxglove's `mcap` library + `mcap-protobuf-support`):
  - structure: summary section, statistics, chunk and message indexes, zstd chunks, the
    `uavsim` metadata record;
  - lists channels and schemas; the channel set is exactly the one the plan and runs call for;
  - every Foxglove schema's protobuf descriptor equals the official one (PyPI
    `foxglove-schemas-protobuf`, and `google.protobuf`'s own for Timestamp/Duration);
  - decodes every message; converts each Foxglove message to Foxglove's JSON form and validates
    it against the official JSON Schema (npm `@foxglove/schemas`, Draft 2020-12);
  - log time = publish time = every timestamp inside the message = the slot's mission time
    round(n T / N * 1e9) ns; per-channel sequences 1, 2, ...;
  - values against the plan file: P_S, P_J, zeta, positions, secrecy rate and harvested power
    (the plan's own per-slot arrays), I_M and I_E_max (recomputed by the independent
    tools/yardstick model), the UAV spheres, frames, trails and routes, D, the disc, and with
    --runs every flown value, the true eavesdropper and the LoS colours of the links.
RRD (rerun-sdk, same minor version as the `rerun` crate):
  - application and recording id, no wall-clock `log_time` timeline, the `mission_time` and
    `slot` timelines agree with each other and with the MCAP;
  - every scalar series and UAV position against the plan (and --runs), the disc, the blueprint
    (a 3D view and time-series views);
  - prints a content digest that does not depend on Rerun's time-based row and chunk ids.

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
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "yardstick"))
import model as yardstick  # noqa: E402  (the independent numpy model of docs/model.md)

SCHEMES = ("FUJ", "GJT", "WoJ")
HAS_JAMMER = {"FUJ": True, "GJT": True, "WoJ": False}

PLANNED_FIELDS = [
    "slot", "mission_time_s", "p_s_mw", "p_j_mw", "zeta", "main_bps_hz", "eve_bound_bps_hz",
    "secrecy_bps_hz", "smooth_secrecy_bps_hz", "harvested_mw", "source_x", "source_y",
    "jammer_x", "jammer_y", "altitude",
]
FLOWN_FIELDS = [
    "run", "slot", "mission_time_s", "main_bps_hz", "eve_bps_hz", "secrecy_bps_hz",
    "harvested_mw", "transmitting", "los_source_destination", "los_jammer_destination",
    "los_source_eve", "los_jammer_eve", "eve_x", "eve_y",
]
PLAN_SERIES = ["p_s_mw", "p_j_mw", "zeta", "main_bps_hz", "eve_bound_bps_hz",
               "secrecy_bps_hz", "harvested_mw"]
RUN_SERIES = ["main_bps_hz", "eve_bps_hz", "secrecy_bps_hz", "harvested_mw"]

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

    def __init__(self, plan_path: Path, runs_path: Path | None):
        plan = json.loads(plan_path.read_text())
        if plan.get("format") != "uavsim-plan":
            raise SystemExit(f"{plan_path}: not a uavsim plan file")
        self.plan = plan
        self.mission = plan["mission"]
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


def check_mcap(c: Checker, exp: Expected, path: Path, schemas_path: Path) -> dict:
    from google.protobuf import descriptor_pb2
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

        # Metadata.
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        um = meta.get("uavsim", {})
        c.check(bool(um), "metadata record 'uavsim' present")
        c.check(um.get("mission") == exp.mission["name"], f"metadata mission {um.get('mission')!r}")
        c.check(um.get("seed") == str(exp.mission["simulation"]["seed"]), f"metadata seed {um.get('seed')!r}")
        c.check(um.get("slots") == str(exp.N), f"metadata slots {um.get('slots')!r}")
        for name, s in exp.schemes.items():
            c.close(f"metadata {name}.asr_bps_hz", um.get(f"{name}.asr_bps_hz", "nan"), s["plan"]["asr_bps_hz"])
            c.check(um.get(f"{name}.method") == s["plan"]["method"], f"metadata {name}.method")
        info["recording_id"] = um.get("recording_id", "")

        # Channels and schemas.
        print("schemas:")
        for sid, sc in sorted(summary.schemas.items()):
            print(f"  {sid}: {sc.name} ({sc.encoding}, {len(sc.data)} bytes)")
        print("channels:")
        topics = {}
        for cid, ch in sorted(summary.channels.items()):
            sc = summary.schemas.get(ch.schema_id)
            count = stats.channel_message_counts.get(cid, 0)
            print(f"  {cid}: {ch.topic} [{sc.name if sc else '?'}] {ch.message_encoding}, {count} messages")
            topics[ch.topic] = sc.name if sc else None
            c.check(ch.message_encoding == "protobuf", f"{ch.topic} message encoding protobuf")

        expected_topics = {"/world/scene": "foxglove.SceneUpdate", "/tf": "foxglove.FrameTransforms"}
        run_keys = defaultdict(set)
        for name in exp.schemes:
            expected_topics[f"/{name}/plan/scene"] = "foxglove.SceneUpdate"
            expected_topics[f"/{name}/plan/source_trail"] = "foxglove.PosesInFrame"
            if HAS_JAMMER[name]:
                expected_topics[f"/{name}/plan/jammer_trail"] = "foxglove.PosesInFrame"
            expected_topics[f"/{name}/plan/slot"] = "uavsim.PlannedSlot"
        for topic in topics:
            parts = topic.split("/")
            if len(parts) == 5 and parts[2] == "run":
                run_keys[parts[1]].add(int(parts[3]))
        if exp.runs is not None:
            for (name, k) in exp.runs:
                expected_topics[f"/{name}/run/{k}/scene"] = "foxglove.SceneUpdate"
                expected_topics[f"/{name}/run/{k}/slot"] = "uavsim.FlownSlot"
        else:
            for name, ks in run_keys.items():
                for k in ks:
                    expected_topics[f"/{name}/run/{k}/scene"] = "foxglove.SceneUpdate"
                    expected_topics[f"/{name}/run/{k}/slot"] = "uavsim.FlownSlot"
        c.check(set(topics) == set(expected_topics),
                f"channel set: missing {sorted(set(expected_topics) - set(topics))}, "
                f"extra {sorted(set(topics) - set(expected_topics))}")
        for t, s in expected_topics.items():
            if t in topics:
                c.check(topics[t] == s, f"{t} has schema {topics[t]}, expected {s}")
        info["runs"] = sorted((n, k) for n, ks in run_keys.items() for k in ks)
        info["topics"] = topics

        # Schemas against the official definitions.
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

        validators = load_json_schemas(schemas_path)

        # Every message.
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
    check_mcap_values(c, exp, by_topic, info)
    return info


def stamp_ns(ts) -> int:
    return ts["sec"] * 1_000_000_000 + ts["nsec"]


def entity_map(scene):
    return {e["id"]: e for e in scene["entities"]}


def sphere_at(e):
    p = e["spheres"][0]["pose"]["position"]
    return p["x"], p["y"], p["z"]


def check_mcap_values(c: Checker, exp: Expected, by_topic, info) -> None:
    N, H = exp.N, exp.H
    g = exp.mission["geometry"]
    wD, wE, RE = g["destination"], g["eve_estimate"], float(g["eve_radius"])
    slot_times = [exp.time_ns(n) for n in range(N)]

    def check_times(topic, msgs):
        c.check([t for t, _ in msgs] == slot_times, f"{topic}: one message per slot at n T / N")

    world = by_topic.get("/world/scene", [])
    check_times("/world/scene", world)
    for t, scene in world:
        ents = entity_map(scene)
        for e in scene["entities"]:
            c.check(stamp_ns(e["timestamp"]) == t, f"/world/scene {e['id']} timestamp")
        if c.check({"destination", "eve_estimate_disc", "zone"} <= set(ents), "/world/scene entities"):
            x, y, z = sphere_at(ents["destination"])
            c.check((x, y, z) == (wD[0], wD[1], 0.0), f"D at {(x, y, z)}")
            cyl = ents["eve_estimate_disc"]["cylinders"][0]
            p = cyl["pose"]["position"]
            c.check((p["x"], p["y"]) == (wE[0], wE[1]), "disc centred on w_E_hat")
            c.close("disc diameter", cyl["size"]["x"], 2 * RE)
            pts = ents["eve_estimate_disc"]["lines"][0]["points"]
            c.check(all(abs(math.hypot(q["x"] - wE[0], q["y"] - wE[1]) - RE) < 1e-12 for q in pts),
                    "disc outline at distance R_E from w_E_hat")

    tf = defaultdict(dict)
    tf_msgs = by_topic.get("/tf", [])
    for t, m in tf_msgs:
        for tr in m["transforms"]:
            c.check(stamp_ns(tr["timestamp"]) == t and tr["parent_frame_id"] == "world",
                    f"/tf {tr['child_frame_id']} timestamp and parent")
            tf[tr["child_frame_id"]][t] = tr["translation"]

    for name, s in exp.schemes.items():
        pt = s["pt"]
        plan = s["plan"]
        slots = by_topic.get(f"/{name}/plan/slot", [])
        check_times(f"/{name}/plan/slot", slots)
        for n, (t, m) in enumerate(slots):
            label = f"/{name}/plan/slot n={n}"
            c.check(m["slot"] == n, f"{label}: slot field")
            c.close(f"{label} mission_time_s", m["mission_time_s"], t * 1e-9, rtol=1e-15)
            c.close(f"{label} p_s_mw", m["p_s_mw"], pt["p_s"][n])
            c.close(f"{label} p_j_mw", m["p_j_mw"], pt["p_j"][n])
            c.close(f"{label} zeta", m["zeta"], pt["zeta"][n])
            c.close(f"{label} source_x", m["source_x"], pt["q_s"][n][0])
            c.close(f"{label} source_y", m["source_y"], pt["q_s"][n][1])
            c.close(f"{label} jammer_x", m["jammer_x"], pt["q_j"][n][0])
            c.close(f"{label} jammer_y", m["jammer_y"], pt["q_j"][n][1])
            c.close(f"{label} altitude", m["altitude"], H)
            c.close(f"{label} secrecy_bps_hz = plan isr", m["secrecy_bps_hz"], plan["isr_bps_hz"][n])
            c.close(f"{label} harvested_mw = plan", m["harvested_mw"], plan["harvested_mw"][n])
            c.close(f"{label} I_M vs yardstick", m["main_bps_hz"], s["i_m"][n], rtol=MODEL_RTOL)
            c.close(f"{label} I_E_max vs yardstick", m["eve_bound_bps_hz"], s["i_e"][n], rtol=MODEL_RTOL)
            c.close(f"{label} harvested vs yardstick", m["harvested_mw"], s["e_h"][n], rtol=MODEL_RTOL)
            c.close(f"{label} secrecy = [I_M - I_E_max]_+", m["secrecy_bps_hz"],
                    max(m["main_bps_hz"] - m["eve_bound_bps_hz"], 0.0), atol=1e-12)
            c.close(f"{label} smooth = I_M - I_E_max", m["smooth_secrecy_bps_hz"],
                    m["main_bps_hz"] - m["eve_bound_bps_hz"], atol=1e-12)
        c.close(f"{name} ASR from the recorded secrecy rates",
                float(np.mean([m["secrecy_bps_hz"] for _, m in slots])) if slots else float("nan"),
                plan["asr_bps_hz"], rtol=1e-12)

        scenes = by_topic.get(f"/{name}/plan/scene", [])
        check_times(f"/{name}/plan/scene", scenes)
        for n, (t, scene) in enumerate(scenes):
            ents = entity_map(scene)
            for e in scene["entities"]:
                c.check(stamp_ns(e["timestamp"]) == t and e["frame_id"] == "world",
                        f"/{name}/plan/scene {e['id']} timestamp and frame")
            qs, qj = pt["q_s"][n], pt["q_j"][n]
            want = {"source", "source_route", "link_source_destination"}
            if HAS_JAMMER[name]:
                want |= {"jammer", "jammer_route", "link_jammer_destination"}
            if not c.check(set(ents) == want, f"/{name}/plan/scene n={n} entities {sorted(ents)}"):
                continue
            c.check(sphere_at(ents["source"]) == (qs[0], qs[1], H), f"{name} n={n} source sphere")
            route = [(p["x"], p["y"], p["z"]) for p in ents["source_route"]["lines"][0]["points"]]
            c.check(route == [(q[0], q[1], H) for q in pt["q_s"]], f"{name} source route")
            link = ents["link_source_destination"]["lines"][0]["points"]
            c.check([(p["x"], p["y"], p["z"]) for p in link] == [(qs[0], qs[1], H), (wD[0], wD[1], 0.0)],
                    f"{name} n={n} S-D link endpoints")
            if HAS_JAMMER[name]:
                c.check(sphere_at(ents["jammer"]) == (qj[0], qj[1], H), f"{name} n={n} jammer sphere")
                route = [(p["x"], p["y"], p["z"]) for p in ents["jammer_route"]["lines"][0]["points"]]
                c.check(route == [(q[0], q[1], H) for q in pt["q_j"]], f"{name} jammer route")

        nodes = [("source", "q_s")] + ([("jammer", "q_j")] if HAS_JAMMER[name] else [])
        for node, key in nodes:
            frames = tf.get(f"{name}/{node}", {})
            c.check(sorted(frames) == slot_times, f"/tf {name}/{node}: one transform per slot")
            for n, t in enumerate(slot_times):
                tr = frames.get(t)
                q = pt[key][n]
                c.check(tr is not None and (tr["x"], tr["y"], tr["z"]) == (q[0], q[1], H),
                        f"/tf {name}/{node} n={n} translation")
            trails = by_topic.get(f"/{name}/plan/{node}_trail", [])
            check_times(f"/{name}/plan/{node}_trail", trails)
            for n, (t, m) in enumerate(trails):
                poses = [(p["position"]["x"], p["position"]["y"], p["position"]["z"]) for p in m["poses"]]
                c.check(stamp_ns(m["timestamp"]) == t and m["frame_id"] == "world", f"{name} {node} trail stamp")
                c.check(poses == [(q[0], q[1], H) for q in pt[key][: n + 1]], f"{name} {node} trail n={n}")

    for name, k in info.get("runs", []):
        pt = exp.schemes[name]["pt"] if name in exp.schemes else None
        c.check(pt is not None, f"run {k} of {name} has a plan")
        if pt is None:
            continue
        slots = by_topic.get(f"/{name}/run/{k}/slot", [])
        scenes = by_topic.get(f"/{name}/run/{k}/scene", [])
        check_times(f"/{name}/run/{k}/slot", slots)
        check_times(f"/{name}/run/{k}/scene", scenes)
        ref = exp.runs.get((name, k)) if exp.runs is not None else None
        for n, ((t, m), (_, scene)) in enumerate(zip(slots, scenes)):
            label = f"/{name}/run/{k} n={n}"
            c.check(m["run"] == k and m["slot"] == n, f"{label}: run and slot fields")
            if ref is not None:
                fs = ref["slots"][n]
                for fld in ("main_bps_hz", "eve_bps_hz", "secrecy_bps_hz", "harvested_mw"):
                    c.close(f"{label} {fld}", m[fld], fs[fld])
                c.check(m["transmitting"] == fs["transmitting"], f"{label} transmitting")
                for l in ("source_destination", "jammer_destination", "source_eve", "jammer_eve"):
                    c.check(m[f"los_{l}"] == fs["los"][l], f"{label} LoS {l}")
                c.check((m["eve_x"], m["eve_y"]) == tuple(ref["eve_position"]), f"{label} eve position")
            ents = entity_map(scene)
            want = {"eve", "link_source_destination", "link_source_eve"}
            if HAS_JAMMER[name]:
                want |= {"link_jammer_destination", "link_jammer_eve"}
            if not c.check(set(ents) == want, f"{label} scene entities {sorted(ents)}"):
                continue
            c.check(sphere_at(ents["eve"]) == (m["eve_x"], m["eve_y"], 0.0), f"{label} true eve sphere")
            qs, qj = pt["q_s"][n], pt["q_j"][n]
            ends = {
                "source_destination": [(qs[0], qs[1], H), (wD[0], wD[1], 0.0)],
                "source_eve": [(qs[0], qs[1], H), (m["eve_x"], m["eve_y"], 0.0)],
                "jammer_destination": [(qj[0], qj[1], H), (wD[0], wD[1], 0.0)],
                "jammer_eve": [(qj[0], qj[1], H), (m["eve_x"], m["eve_y"], 0.0)],
            }
            for l, pts in ends.items():
                e = ents.get(f"link_{l}")
                if e is None:
                    continue
                line = e["lines"][0]
                c.check([(p["x"], p["y"], p["z"]) for p in line["points"]] == pts, f"{label} {l} endpoints")
                col = line["color"]
                los = m[f"los_{l}"]
                # LoS links green, NLoS links red (docs/viewing.md).
                c.check((col["g"] > col["r"]) if los else (col["r"] > col["g"]),
                        f"{label} {l} coloured {'LoS' if los else 'NLoS'}")
    if exp.runs is not None:
        c.check(sorted(exp.runs) == info.get("runs", []), "every run of --runs is recorded")


def check_layout(c: Checker, layout_path: Path, mcap_info: dict) -> None:
    """Every topic and field the Foxglove layout names is in the recording (run topics may be
    absent when the recording holds no runs)."""
    layout = json.loads(layout_path.read_text())
    topics = mcap_info.get("topics", {})
    fields = {"uavsim.PlannedSlot": PLANNED_FIELDS, "uavsim.FlownSlot": FLOWN_FIELDS}
    has_runs = bool(mcap_info.get("runs"))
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
        if pid.startswith("3D!"):
            for topic in cfg["topics"]:
                c.check(topic in topics or ("/run/" in topic and not has_runs),
                        f"layout {pid}: topic {topic} is recorded")
        if pid.startswith("Plot!"):
            for path in cfg["paths"]:
                topic, _, field = path["value"].partition(".")
                if "/run/" in topic and not has_runs:
                    continue
                ok = topic in topics and field in fields.get(topics[topic], [])
                c.check(ok, f"layout {pid}: {path['value']} is a recorded field")


def check_rerun_import(c: Checker, exp: Expected, mcap_path: Path, mcap_info: dict) -> None:
    """Rerun imports the same MCAP: `rerun mcap convert` succeeds, every topic becomes an
    entity, Foxglove FrameTransforms become Transform3D rows, and the uavsim protobuf messages
    decode to the plan's values."""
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
        planned = defaultdict(dict)
        for chunk in reader.stream().to_chunks():
            entities.add(chunk.entity_path)
            for entity, static, times, comps in rrd_reader.rows_of(chunk):
                if static:
                    continue
                if entity == "/tf" and "Transform3D:translation" in comps:
                    transforms += len(comps["Transform3D:translation"])
                msg = comps.get("uavsim.PlannedSlot:message")
                if msg:
                    for m in msg:
                        planned[entity.split("/")[1]][m.get("slot") or 0] = m
        print(f"rerun mcap convert: {len(entities)} entities")
    missing = set(mcap_info.get("topics", {})) - entities
    c.check(not missing, f"Rerun's MCAP import lacks entities {sorted(missing)}")
    want_tf = exp.N * sum(2 if HAS_JAMMER[n] else 1 for n in exp.schemes)
    c.check(transforms == want_tf, f"Rerun's MCAP import: {transforms} Transform3D rows, expected {want_tf}")
    for name, s in exp.schemes.items():
        got = planned.get(name, {})
        c.check(sorted(got) == list(range(exp.N)), f"Rerun's MCAP import: {name} planned slots")
        for n, m in got.items():
            c.close(f"Rerun's MCAP import {name} n={n} secrecy", m.get("secrecy_bps_hz") or 0.0,
                    s["plan"]["isr_bps_hz"][n])
            c.close(f"Rerun's MCAP import {name} n={n} p_s_mw", m.get("p_s_mw") or 0.0, s["pt"]["p_s"][n])


# ----------------------------------------------------------------------------- RRD
def check_rrd(c: Checker, exp: Expected, path: Path, mcap_info: dict | None) -> dict:
    import rrd_reader

    print(f"== RRD {path} ({path.stat().st_size} bytes)")
    rec = rrd_reader.read(path)
    info = {"digest": rec.digest}
    print(f"stores: {rec.stores_summary}")
    c.check(rec.application_id == "uavsim", f"application id {rec.application_id!r}")
    rid_prefix = f"uavsim-{exp.mission['name']}-seed{exp.mission['simulation']['seed']}-"
    c.check(rec.recording_id.startswith(rid_prefix), f"recording id {rec.recording_id!r}")
    if mcap_info and mcap_info.get("recording_id"):
        c.check(rec.recording_id == mcap_info["recording_id"], "recording id = the MCAP's")
    # ViewDir codes: Up 1, Down 2, Right 3, Left 4, Forward 5, Back 6; Z-up is (Right, Forward, Up).
    c.check(rec.view_coordinates.get("/world") == [[3, 5, 1]],
            f"rrd world is right-handed Z-up ({rec.view_coordinates.get('/world')})")
    c.check("log_time" not in rec.timelines, f"no wall-clock log_time timeline ({sorted(rec.timelines)})")
    c.check({"mission_time", "slot"} <= rec.timelines, f"mission_time and slot timelines ({sorted(rec.timelines)})")
    c.check(rec.has_3d_view and rec.time_series_views >= 1,
            f"blueprint: 3D view {rec.has_3d_view}, {rec.time_series_views} time-series views")
    for slot, t in rec.slot_times.items():
        c.check(0 <= slot < exp.N and t == exp.time_ns(slot), f"rrd slot {slot} at mission_time {t}")

    for name, s in exp.schemes.items():
        pt, plan = s["pt"], s["plan"]
        want = {
            "p_s_mw": (pt["p_s"], 0.0), "p_j_mw": (pt["p_j"], 0.0), "zeta": (pt["zeta"], 0.0),
            "secrecy_bps_hz": (np.asarray(plan["isr_bps_hz"]), 0.0),
            "harvested_mw": (np.asarray(plan["harvested_mw"]), 0.0),
            "main_bps_hz": (s["i_m"], MODEL_RTOL), "eve_bound_bps_hz": (s["i_e"], MODEL_RTOL),
        }
        for q in PLAN_SERIES:
            series = rec.scalars.get(f"/plots/{q}/plan/{name}")
            if not c.check(series is not None and sorted(series) == list(range(exp.N)),
                           f"rrd /plots/{q}/plan/{name}: one scalar per slot"):
                continue
            ref, rtol = want[q]
            for n in range(exp.N):
                c.close(f"rrd /plots/{q}/plan/{name} n={n}", series[n], ref[n], rtol=rtol)
        nodes = [("source", "q_s")] + ([("jammer", "q_j")] if HAS_JAMMER[name] else [])
        for node, key in nodes:
            pos = rec.points.get(f"/world/{name}/{node}", {})
            trail = rec.strips.get(f"/world/{name}/{node}/trail", {})
            c.check(sorted(pos) == list(range(exp.N)), f"rrd /world/{name}/{node}: a position per slot")
            for n in range(exp.N):
                q = pt[key][n]
                want_p = np.float32([q[0], q[1], exp.H])
                c.check(n in pos and np.array_equal(np.float32(pos[n][0]), want_p),
                        f"rrd /world/{name}/{node} n={n} at {pos.get(n)}")
                want_t = np.float32([[p[0], p[1], exp.H] for p in pt[key][: n + 1]])
                got_t = trail.get(n)
                c.check(got_t is not None and len(got_t) == 1 and np.array_equal(np.float32(got_t[0]), want_t),
                        f"rrd /world/{name}/{node}/trail n={n}")
        if not HAS_JAMMER[name]:
            c.check(f"/world/{name}/jammer" not in rec.points, f"rrd: no jammer in {name}")

    g = exp.mission["geometry"]
    disc = rec.static_strips.get("/world/eve_estimate/disc")
    if c.check(disc is not None and len(disc) == 1, "rrd disc present"):
        pts = np.asarray(disc[0], float)
        r = np.hypot(pts[:, 0] - g["eve_estimate"][0], pts[:, 1] - g["eve_estimate"][1])
        c.check(bool(np.all(np.abs(r - g["eve_radius"]) < 1e-5)), "rrd disc radius R_E")
    dest = rec.static_points.get("/world/destination")
    c.check(dest is not None and np.allclose(dest[0], [*g["destination"], 0.0]), "rrd D position")

    runs_rrd = sorted({(p.split("/")[4], int(p.split("/")[5])) for p in rec.scalars
                       if p.startswith("/plots/") and p.split("/")[3] == "run"})
    info["runs"] = runs_rrd
    if mcap_info is not None and "runs" in mcap_info:
        c.check(runs_rrd == mcap_info["runs"], f"rrd runs {runs_rrd} = the MCAP's")
    if exp.runs is not None:
        c.check(runs_rrd == sorted(exp.runs), "rrd holds every run of --runs")
        for (name, k), ref in sorted(exp.runs.items()):
            for q in RUN_SERIES:
                series = rec.scalars.get(f"/plots/{q}/run/{name}/{k}", {})
                c.check(sorted(series) == list(range(exp.N)), f"rrd /plots/{q}/run/{name}/{k} per slot")
                for n in range(exp.N):
                    c.close(f"rrd {q} run {name}/{k} n={n}", series.get(n, float("nan")),
                            ref["slots"][n][q])
            eve = rec.static_points.get(f"/world/{name}/run/{k}/eve")
            c.check(eve is not None and np.allclose(eve[0], [*ref["eve_position"], 0.0]),
                    f"rrd true eve of {name} run {k}")
            links = rec.strip_colors.get(f"/world/{name}/run/{k}/links", {})
            for n in range(exp.N):
                los = ref["slots"][n]["los"]
                names = ["source_destination", "source_eve"] + (
                    ["jammer_destination", "jammer_eve"] if HAS_JAMMER[name] else [])
                got = links.get(n)
                ok = got is not None and len(got) == len(names)
                if ok:
                    for (lname, (r_, g_, b_, a_)), l in zip(got, names):
                        ok &= lname == l and ((g_ > r_) if los[l] else (r_ > g_))
                c.check(ok, f"rrd {name} run {k} n={n} links coloured by LoS")
    return info


# ----------------------------------------------------------------------------- main
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--plan", type=Path, required=True, help="the plan file (JSON)")
    ap.add_argument("--runs", type=Path, help="the recorded runs (JSON list of flown runs)")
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
    exp = Expected(args.plan, args.runs)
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
