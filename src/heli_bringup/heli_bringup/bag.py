"""Writing rosbag2-compatible bags (Jazzy: metadata version 9, MCAP storage).

A bag is a directory ``NAME/`` holding ``metadata.yaml`` and ``NAME_0.mcap``, as
``ros2 bag record -s mcap`` writes it: MCAP profile ``ros2``; one schema per message type
named ``pkg/msg/Type`` with encoding ``ros2msg`` and the full definition (the type's
``.msg`` text, then each dependency after a line of 80 ``=`` and ``MSG: pkg/Type``);
message encoding ``cdr``; channel metadata ``offered_qos_profiles`` (YAML) and
``topic_type_hash`` (RIHS01, from the installed ``.json``); a metadata record
``rosbag2`` whose ``serialized_metadata`` is the BagMetadata YAML with ``version: 9`` at
its top (metadata.yaml holds the same node under ``rosbag2_bagfile_information:``); log
and publish times in integer nanoseconds of (sim) time. ``offered_qos_profiles`` (in the
channel metadata, and structured in metadata.yaml) lists one profile per publisher as
DDS discovery reports it, which is what ``ros2 bag record`` records: history
``unknown``, depth 0, the publisher's reliability and durability, infinite durations
``{sec: 9223372036, nsec: 854775807}``, liveliness ``automatic``.

The message definitions and hashes come from heli_ros.interfaces (the installed interface
packages, and the one held there: tf2_msgs/msg/TFMessage).
"""
from __future__ import annotations

import os
import time
from contextlib import contextmanager
from pathlib import Path

import yaml
from mcap.writer import CompressionType, Writer

from heli_ros.interfaces import message_definition, type_hash


class BagError(RuntimeError):
    """A bag cannot be written or read as asked."""



class BagWriteError(BagError):
    """Writing a bag failed on the way (a full disk, a file-size limit, an I/O error): the
    recording stops; what was written is in completed chunks (``heli bag recover``)."""


#: A recording's chunk is finished and written out at least this often, of the messages'
#: time and of wall time [s]: a hard kill loses at most about that much of the flight.
FLUSH_PERIOD_S = 1.0


_INFINITE_NS = 9_223_372_036_854_775_807  # RMW_DURATION_INFINITE: {9223372036 s, 854775807 ns}


