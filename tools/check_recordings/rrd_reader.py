"""Read a uavsim .rrd with rerun-sdk's RrdReader into plain Python tables for check.py.

Rows are taken from every chunk of the recording store and of the blueprint store, whatever
the chunking; values keep their exact arrow types (durations as integer nanoseconds,
positions as float32). The digest covers every row of both stores except Rerun's time-based
row ids, in a sorted order, so it is the same for the same contents (blueprint included)
however Rerun chunked them.
"""
from __future__ import annotations

import hashlib
import json
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import pyarrow as pa
from rerun.experimental import RrdReader


def _meta(f: pa.Field, key: str) -> str | None:
    if f.metadata is None:
        return None
    v = f.metadata.get(key.encode())
    return v.decode() if v is not None else None


def _column_values(col: pa.Array) -> list:
    """A column as Python values, durations and timestamps as integer nanoseconds."""
    if pa.types.is_duration(col.type) or pa.types.is_timestamp(col.type):
        col = col.cast(pa.int64())
    return col.to_pylist()


def _jsonable(v):
    if isinstance(v, bytes):
        return v.hex()
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    return v


def rows_of(chunk):
    """(entity, static, {timeline: value}, {component: value}) for every row of a chunk."""
    rb = chunk.to_record_batch()
    timelines, components = {}, {}
    for i, f in enumerate(rb.schema):
        kind = _meta(f, "rerun:kind")
        if kind == "index":
            timelines[f.name] = _column_values(rb.column(i))
        elif kind == "data":
            name = _meta(f, "rerun:component") or f.name
            components[name] = _column_values(rb.column(i))
    for r in range(rb.num_rows):
        yield (
            chunk.entity_path,
            chunk.is_static,
            {t: v[r] for t, v in timelines.items()},
            {c: v[r] for c, v in components.items() if v[r] is not None},
        )


def unpack_rgba(packed: int):
    """Rerun colours are 0xRRGGBBAA."""
    return ((packed >> 24) & 0xFF, (packed >> 16) & 0xFF, (packed >> 8) & 0xFF, packed & 0xFF)


@dataclass
class Recording:
    application_id: str = ""
    recording_id: str = ""
    blueprint_id: str = ""
    stores_summary: str = ""
    timelines: set = field(default_factory=set)
    slot_times: dict = field(default_factory=dict)
    # entity -> component -> value (static rows; a later row's component replaces an earlier)
    static: dict = field(default_factory=lambda: defaultdict(dict))
    # entity -> slot -> component -> value
    temporal: dict = field(default_factory=lambda: defaultdict(lambda: defaultdict(dict)))
    # (entity, {component: value}) of every blueprint row
    blueprint: list = field(default_factory=list)
    digest: str = ""
    rows: int = 0

    def static_value(self, entity: str, component: str, default=None):
        return self.static.get(entity, {}).get(component, default)

    def series(self, entity: str, component: str) -> dict:
        """slot -> value of one component of a temporal entity."""
        return {n: c[component] for n, c in self.temporal.get(entity, {}).items() if component in c}


def read(path: Path) -> Recording:
    reader = RrdReader(path)
    recordings = reader.recordings()
    blueprints = reader.blueprints()
    rec = Recording()
    rec.stores_summary = f"{len(recordings)} recording(s), {len(blueprints)} blueprint(s)"
    if len(recordings) != 1:
        raise SystemExit(f"{path}: expected one recording store, found {len(recordings)}")
    store = recordings[0]
    rec.application_id = store.application_id
    rec.recording_id = store.recording_id

    lines = []
    for chunk in reader.stream(store=store).to_chunks():
        for entity, static, times, comps in rows_of(chunk):
            rec.rows += 1
            rec.timelines |= set(times)
            lines.append(json.dumps(["recording", entity, static, times, _jsonable(comps)],
                                    sort_keys=True))
            slot = times.get("slot")
            if slot is not None and "mission_time" in times:
                prev = rec.slot_times.setdefault(slot, times["mission_time"])
                if prev != times["mission_time"]:
                    rec.slot_times[slot] = None  # disagreement, reported by check.py
            if static:
                rec.static[entity].update(comps)
            elif slot is not None:
                rec.temporal[entity][slot].update(comps)

    for bp in blueprints:
        rec.blueprint_id = bp.recording_id
        for chunk in reader.stream(store=bp).to_chunks():
            for entity, static, times, comps in rows_of(chunk):
                rec.blueprint.append((entity, comps))
                lines.append(json.dumps(["blueprint", entity, static, times, _jsonable(comps)],
                                        sort_keys=True))
    lines.sort()
    h = hashlib.sha256()
    h.update(json.dumps([rec.application_id, rec.recording_id, rec.blueprint_id]).encode())
    for line in lines:
        h.update(line.encode())
        h.update(b"\n")
    rec.digest = h.hexdigest()
    return rec


def one(v):
    """The single value of a one-instance component batch (else the batch)."""
    return v[0] if isinstance(v, list) and len(v) == 1 else v


def blueprint_views(rec: Recording):
    """{view path: {"class": ..., "name": ..., "contents": [...], "properties": {...}}} and
    {container path: {"name": ..., "kind": ..., "contents": [...], "active_tab": ...}}."""
    views, containers = {}, {}
    for entity, comps in rec.blueprint:
        parts = entity.strip("/").split("/")
        if parts[0] == "view" and len(parts) == 2:
            v = views.setdefault(entity, {"properties": {}})
            for name, value in comps.items():
                if name.endswith("class_identifier"):
                    v["class"] = one(value)
                elif name.endswith("display_name"):
                    v["name"] = one(value)
        elif parts[0] == "view" and len(parts) >= 3:
            v = views.setdefault("/" + "/".join(parts[:2]), {"properties": {}})
            if parts[2] == "ViewContents":
                for name, value in comps.items():
                    if name.endswith("query"):
                        v["contents"] = value
            else:
                v["properties"].setdefault(parts[2], {}).update({k: one(x) for k, x in comps.items()})
        elif parts[0] == "container":
            c = containers.setdefault(entity, {})
            for name, value in comps.items():
                for key in ("display_name", "container_kind", "active_tab"):
                    if name.endswith(key):
                        c[key] = one(value)
                if name.endswith("contents"):
                    c["contents"] = value
    return views, containers
