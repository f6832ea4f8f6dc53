"""Read a uavsim .rrd with rerun-sdk's RrdReader into plain Python tables for check.py.

Rows are taken from every chunk of the recording store, whatever the chunking; values keep
their exact arrow types (durations as integer nanoseconds, positions as float32). The digest
covers every row of the recording store except Rerun's time-based row ids, in a sorted order,
so it is the same for the same contents however Rerun chunked them.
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
    stores_summary: str = ""
    timelines: set = field(default_factory=set)
    slot_times: dict = field(default_factory=dict)
    has_3d_view: bool = False
    time_series_views: int = 0
    scalars: dict = field(default_factory=lambda: defaultdict(dict))
    points: dict = field(default_factory=lambda: defaultdict(dict))
    strips: dict = field(default_factory=lambda: defaultdict(dict))
    strip_colors: dict = field(default_factory=lambda: defaultdict(dict))
    static_points: dict = field(default_factory=dict)
    static_strips: dict = field(default_factory=dict)
    view_coordinates: dict = field(default_factory=dict)
    digest: str = ""
    rows: int = 0


def read(path: Path) -> Recording:
    reader = RrdReader(path)
    recordings = reader.recordings()
    blueprints = reader.blueprints()
    rec = Recording()
    rec.stores_summary = (f"{len(recordings)} recording(s), {len(blueprints)} blueprint(s)")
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
            lines.append(json.dumps([entity, static, times, _jsonable(comps)], sort_keys=True))
            slot = times.get("slot")
            if slot is not None and "mission_time" in times:
                prev = rec.slot_times.setdefault(slot, times["mission_time"])
                if prev != times["mission_time"]:
                    rec.slot_times[slot] = None  # disagreement, reported by check.py
            for name, value in comps.items():
                if name.startswith("ViewCoordinates:"):
                    rec.view_coordinates[entity] = value
            if "Scalars:scalars" in comps and slot is not None:
                values = comps["Scalars:scalars"]
                rec.scalars[entity][slot] = values[0] if len(values) == 1 else float("nan")
            if "Points3D:positions" in comps:
                if static:
                    rec.static_points[entity] = comps["Points3D:positions"]
                elif slot is not None:
                    rec.points[entity][slot] = comps["Points3D:positions"]
            if "LineStrips3D:strips" in comps:
                if static:
                    rec.static_strips[entity] = comps["LineStrips3D:strips"]
                elif slot is not None:
                    rec.strips[entity][slot] = comps["LineStrips3D:strips"]
                    colors = comps.get("LineStrips3D:colors", [])
                    labels = comps.get("LineStrips3D:labels", [])
                    if labels:
                        rec.strip_colors[entity][slot] = [
                            (l, unpack_rgba(c)) for l, c in zip(labels, colors)]
    lines.sort()
    h = hashlib.sha256()
    h.update(json.dumps([rec.application_id, rec.recording_id]).encode())
    for line in lines:
        h.update(line.encode())
        h.update(b"\n")
    rec.digest = h.hexdigest()

    # The blueprint: which views it opens with (its ids are random, so it is not digested).
    for bp in blueprints:
        for chunk in reader.stream(store=bp).to_chunks():
            for entity, _, _, comps in rows_of(chunk):
                for name, value in comps.items():
                    if name.endswith("class_identifier"):
                        for cls in value if isinstance(value, list) else [value]:
                            rec.has_3d_view |= cls == "3D"
                            rec.time_series_views += cls == "TimeSeries"
    return rec