def qos_dict(qos) -> dict:
    """A publisher's QoS as ``ros2 bag record`` (Jazzy, metadata version 9) records it:
    the profile the middleware's discovery reports for the publisher
    (``get_publishers_info_by_topic``), in rosbag2_storage's YAML encoding (qos.cpp: the
    policies as rmw's strings, durations as ``{sec, nsec}``).

    Discovery does not carry history and depth (``unknown``, 0); a duration left unset is
    infinite; Fast DDS's default liveliness is ``automatic``. So a profile as declared
    (``topics.LOCKSTEP_QOS``) and the same profile as discovered give the same entry."""
    from rclpy.qos import DurabilityPolicy, LivelinessPolicy, ReliabilityPolicy

    def dur(d):
        ns = d.nanoseconds if 0 < d.nanoseconds < _INFINITE_NS else _INFINITE_NS
        return {'sec': ns // 1_000_000_000, 'nsec': ns % 1_000_000_000}
    defaults = {ReliabilityPolicy.SYSTEM_DEFAULT: ReliabilityPolicy.RELIABLE,
                DurabilityPolicy.SYSTEM_DEFAULT: DurabilityPolicy.VOLATILE,
                LivelinessPolicy.SYSTEM_DEFAULT: LivelinessPolicy.AUTOMATIC}
    return {'history': 'unknown', 'depth': 0,
            'reliability': defaults.get(qos.reliability, qos.reliability).name.lower(),
            'durability': defaults.get(qos.durability, qos.durability).name.lower(),
            'deadline': dur(qos.deadline), 'lifespan': dur(qos.lifespan),
            'liveliness': defaults.get(qos.liveliness, qos.liveliness).name.lower(),
            'liveliness_lease_duration': dur(qos.liveliness_lease_duration),
            'avoid_ros_namespace_conventions': bool(qos.avoid_ros_namespace_conventions)}


def qos_yaml(profiles: list[dict]) -> str:
    """The channel metadata ``offered_qos_profiles``: the profiles as a YAML sequence, as
    rosbag2_storage's serialize_rclcpp_qos_vector dumps it (no trailing newline)."""
    return yaml.safe_dump(profiles, sort_keys=False).rstrip('\n')


class BagWriter:
    """Stream messages into a new bag directory; ``close()`` finishes it.

    Chunks of ``chunk_size`` bytes go to disk as they fill (memory stays bounded), and at
    least every ``flush_period_s`` of message time or of wall time (FLUSH_PERIOD_S: what
    a hard kill can lose). A write that fails (a full disk, ...) is a BagWriteError; the
    writer is then ``failed`` and ``close()`` keeps what it can without raising again."""

    def __init__(self, bag_dir: str | os.PathLike, chunk_size: int = 1 << 20,
                 flush_period_s: float = FLUSH_PERIOD_S):
        self.dir = Path(bag_dir)
        if self.dir.exists() and any(self.dir.iterdir()):
            raise BagError(f'{self.dir}: already exists and is not empty')
        self.failed: str | None = None
        self.file_name = f'{self.dir.name}_0.mcap'
        try:
            self.dir.mkdir(parents=True, exist_ok=True)
            self._f = open(self.dir / self.file_name, 'wb')
            self._w = Writer(self._f, chunk_size=chunk_size, compression=CompressionType.ZSTD)
            self._w.start(profile='ros2', library='heli-fc rosbag2-compatible writer')
        except OSError as exc:
            raise BagError(f'{self.dir}: cannot create the bag: {exc.strerror or exc}') from None
        self._flush_ns = int(flush_period_s * 1e9)
        self._chunk_t0 = None  # the first message time of the chunk being filled [ns]
        self._wall_flushed = time.monotonic()
        self._schemas: dict[str, int] = {}
        self.topics: dict[str, dict] = {}
        self.t_min = None
        self.t_max = None
        self.closed = False
        self.custom_data: dict[str, str] = {}

    def set_run_info(self, info: dict[str, str]) -> None:
        """Describe the run (scenario, preset, ...): kept in custom_data, and written at once
        as an MCAP metadata record ``heli_run`` so that a hard-killed bag still has it."""
        self.custom_data.update(info)
        self._w.add_metadata('heli_run', {k: str(v) for k, v in info.items()})

    def add_topic(self, topic: str, type_name: str, qos) -> None:
        """A topic and the QoS its publishers offer: one rclpy QoSProfile, or a list with
        one per publisher (as ``ros2 bag record`` lists them)."""
        if topic in self.topics:
            return
        if type_name not in self._schemas:
            self._schemas[type_name] = self._w.register_schema(
                name=type_name, encoding='ros2msg', data=message_definition(type_name).encode())
        profiles = [qos_dict(q) for q in (qos if isinstance(qos, (list, tuple)) else [qos])]
        h = type_hash(type_name)
        cid = self._w.register_channel(topic=topic, message_encoding='cdr',
                                       schema_id=self._schemas[type_name],
                                       metadata={'offered_qos_profiles': qos_yaml(profiles),
                                                 'topic_type_hash': h})
        self.topics[topic] = {'id': cid, 'type': type_name, 'qos': profiles, 'hash': h, 'count': 0}

    def add_topic_raw(self, topic: str, schema, channel_metadata: dict) -> None:
        """A topic copied from another MCAP file (its schema and channel metadata as they are)."""
        if schema.name not in self._schemas:
            self._schemas[schema.name] = self._w.register_schema(
                name=schema.name, encoding=schema.encoding, data=schema.data)
        cid = self._w.register_channel(topic=topic, message_encoding='cdr',
                                       schema_id=self._schemas[schema.name],
                                       metadata=dict(channel_metadata))
        qos = yaml.safe_load(channel_metadata.get('offered_qos_profiles', '')) or []
        self.topics[topic] = {'id': cid, 'type': schema.name, 'qos': qos,
                              'hash': channel_metadata.get('topic_type_hash', ''), 'count': 0}

    @contextmanager
    def _guard(self, what: str):
        """An OSError while writing marks the writer failed, as a BagWriteError; a writer
        that failed before refuses at once."""
        if self.failed:
            raise BagWriteError(self.failed)
        try:
            yield
        except OSError as exc:
            n = sum(c['count'] for c in self.topics.values())
            self.failed = (f'{self.dir}: cannot write ({what}): {exc.strerror or exc}, after '
                           f'{n} messages; what was written is in its completed chunks: heli '
                           f'bag recover {self.dir} NEW_BAG restores it')
            raise BagWriteError(self.failed) from None

    def write(self, topic: str, t_ns: int, data: bytes) -> None:
        """One serialized (CDR) message at time t_ns [ns]."""
        ch = self.topics[topic]
        with self._guard('a message'):
            self._w.add_message(channel_id=ch['id'], log_time=int(t_ns), publish_time=int(t_ns),
                                data=data, sequence=ch['count'])
            if self._chunk_t0 is None:
                self._chunk_t0 = t_ns
            now = time.monotonic()
            if (abs(t_ns - self._chunk_t0) >= self._flush_ns
                    or now - self._wall_flushed >= self._flush_ns * 1e-9):
                self._w.flush()  # the chunk out: a hard kill loses at most this much
                self._chunk_t0, self._wall_flushed = None, now
        ch['count'] += 1
        self.t_min = t_ns if self.t_min is None else min(self.t_min, t_ns)
        self.t_max = t_ns if self.t_max is None else max(self.t_max, t_ns)

    def metadata(self) -> dict:
        """The BagMetadata node (``version: 9`` at its top), as rosbag2 writes it into the
        MCAP ``rosbag2`` record; metadata.yaml wraps it in ``rosbag2_bagfile_information``."""
        start = self.t_min or 0
        dur = (self.t_max or 0) - start
        total = sum(c['count'] for c in self.topics.values())
        return {
            'version': 9, 'storage_identifier': 'mcap',
            'duration': {'nanoseconds': dur}, 'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': total,
            'topics_with_message_count': [
                {'topic_metadata': {'name': t, 'type': c['type'], 'serialization_format': 'cdr',
                                    'offered_qos_profiles': list(c['qos']),
                                    'type_description_hash': c['hash']},
                 'message_count': c['count']} for t, c in self.topics.items()],
            'compression_format': '', 'compression_mode': '',
            'relative_file_paths': [self.file_name],
            'files': [{'path': self.file_name, 'starting_time': {'nanoseconds_since_epoch': start},
                       'duration': {'nanoseconds': dur}, 'message_count': total}],
            'custom_data': dict(self.custom_data), 'ros_distro': 'jazzy'}

    def close(self) -> None:
        """Finish the MCAP file (summary, footer) and write metadata.yaml. A writer that
        failed before keeps what it has (no second error: the first one said it); a
        failure here is a BagWriteError."""
        if self.closed:
            return
        self.closed = True
        meta = self.metadata()
        failed = self.failed
        try:
            with self._guard('the summary and metadata.yaml'):
                # rosbag2_storage_mcap (update_metadata): YAML::Dump of the bare BagMetadata
                # node; rosbag2_storage (MetadataIo::write_metadata): metadata.yaml wraps it
                self._w.add_metadata('rosbag2', {
                    'serialized_metadata': yaml.safe_dump(meta, sort_keys=False).rstrip('\n')})
                self._w.finish()
                self._f.close()
                (self.dir / 'metadata.yaml').write_text(
                    yaml.safe_dump({'rosbag2_bagfile_information': meta}, sort_keys=False))
        except BagWriteError:
            try:
                self._f.close()
            except OSError:
                pass
            if failed is None:
                raise


def recover(src: str | os.PathLike, dst: str | os.PathLike) -> dict:
    """Rebuild a bag from the MCAP file of a recording that was killed hard: every
    message in the completed chunks (a killed writer leaves no summary, no footer and no
    metadata.yaml) is copied into a new, complete bag at dst. Returns counts per topic."""
    import struct

    from mcap.exceptions import McapError
    from mcap.records import Channel, Header, Message, Metadata, Schema
    from mcap.stream_reader import StreamReader
    src = Path(src)
    if not src.exists():
        raise BagError(f'{src}: no such file or directory')
    files = sorted(src.glob('*.mcap')) if src.is_dir() else [src]
    if not files:
        raise BagError(f'{src}: no .mcap file to recover')
    def records(f):
        """The records of one file up to its cut (mcap's EndOfFile is an McapError)."""
        try:
            stream = open(f, 'rb')
        except OSError as exc:
            raise BagError(f'{f}: cannot be read: {exc.strerror or exc}') from None
        with stream:
            try:
                yield from StreamReader(stream, skip_magic=False).records
            except (McapError, EOFError, ValueError, KeyError, struct.error):
                return

    for f in files:  # a first pass checks every file before the new bag is made
        header = None
        for r in records(f):
            if header is None:
                if not isinstance(r, Header):
                    break
                header = r
                if header.profile != 'ros2':
                    raise BagError(f'{f}: not a ROS 2 bag (MCAP profile {header.profile!r}, '
                                   "not 'ros2')")
            elif isinstance(r, Channel) and r.message_encoding != 'cdr':
                raise BagError(f'{f}: topic {r.topic}: message encoding '
                               f'{r.message_encoding!r}, not a ROS 2 bag\'s cdr')
            elif isinstance(r, Schema) and r.encoding != 'ros2msg':
                raise BagError(f'{f}: schema {r.name}: encoding {r.encoding!r}, not ros2msg')
        if header is None:
            raise BagError(f'{f}: not an MCAP file (no header record)')
    schemas, channels, counts = {}, {}, {}
    out = BagWriter(dst)
    try:
        for f in files:  # the second streams the messages across
            for rec in records(f):
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    channels[rec.id] = rec
                elif isinstance(rec, Metadata) and rec.name == 'heli_run':
                    out.custom_data.update(rec.metadata)
                elif isinstance(rec, Message) and rec.channel_id in channels:
                    ch = channels[rec.channel_id]
                    if ch.schema_id not in schemas:
                        continue  # its schema was cut away
                    if ch.topic not in out.topics:
                        out.add_topic_raw(ch.topic, schemas[ch.schema_id], ch.metadata)
                    out.write(ch.topic, rec.log_time, rec.data)
                    counts[ch.topic] = counts.get(ch.topic, 0) + 1
    finally:
        out.custom_data['recovered_from'] = str(src)
        out.close()
    if not counts:
        raise BagError(f'{src}: no complete message found')
    return counts
