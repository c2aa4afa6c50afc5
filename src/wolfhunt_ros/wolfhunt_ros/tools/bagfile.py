"""rosbag2 bags of a hunt: writing raw messages, reading them back, the trace they hold.

No rclpy here: bags are written and read with ``rosbags`` (MCAP storage, metadata version
9, what ``ros2 bag`` of Jazzy writes), so a bag opens in ``ros2 bag info``/``play``,
Foxglove and any rosbag2 reader. The ``wolfhunt_msgs`` types are registered from their
``.msg`` files; every other type must be one of ROS 2 Jazzy's standard messages or have its
``.msg`` file in a package on ``AMENT_PREFIX_PATH``.

A bag is complete once :meth:`BagWriter.close` has written its ``metadata.yaml`` and the
MCAP footer. A recorder killed before that (SIGKILL, power loss) leaves a bag without
metadata; :func:`open_bag` refuses it with :class:`BagIncompleteError` instead of reading
it as if it were whole. Only the bag tools read such a bag, and say so
(:func:`summarise_bag`, :func:`raw_messages`): its MCAP file record by record, with the
``mcap`` library, up to where it was cut, without the index that was never written.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import yaml
from mcap.exceptions import EndOfFile, McapError
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.interfaces import Connection, ConnectionExtRosbag2, Qos
from rosbags.rosbag2 import ReaderError, StoragePlugin, Writer
from rosbags.rosbag2.metadata import parse_qos
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

MSGS_PACKAGE = "wolfhunt_msgs"
METADATA = "metadata.yaml"
BAG_VERSION: Literal[9] = 9


class BagError(Exception):
    """A bag cannot be written or read as asked."""


class NotABagError(BagError):
    """A path that is no bag (nor a run folder holding one): bad input."""


class NoHuntError(NotABagError):
    """A bag that holds no hunt of a wolfhunt world (no scenario): bad input."""


class BagIncompleteError(BagError):
    """A bag whose recorder never closed it: its last messages and its index are missing."""


def _msg_file(msgtype: str) -> Path | None:
    """The ``.msg`` file of ``pkg/msg/Name`` in a package on ``AMENT_PREFIX_PATH``."""
    package, _, name = msgtype.split("/")
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        candidate = Path(prefix) / "share" / package / "msg" / f"{name}.msg"
        if prefix and candidate.is_file():
            return candidate
    return None


def make_typestore() -> Typestore:
    """ROS 2 Jazzy's standard types plus the ``wolfhunt_msgs`` types found on the system."""
    store = get_typestore(Stores.ROS2_JAZZY)
    sample = _msg_file(f"{MSGS_PACKAGE}/msg/RoleArray")
    if sample is not None:
        types: dict[str, Any] = {}
        for path in sorted(sample.parent.glob("*.msg")):
            types.update(get_types_from_msg(path.read_text(encoding="utf-8"),
                                            f"{MSGS_PACKAGE}/msg/{path.stem}"))
        store.register(types)
    return store


def ensure_type(store: Typestore, msgtype: str) -> bool:
    """Make ``msgtype`` known to ``store`` from its ``.msg`` file; tell whether it is known.

    A type whose fields use types the store lacks is not registered.
    """
    if msgtype in store.fielddefs:
        return True
    path = _msg_file(msgtype)
    if path is None:
        return False
    types = get_types_from_msg(path.read_text(encoding="utf-8"), msgtype)
    try:
        store.register(types)
        store.generate_msgdef(msgtype)
    except Exception:  # noqa: BLE001 - rosbags raises several types for unknown fields
        store.fielddefs.pop(msgtype, None)
        return False
    return True


