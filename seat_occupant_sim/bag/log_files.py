"""Which storage files make up the log a user names, in which order, and in which storage.

A log is what ``ros2 bag record`` leaves and ``ros2 bag play`` takes: a bag directory with
``metadata.yaml`` and one or several split storage files (MCAP or sqlite3), or a single storage
file. A directory without ``metadata.yaml`` (a recorder that died before writing it, files copied
together) is read in name order, numbers compared as numbers (``bag_2`` before ``bag_10``), and
the caller is told so. Everything here is cheap: no storage file is opened beyond its magic bytes.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path, PurePath

import yaml

MCAP, SQLITE3 = 'mcap', 'sqlite3'
SUFFIXES = {'.mcap': MCAP, '.db3': SQLITE3}
_MAGIC = {MCAP: b'\x89MCAP0\r\n', SQLITE3: b'SQLite format 3\x00'}
METADATA = 'metadata.yaml'


class LogPathError(ValueError):
    """The path names no readable log; the message says why."""


@dataclass(frozen=True)
class LogFiles:
    """The storage files of one log, in reading order."""

    path: Path                         # as the user gave it
    storage: str                       # MCAP or SQLITE3
    files: tuple[Path, ...]
    notes: tuple[str, ...] = ()        # how the files were found, when it is worth saying
    metadata: dict | None = None       # rosbag2_bagfile_information, when it was read

    @property
    def duration_s(self) -> float | None:
        """The recorded duration metadata.yaml states, if any."""
        try:
            return int(self.metadata['duration']['nanoseconds']) * 1e-9
        except (TypeError, KeyError, ValueError):
            return None


def resolve_log(path: str | Path) -> LogFiles:
    """The storage files of the log at ``path`` (file, bag directory or its metadata.yaml);
    raises LogPathError naming what is missing."""
    path = Path(path)
    if path.name == METADATA and path.is_file():
        return _directory(path.parent, path)
    if path.is_dir():
        return _directory(path, path)
    if not path.exists():
        raise LogPathError(f'{path}: no such file or directory')
    if not path.is_file():
        raise LogPathError(f'{path}: not a regular file')
    return LogFiles(path, _storage_of(path), (path,))


def _storage_of(path: Path) -> str:
    """Storage kind by suffix, else by magic bytes; LogPathError if neither says."""
    if path.suffix in SUFFIXES:
        return SUFFIXES[path.suffix]
    try:
        with open(path, 'rb') as stream:
            head = stream.read(16)
    except OSError as err:
        raise LogPathError(f'{path}: cannot read ({err.strerror})') from None
    for kind, magic in _MAGIC.items():
        if head.startswith(magic):
            return kind
    raise LogPathError(f'{path}: neither an MCAP nor a sqlite3 (.db3) log')


def _directory(directory: Path, given: Path) -> LogFiles:
    present = _natural_sorted(p for p in directory.iterdir() if p.suffix in SUFFIXES
                              and p.is_file() and not p.name.startswith('.'))
    metadata_path = directory / METADATA
    notes: list[str] = []
    if metadata_path.is_file():
        info, why = _read_metadata(metadata_path)
        if info is not None:
            return _from_metadata(directory, given, info, present)
        notes.append(f'{metadata_path} {why}')
    if not present:
        raise LogPathError(f'{directory}: directory has no bag (no {METADATA}, no .mcap or '
                           '.db3 file)' if not notes else f'{notes[0]}, and the directory has '
                           'no .mcap or .db3 file')
    kinds = {SUFFIXES[p.suffix] for p in present}
    if len(kinds) > 1:
        raise LogPathError(f'{directory} holds both .mcap and .db3 files and no usable '
                           f'{METADATA}: name one file')
    names = ', '.join(p.name for p in present)
    notes.append(f'{directory} has no {METADATA}: read its {len(present)} storage file'
                 f'{"s" if len(present) > 1 else ""} in name order ({names})'
                 if not notes else f'read the {len(present)} storage files in name order '
                 f'({names})')
    return LogFiles(given, kinds.pop(), tuple(present), tuple(notes))


def _read_metadata(path: Path) -> tuple[dict | None, str]:
    """rosbag2_bagfile_information of metadata.yaml, or None and what is wrong with it."""
    try:
        document = yaml.safe_load(path.read_text(errors='replace'))
    except (OSError, yaml.YAMLError) as err:
        return None, f'is unreadable ({str(err).splitlines()[0]})'
    info = document.get('rosbag2_bagfile_information') if isinstance(document, dict) else None
    if not isinstance(info, dict):
        return None, 'has no rosbag2_bagfile_information'
    files = info.get('relative_file_paths')
    if not isinstance(files, list) or not files or not all(isinstance(f, str) for f in files):
        return None, 'lists no relative_file_paths'
    return info, ''


def _from_metadata(directory: Path, given: Path, info: dict, present: list[Path]) -> LogFiles:
    files = tuple(directory / PurePath(name).name for name in info['relative_file_paths'])
    storage = info.get('storage_identifier') or SUFFIXES.get(files[0].suffix)
    if storage not in (MCAP, SQLITE3):
        raise LogPathError(f'{directory / METADATA}: storage {storage!r} is not supported '
                           f'(only {MCAP} and {SQLITE3})')
    mode = str(info.get('compression_mode') or '').lower()
    if mode not in ('', 'none'):
        raise LogPathError(f'{directory}: {mode}-compressed bags are not supported; '
                           'decompress it first (ros2 bag convert)')
    missing = [f.name for f in files if not f.is_file()]
    if missing:
        raise LogPathError(f'{directory / METADATA} lists {", ".join(missing)} but '
                           f'{"it is" if len(missing) == 1 else "they are"} missing')
    notes = []
    unlisted = [p.name for p in present if p not in files]
    if unlisted:
        notes.append(f'{directory}: {", ".join(unlisted)} not listed in {METADATA}: not read')
    return LogFiles(given, storage, files, tuple(notes), info)


def _natural_sorted(paths) -> list[Path]:
    """Name order with digit runs compared as numbers."""
    def key(path: Path):
        return [(0, int(part), '') if part.isdigit() else (1, 0, part)
                for part in re.split(r'(\d+)', path.name)]
    return sorted(paths, key=key)
