"""Message definitions in the exact text rosbag2 stores as MCAP schemas.

rosbag2 (``rosbag2_cpp::LocalMessageDefinitionSource``) stores a type's own ``.msg`` file
followed by every type it uses, depth first and each only once, each introduced by a line of
80 '=' and ``MSG: pkg/Type``. Foxglove, ``mcap_ros2`` and ``rosbags`` parse that text to decode
CDR, so writing the same text is what makes our files open everywhere. The files are found the
way rosbag2 finds them (``share/<pkg>/msg/<Type>.msg`` under the ament prefixes), plus this
interpreter's prefix and the source tree, so plain-Python use works without sourcing ROS.
"""

from __future__ import annotations

import json
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path

DELIMITER = '=' * 80
SCHEMA_ENCODING = 'ros2msg'
_PRIMITIVES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32',
    'uint32', 'int64', 'uint64', 'string', 'wstring'})
# Same pattern as rosbag2: the first word of a line is a field type ("pkg/Type[] name").
_FIELD_TYPE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
_SOURCE_ROOT = Path(__file__).resolve().parents[2]


class DefinitionNotFound(LookupError):
    """No ``.msg`` file for a type in any searched directory."""


@dataclass(frozen=True)
class MessageDefinition:
    """One schema: full type name, encoding, concatenated text and RIHS01 type hash ('' if
    unknown)."""

    type_name: str
    text: str
    type_hash: str = ''
    encoding: str = SCHEMA_ENCODING


def split_type_name(type_name: str) -> tuple[str, str, str]:
    """'pkg/msg/Type' or 'pkg/Type' -> (pkg, 'msg', Type)."""
    parts = type_name.split('/')
    if len(parts) == 2:
        return parts[0], 'msg', parts[1]
    if len(parts) == 3 and all(parts):
        return parts[0], parts[1], parts[2]
    raise ValueError(f"message type must look like 'pkg/msg/Type', got {type_name!r}")


def full_type_name(type_name: str) -> str:
    """Normalise to 'pkg/msg/Type' (the name rosbag2 gives schemas and topics)."""
    return '/'.join(split_type_name(type_name))


def default_search_roots() -> list[Path]:
    """Directories holding ``<pkg>/msg/<Type>.msg``: ament prefixes first, as rosbag2 does."""
    roots = [Path(p) / 'share' for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)
             if p]
    roots += [Path(sys.prefix) / 'share', _SOURCE_ROOT]
    return list(dict.fromkeys(roots))


class DefinitionSource:
    """Builds and caches rosbag2-style definitions from ``.msg`` files."""

    def __init__(self, search_roots: list[Path] | None = None) -> None:
        self._roots = [Path(r) for r in (search_roots or default_search_roots())]
        self._texts: dict[str, tuple[str, Path]] = {}
        self._cache: dict[str, MessageDefinition] = {}

    def get(self, type_name: str) -> MessageDefinition:
        """The definition of ``type_name``; raises DefinitionNotFound naming where it looked."""
        name = full_type_name(type_name)
        if name not in self._cache:
            seen: set[str] = set()
            text = self._append_recursive(name, seen, depth=50)
            self._cache[name] = MessageDefinition(name, text, self._type_hash(name))
        return self._cache[name]

    def _load(self, type_name: str) -> tuple[str, Path]:
        if type_name not in self._texts:
            pkg, ns, typ = split_type_name(type_name)
            for root in self._roots:
                path = root / pkg / ns / f'{typ}.msg'
                if path.is_file():
                    self._texts[type_name] = (path.read_text(encoding='utf-8'), path)
                    break
            else:
                looked = ', '.join(str(r) for r in self._roots)
                raise DefinitionNotFound(
                    f'no {pkg}/{ns}/{typ}.msg under any of: {looked} '
                    '(source the ROS workspace that provides it, or set AMENT_PREFIX_PATH)')
        return self._texts[type_name]

    def _append_recursive(self, type_name: str, seen: set[str], depth: int) -> str:
        if depth <= 0:
            raise RecursionError(f'message definitions nest too deeply at {type_name}')
        text, _ = self._load(type_name)
        result = text
        for dep in sorted(_dependencies(text, split_type_name(type_name)[0])):
            if dep in seen:
                continue
            seen.add(dep)
            result += f'\n{DELIMITER}\nMSG: {dep}\n'
            result += self._append_recursive(dep, seen, depth - 1)
        return result

    def _type_hash(self, type_name: str) -> str:
        """RIHS01 hash from the ``<Type>.json`` rosidl installs next to the ``.msg``."""
        _, path = self._load(type_name)
        json_path = path.with_suffix('.json')
        if not json_path.is_file():
            return ''
        try:
            hashes = json.loads(json_path.read_text(encoding='utf-8'))['type_hashes']
        except (ValueError, KeyError):
            return ''
        return next((h['hash_string'] for h in hashes if h.get('type_name') == type_name), '')


def _dependencies(text: str, package: str) -> set[str]:
    deps = set()
    for match in _FIELD_TYPE.finditer(text):
        name = match.group(1)
        if name in _PRIMITIVES:
            continue
        deps.add(name if '/' in name else f'{package}/{name}')
    return deps
