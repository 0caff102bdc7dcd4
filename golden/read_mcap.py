#!/usr/bin/env python3
"""Independent check of icepic MCAP files with the Python `mcap` package (pip install mcap).

Usage: python3 golden/read_mcap.py golden/*.mcap
Prints header, statistics, channels, metadata and attachments, and the peak of /force fx.
Not used by CI."""
import sys, json
from mcap.reader import make_reader
import mcap
print("python mcap", mcap.__version__ if hasattr(mcap, "__version__") else "?")
for path in sys.argv[1:]:
    with open(path, "rb") as f:
        r = make_reader(f)
        h = r.get_header()
        s = r.get_summary()
        print(f"{path}: profile={h.profile!r} library={h.library!r}")
        st = s.statistics
        print(f"  messages={st.message_count} chunks={st.chunk_count} metadata={st.metadata_count} attachments={st.attachment_count} t=[{st.message_start_time/1e9}, {st.message_end_time/1e9}] s")
        for cid, ch in sorted(s.channels.items()):
            sc = s.schemas[ch.schema_id]
            print(f"  channel {ch.topic} encoding={ch.message_encoding} schema={sc.name} ({sc.encoding}) count={st.channel_message_counts[cid]}")
        print("  chunk compression:", sorted({ci.compression for ci in s.chunk_indexes}))
        for m in r.iter_metadata():
            keys = {k: (v if len(v) < 60 else v[:57] + "...") for k, v in m.metadata.items() if k not in ("scene_toml", "summary", "tolerances")}
            print(f"  metadata {m.name}: {keys}")
        for a in r.iter_attachments():
            print(f"  attachment {a.name} ({a.media_type}, {len(a.data)} bytes)")
        peak = (0, 0)
        for schema, channel, message in r.iter_messages(topics=["/force"]):
            d = json.loads(message.data)
            assert abs(d["t"] * 1e9 - message.log_time) < 1
            if d["fx"] > peak[0]:
                peak = (d["fx"], d["t"])
        print(f"  peak fx = {peak[0]/1e6:.4f} MN at t = {peak[1]} s")