class BagWriter:
    """A rosbag2 bag (MCAP storage) being written from serialised (CDR) messages."""

    def __init__(self, path: str | Path, store: Typestore | None = None) -> None:
        self.path = Path(path).absolute()
        if self.path.exists():
            raise BagError(f"{self.path} exists already; a bag is always written to a new "
                           "folder")
        self.store = store if store is not None else make_typestore()
        self._writer = Writer(self.path, version=BAG_VERSION,
                              storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._connections: dict[str, Connection] = {}
        self.counts: dict[str, int] = {}
        self.closed = False

    @property
    def topics(self) -> dict[str, str]:
        """Recorded topics and their types."""
        return {topic: c.msgtype for topic, c in self._connections.items()}

    def add_topic(self, topic: str, msgtype: str, qos: Sequence[Qos] = ()) -> bool:
        """Add a topic of ``msgtype`` offered with ``qos``; false if its type is unknown."""
        if topic in self._connections:
            return True
        if not ensure_type(self.store, msgtype):
            return False
        self._connections[topic] = self._writer.add_connection(
            topic, msgtype, typestore=self.store, offered_qos_profiles=list(qos))
        self.counts[topic] = 0
        return True

    def write(self, topic: str, timestamp_ns: int, data: bytes) -> None:
        """Write one serialised message received at ``timestamp_ns``."""
        self._writer.write(self._connections[topic], timestamp_ns, data)
        self.counts[topic] += 1

    def close(self) -> None:
        """Write the MCAP index and footer and ``metadata.yaml``: the bag is complete."""
        if not self.closed:
            self._writer.close()
            self.closed = True


@dataclass(frozen=True)
class BagMessage:
    """One deserialised message of a bag."""

    topic: str
    msgtype: str
    timestamp_ns: int
    msg: Any


def bag_path(path: str | Path) -> Path:
    """The bag at ``path``: the folder itself, or the ``bag/`` of a run folder of run_demo.sh."""
    path = Path(path)
    if not (path / METADATA).is_file() and (path / "bag").is_dir():
        return path / "bag"
    return path


def open_bag(path: str | Path) -> AnyReader:
    """An open reader of the bag at ``path``, or of the ``bag/`` of a run folder there.

    :raises BagIncompleteError: the bag was never closed (its recorder was killed).
    :raises NotABagError: ``path`` is not a rosbag2 bag, nor a run folder with one.
    :raises BagError: the bag cannot be read.
    """
    path = Path(path)
    if not path.is_dir():
        raise NotABagError(f"{path} is not a bag folder"
                           + ("" if path.exists() else ": it does not exist"))
    path = bag_path(path)
    if not (path / METADATA).is_file():
        data = sorted(p.name for p in path.iterdir())
        if any(name.endswith((".mcap", ".db3")) for name in data):
            raise BagIncompleteError(
                f"{path} is incomplete: it has no {METADATA}, so its recorder never closed "
                "it (killed?); its index is missing and so are the messages the recorder "
                "still held in memory (up to 1 MiB; all of them in a short run)")
        raise NotABagError(f"{path} is not a rosbag2 bag (no {METADATA}, no storage file)"
                           ", nor a run folder with a bag/")
    reader = AnyReader([path], default_typestore=make_typestore())
    try:
        reader.open()
    except Exception as exc:  # noqa: BLE001 - rosbags' reader errors have no common base
        raise BagError(f"{path} cannot be read: {exc}") from None
    return reader


@contextmanager
def opened_bag(path: str | Path) -> Iterator[AnyReader]:
    """:func:`open_bag`, closed when the block ends.

    Opening a bag parses its metadata, which takes long: read several things of one bag in
    one block.
    """
    reader = open_bag(path)
    try:
        yield reader
    finally:
        reader.close()


def bag_messages(reader: AnyReader, topics: Iterable[str] | None = None
                 ) -> Iterator[BagMessage]:
    """Every message of an open bag (of ``topics``, default all), in time order."""
    for connection, timestamp, raw in _messages(reader, topics):
        yield BagMessage(connection.topic, connection.msgtype, timestamp,
                         reader.deserialize(raw, connection.msgtype))


def _messages(reader: AnyReader, topics: Iterable[str] | None) -> Iterator[Any]:
    """The open bag's raw ``(connection, timestamp, data)`` of ``topics`` (default all).

    No message when the bag has none of ``topics``: ``AnyReader.messages`` takes an empty
    list of connections for all of them.
    """
    wanted = set(topics) if topics is not None else None
    connections = [c for c in reader.connections if wanted is None or c.topic in wanted]
    if connections:
        yield from reader.messages(connections=connections)


def read_bag(path: str | Path, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
    """Every message of the bag (of ``topics``, default all), in time order."""
    with opened_bag(path) as reader:
        yield from bag_messages(reader, topics)


def bag_counts(path: str | Path) -> dict[str, int]:
    """Messages per topic, as the bag's metadata states them."""
    with opened_bag(path) as reader:
        return counts_in(reader)


def counts_in(reader: AnyReader) -> dict[str, int]:
    """Messages per topic of an open bag, as its metadata states them."""
    return {topic: t.count for topic, t in _topic_summaries(reader).items()}


@dataclass(frozen=True)
class TopicSummary:
    """One topic of a bag: its type, message count and the QoS its publishers offered."""

    msgtype: str
    count: int
    serialization: str
    qos: tuple[Qos, ...]


@dataclass(frozen=True)
class BagSummary:
    """What a bag holds, as ``ros2 bag info`` tells it, and whether it is complete."""

    path: Path
    complete: bool
    storage: str
    files: tuple[str, ...]
    size: int
    """Bytes of the storage files."""
    start_ns: int
    """Time of the first message (0 without messages)."""
    end_ns: int
    """Time of the last message (0 without messages)."""
    topics: dict[str, TopicSummary]

    @property
    def message_count(self) -> int:
        """Messages on every topic."""
        return sum(t.count for t in self.topics.values())

    @property
    def duration_ns(self) -> int:
        """From the first message to the last."""
        return self.end_ns - self.start_ns


@dataclass(frozen=True)
class RawMessage:
    """One serialised (CDR) message of a bag."""

    topic: str
    timestamp_ns: int
    data: bytes


def summarise_bag(path: str | Path) -> BagSummary:
    """What the bag at ``path`` holds; an incomplete one is read from its MCAP file.

    :raises BagIncompleteError: an incomplete bag whose storage cannot be read without its
        metadata (sqlite3).
    :raises BagError: ``path`` is not a bag, or not one that can be read.
    """
    path = bag_path(path)
    try:
        reader = open_bag(path)
    except BagIncompleteError:
        return _UnindexedBag(path).summary()
    try:
        info = yaml.safe_load((path / METADATA).read_text(encoding="utf-8"))
        meta = info["rosbag2_bagfile_information"]
        topics = _topic_summaries(reader)
        files = tuple(str(f) for f in meta["relative_file_paths"])
        start = int(meta["starting_time"]["nanoseconds_since_epoch"]) if topics else 0
        end = start + int(meta["duration"]["nanoseconds"]) if topics else 0
        return BagSummary(path, True, str(meta["storage_identifier"]), files,
                          sum((path / f).stat().st_size for f in files), start, end, topics)
    except (KeyError, TypeError, ValueError) as exc:
        raise BagError(f"{path}/{METADATA} is not rosbag2 metadata ({exc})") from None
    finally:
        reader.close()


def _topic_summaries(reader: AnyReader) -> dict[str, TopicSummary]:
    topics = {}
    for topic, info in reader.topics.items():
        exts = [c.ext for c in info.connections if isinstance(c.ext, ConnectionExtRosbag2)]
        topics[topic] = TopicSummary(str(info.msgtype), info.msgcount,
                                     exts[0].serialization_format if exts else "cdr",
                                     tuple(q for e in exts for q in e.offered_qos_profiles))
    return topics


def raw_messages(path: str | Path, topics: Iterable[str] | None = None) -> Iterator[RawMessage]:
    """The serialised messages of the bag (of ``topics``, default all).

    In time order; those of an incomplete bag in the order its recorder wrote them.
    """
    path = Path(path)
    wanted = set(topics) if topics is not None else None
    try:
        reader = open_bag(path)
    except BagIncompleteError:
        yield from (m for m in _UnindexedBag(path).messages()
                    if wanted is None or m.topic in wanted)
        return
    try:
        for connection, timestamp, data in _messages(reader, wanted):
            yield RawMessage(connection.topic, timestamp, bytes(data))
    except (ReaderError, AnyReaderError) as exc:
        raise BagError(f"{path} cannot be read: {exc}") from None
    finally:
        reader.close()


def messages_by_topic(path: str | Path) -> dict[str, list[bytes]]:
    """Each topic's messages, in order, each re-serialised to its canonical CDR bytes.

    Two bags hold the same messages when these are equal. The raw bytes may differ: the
    middleware pads a message it carries to a multiple of 4 bytes, re-serialising drops it.
    """
    store = make_typestore()
    types = {topic: t.msgtype for topic, t in summarise_bag(path).topics.items()}
    found: dict[str, list[bytes]] = {}
    for m in raw_messages(path):
        msgtype = types[m.topic]
        if not ensure_type(store, msgtype):
            raise BagError(f"{path}: no message definition of {msgtype} was found")
        found.setdefault(m.topic, []).append(
            bytes(store.serialize_cdr(store.deserialize_cdr(m.data, msgtype), msgtype)))
    return found


class _UnindexedBag:
    """An incomplete bag's MCAP file, read record by record up to where it was cut."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.files = sorted(path.glob("*.mcap"))
        if not self.files:
            raise BagIncompleteError(
                f"{path} is incomplete (no {METADATA}: its recorder never closed it), and its "
                "storage is not MCAP: it cannot be read without its metadata")
        self.channels: dict[int, tuple[str, TopicSummary]] = {}

    def messages(self) -> Iterator[RawMessage]:
        """Every message in file order; :attr:`channels` fills as they appear."""
        schemas: dict[int, str] = {}
        for file in self.files:
            with file.open("rb") as stream:
                try:
                    for record in StreamReader(stream).records:
                        if isinstance(record, Schema):
                            schemas[record.id] = record.name
                        elif isinstance(record, Channel) and record.id not in self.channels:
                            self.channels[record.id] = (record.topic, TopicSummary(
                                schemas.get(record.schema_id, ""), 0, record.message_encoding,
                                tuple(parse_qos(record.metadata.get("offered_qos_profiles",
                                                                    "")))))
                        elif isinstance(record, Message) and record.channel_id in self.channels:
                            yield RawMessage(self.channels[record.channel_id][0],
                                             record.log_time, record.data)
                except EndOfFile:
                    continue  # where the recorder was cut
                except (McapError, ReaderError) as exc:
                    raise BagError(f"{file} is not a readable MCAP file ({exc})") from None

    def summary(self) -> BagSummary:
        """What the file holds up to where it was cut."""
        counts: dict[str, int] = {}
        start = end = 0
        for m in self.messages():
            counts[m.topic] = counts.get(m.topic, 0) + 1
            start = m.timestamp_ns if not start else min(start, m.timestamp_ns)
            end = max(end, m.timestamp_ns)
        topics = {topic: TopicSummary(t.msgtype, counts.get(topic, 0), t.serialization, t.qos)
                  for topic, t in self.channels.values()}
        return BagSummary(self.path, False, "mcap", tuple(f.name for f in self.files),
                          sum(f.stat().st_size for f in self.files), start, end, topics)


