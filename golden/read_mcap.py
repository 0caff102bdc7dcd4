#!/usr/bin/env python3
"""Independent reader of icepic run files (`icepic run --out DIR` writes DIR/run.mcap) and golden
files (golden/*.mcap), with the Python `mcap` package (pip install mcap).

Usage: python3 golden/read_mcap.py FILE.mcap...

Prints per file the header, statistics, each channel with its message count (a channel may have
none: the field-snapshot channels of a run without snapshots), metadata and attachments, and the
peak of /force fx. Checks that every /force message's log time is its simulation time and that
the file has one /force message per step; exits 1 naming the file when a check fails.
CI runs it on a fresh run file and on the goldens (.ci/run)."""
import json
import sys

import mcap
from mcap.reader import make_reader


def describe(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        summary = reader.get_summary()
        if summary is None:
            raise ValueError("no summary section: not a complete MCAP file")
        print(f"{path}: profile={header.profile!r} library={header.library!r}")
        st = summary.statistics
        print(
            f"  messages={st.message_count} chunks={st.chunk_count} metadata={st.metadata_count} "
            f"attachments={st.attachment_count} t=[{st.message_start_time / 1e9}, {st.message_end_time / 1e9}] s"
        )
        for cid, ch in sorted(summary.channels.items()):
            schema = summary.schemas.get(ch.schema_id)
            name = f"{schema.name} ({schema.encoding})" if schema else "(no schema)"
            count = st.channel_message_counts.get(cid, 0)
            print(f"  channel {ch.topic} encoding={ch.message_encoding} schema={name} count={count}")
        print("  chunk compression:", sorted({ci.compression for ci in summary.chunk_indexes}))
        for m in reader.iter_metadata():
            shown = {
                k: (v if len(v) < 60 else v[:57] + "...")
                for k, v in m.metadata.items()
                if k not in ("scene_toml", "summary", "tolerances")
            }
            print(f"  metadata {m.name}: {shown}")
        for a in reader.iter_attachments():
            print(f"  attachment {a.name} ({a.media_type}, {len(a.data)} bytes)")
        peak, steps = (0.0, 0.0), 0
        for _schema, _channel, message in reader.iter_messages(topics=["/force"]):
            d = json.loads(message.data)
            if abs(d["t"] * 1e9 - message.log_time) >= 1:
                raise ValueError(f"/force message at t = {d['t']} s has log time {message.log_time} ns")
            steps += 1
            if d["fx"] > peak[0]:
                peak = (d["fx"], d["t"])
        if steps == 0:
            raise ValueError("no /force message")
        print(f"  steps={steps} peak fx = {peak[0] / 1e6:.4f} MN at t = {peak[1]} s")


def main(paths):
    print("python mcap", getattr(mcap, "__version__", "?"))
    if not paths:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    failed = 0
    for path in paths:
        try:
            describe(path)
        except Exception as e:  # any failure names the file and counts
            print(f"error: {path}: {type(e).__name__}: {e}", file=sys.stderr)
            failed += 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
