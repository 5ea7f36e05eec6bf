"""Decode an esail-bench MCAP file with the Python `mcap` library (an independent reader).

Prints one JSON object: message counts per topic, schema encodings, and the first message of
each topic decoded from JSON. Exit 3 when the `mcap` package is missing (the caller skips).
"""
import json
import sys

try:
    from mcap.reader import make_reader
except ImportError:
    sys.exit(3)


def main(path):
    counts, encodings, first, log_times = {}, {}, {}, {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        for schema, channel, message in reader.iter_messages():
            topic = channel.topic
            counts[topic] = counts.get(topic, 0) + 1
            encodings[topic] = [schema.encoding, channel.message_encoding]
            json.loads(schema.data)
            value = json.loads(message.data)
            first.setdefault(topic, value)
            log_times.setdefault(topic, []).append(message.log_time)
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    ordered = {t: all(a <= b for a, b in zip(v, v[1:])) for t, v in log_times.items()}
    print(json.dumps({
        "counts": counts,
        "encodings": encodings,
        "first": first,
        "log_time_ordered": ordered,
        "chunks": len(summary.chunk_indexes) if summary else 0,
        "compression": sorted({c.compression for c in summary.chunk_indexes}) if summary else [],
        "metadata": metadata,
    }))


if __name__ == "__main__":
    main(sys.argv[1])
