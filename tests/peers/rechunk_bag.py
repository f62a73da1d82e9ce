"""Rewrite a bag as other tools write it: chunked MCAP with compressed chunks (as Foxglove
and the mcap CLI write by default) and a metadata.yaml without custom_data (as
`ros2 bag record` writes).

  rechunk_bag.py SRC_BAG DST_BAG zstd|lz4|none
"""
import sys
from pathlib import Path

from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer
from ruamel.yaml import YAML


def main():
    src, dst, compression = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3]
    dst.mkdir(parents=True)
    yaml = YAML()
    meta = yaml.load((src / "metadata.yaml").read_text())
    info = meta["rosbag2_bagfile_information"]
    info.pop("custom_data", None)
    with open(dst / "metadata.yaml", "w") as f:
        yaml.dump(meta, f)
    kind = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}[compression]
    for name in info["relative_file_paths"]:
        with open(src / name, "rb") as fin, open(dst / name, "wb") as fout:
            # Small chunks, so that the bag spans many of them.
            w = Writer(fout, chunk_size=4096, compression=kind)
            w.start(profile="ros2", library="rechunk_bag.py")
            for rec in StreamReader(fin, skip_magic=False, emit_chunks=False).records:
                if isinstance(rec, Schema):
                    w.register_schema(rec.name, rec.encoding, rec.data)
                elif isinstance(rec, Channel):
                    w.register_channel(rec.topic, rec.message_encoding, rec.schema_id, rec.metadata)
                elif isinstance(rec, Message):
                    w.add_message(rec.channel_id, rec.log_time, rec.data, rec.publish_time, rec.sequence)
            w.finish()


if __name__ == "__main__":
    main()
