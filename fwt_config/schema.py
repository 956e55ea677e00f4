"""Validated loading of fwt's YAML parameter files.

Every parameter file is checked against a *spec*: a nested dict whose leaves are
:class:`Field` objects.  A missing or unknown key, a wrong type or a value out of
its physical range raises :class:`ConfigError`, whose message names the file,
the dotted key path and the accepted range, e.g.::

    config/platforms/spar1.yaml: key 'hull.draft': 9000.0 is out of range;
    expected a number in [1, 3000] m

The command line catches :class:`ConfigError` and prints it without a traceback.
This module knows nothing of physics; the modules that own the parameters own
their specs.
"""
from __future__ import annotations

import functools
import math
import os
import stat
from dataclasses import dataclass
from typing import Any, Mapping


class ConfigError(ValueError):
    """A user error in a parameter file, scenario or command-line value."""


@dataclass(frozen=True)
class Field:
    """One leaf of a spec.

    kind: 'float', 'int', 'bool', 'str', 'path', 'list_float', 'choice', 'any'.
    lo/hi: inclusive numeric range (None = open).  unit: shown in messages.
    choices: accepted strings for kind 'choice'.  default: value when the key is
    absent; a Field without a default is required.
    """

    kind: str = 'float'
    lo: float | None = None
    hi: float | None = None
    unit: str = ''
    doc: str = ''
    default: Any = ...
    choices: tuple = ()
    lo_open: bool = False
    length: int | None = None

    @property
    def required(self) -> bool:
        return self.default is ...

    def describe(self) -> str:
        unit = f' {self.unit}' if self.unit else ''
        if self.kind == 'choice':
            return 'one of ' + ', '.join(repr(c) for c in self.choices)
        if self.kind in ('float', 'int', 'list_float'):
            what = {'float': 'a number', 'int': 'an integer',
                    'list_float': 'a list of numbers'}[self.kind]
            if self.kind == 'list_float' and self.length:
                what = f'a list of {self.length} numbers'
            lo = '-inf' if self.lo is None else f'{self.lo:g}'
            hi = 'inf' if self.hi is None else f'{self.hi:g}'
            lb = '(' if (self.lo_open or self.lo is None) else '['
            return f'{what} in {lb}{lo}, {hi}]{unit}'
        return {'bool': 'true or false', 'str': 'a string', 'path': 'a file path',
                'any': 'any value'}.get(self.kind, self.kind)


def show(value) -> str:
    """A value as the user wrote it, for messages: numbers as numbers (not np.float64(...))."""
    try:
        import numpy as np
        if isinstance(value, np.generic):
            value = value.item()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(value, float):
        return f'{value:g}'
    return repr(value)


def _fail(source: str, key: str, msg: str, spec: Field | None = None) -> None:
    tail = f'; expected {spec.describe()}' if spec is not None else ''
    raise ConfigError(f"{source}: key '{key}': {msg}{tail}")


def _check_number(source, key, value, spec: Field) -> float:
    if isinstance(value, str):
        # PyYAML (YAML 1.1) reads 4.3784e7 as a string: it wants 4.3784e+7.
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(source, key, f'{show(value)} is not a number', spec)
    value = float(value)
    if not math.isfinite(value):
        _fail(source, key, f'{show(value)} is not finite', spec)
    if spec.lo is not None and (value < spec.lo or (spec.lo_open and value == spec.lo)):
        _fail(source, key, f'{value:g} is out of range', spec)
    if spec.hi is not None and value > spec.hi:
        _fail(source, key, f'{value:g} is out of range', spec)
    return value


def check_value(source: str, key: str, value: Any, spec: Field, base_dir: str = '.') -> Any:
    """Check one value against its Field and return it normalised."""
    k = spec.kind
    if k == 'any':
        return value
    if k == 'float':
        return _check_number(source, key, value, spec)
    if k == 'int':
        if isinstance(value, bool) or not isinstance(value, int):
            _fail(source, key, f'{show(value)} is not an integer', spec)
        _check_number(source, key, value, spec)
        return int(value)
    if k == 'bool':
        if not isinstance(value, bool):
            _fail(source, key, f'{show(value)} is not true/false', spec)
        return value
    if k == 'str':
        if not isinstance(value, str) or not value:
            _fail(source, key, f'{show(value)} is not a non-empty string', spec)
        return value
    if k == 'choice':
        if value not in spec.choices:
            _fail(source, key, f'{show(value)} is not accepted', spec)
        return value
    if k == 'path':
        if not isinstance(value, str) or not value:
            _fail(source, key, f'{show(value)} is not a path', spec)
        path = value if os.path.isabs(value) else os.path.normpath(os.path.join(base_dir, value))
        return path
    if k == 'list_float':
        if not isinstance(value, (list, tuple)) or not value:
            _fail(source, key, f'{show(value)} is not a list', spec)
        if spec.length is not None and len(value) != spec.length:
            _fail(source, key, f'has {len(value)} entries', spec)
        return [_check_number(source, f'{key}[{i}]', v, spec) for i, v in enumerate(value)]
    raise AssertionError(f'unknown field kind {k}')


def validate(data: Any, spec: Mapping, source: str, prefix: str = '',
             base_dir: str = '.') -> dict:
    """Validate ``data`` against ``spec`` and return a new dict with defaults filled.

    ``spec`` values are Field (leaf), dict (nested section) or a callable
    ``f(value, source, key, base_dir)`` for sections with their own logic.
    """
    where = prefix.rstrip('.') or '<top level>'
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise ConfigError(f"{source}: key '{where}': expected a mapping, got {type(data).__name__}")
    unknown = sorted(set(data) - set(spec))
    if unknown:
        accepted = ', '.join(sorted(spec))
        raise ConfigError(f"{source}: key '{prefix}{unknown[0]}': unknown key; accepted keys here: {accepted}")
    out = {}
    for name, sub in spec.items():
        key = f'{prefix}{name}'
        if isinstance(sub, Field):
            if name not in data or data[name] is None and sub.default is not None:
                if sub.required:
                    raise ConfigError(f"{source}: key '{key}': missing; expected {sub.describe()}")
                out[name] = sub.default
            else:
                out[name] = check_value(source, key, data[name], sub, base_dir)
        elif isinstance(sub, Mapping):
            out[name] = validate(data.get(name), sub, source, key + '.', base_dir)
        elif callable(sub):
            out[name] = sub(data.get(name), source, key, base_dir)
        else:  # pragma: no cover - programming error
            raise TypeError(f'bad spec entry {key}')
    return out


def _yaml():
    """PyYAML and fwt's two loaders (see :func:`_loaders`), imported on first use: a run whose shipped files all
    come from the parse cache (:func:`_cached_parse`) never imports PyYAML (15-25 ms of the start-up)."""
    global _LOADERS
    if _LOADERS is None:
        import yaml
        _LOADERS = (yaml, *_loaders(yaml))
    return _LOADERS


_LOADERS = None


def _loaders(yaml):
    """(the unique-key loader, the same on libyaml's parser)."""

    class _UniqueKeyLoader(yaml.SafeLoader):
        """yaml.SafeLoader that refuses a key given twice in one mapping (PyYAML silently keeps the last)."""

    def _construct_unique_mapping(loader, node, deep=False):
        loader.flatten_mapping(node)
        seen = {}
        for key_node, _ in node.value:
            key = loader.construct_object(key_node, deep=deep)
            try:
                first = seen.get(key)
            except TypeError:
                raise yaml.constructor.ConstructorError(None, None, f'unhashable key {key!r}',
                                                        key_node.start_mark) from None
            if first is not None:
                raise yaml.constructor.ConstructorError(
                    None, None, f'key {key!r} appears twice in one mapping (first on line {first})',
                    key_node.start_mark)
            seen[key] = key_node.start_mark.line + 1
        return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)

    _UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_unique_mapping)

    class _FastUniqueKeyLoader(getattr(yaml, 'CSafeLoader', yaml.SafeLoader)):
        """The same loader on libyaml's parser when PyYAML has it (ten times faster: 1 ms instead of 10 ms for the
        files of a run). Errors are reported by parsing again with _UniqueKeyLoader: the same messages."""

    _FastUniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_unique_mapping)
    return _UniqueKeyLoader, _FastUniqueKeyLoader


def __getattr__(name):              # the loaders as module attributes, as before their import was put off
    if name in ('yaml', '_UniqueKeyLoader', '_FastUniqueKeyLoader'):
        yaml, unique, fast = _yaml()
        return {'yaml': yaml, '_UniqueKeyLoader': unique, '_FastUniqueKeyLoader': fast}[name]
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')


def _shipped(source: str) -> bool:
    """Whether ``source`` is a file of fwt's config/ directory (the only files whose parse is cached)."""
    try:
        path = os.path.realpath(source)
    except (OSError, ValueError):
        return False
    return any(path.startswith(os.path.realpath(d) + os.sep) for d in _config_dirs())


@functools.lru_cache(maxsize=1)
def _yaml_stamp() -> tuple:
    """Name, size and modification time of PyYAML's files (its Python parser and libyaml's extension): the
    parser a cached parse came from, found without importing it (read once per process, not per file)."""
    import importlib.machinery
    spec = importlib.machinery.PathFinder.find_spec('yaml')   # not importlib.util's: it would execute a lazy yaml
    d = os.path.dirname(spec.origin) if spec is not None and spec.origin else None
    if d is None:
        return ()
    out = []
    for n in sorted(os.listdir(d)):
        if n.endswith(('.py', '.so', '.pyd')):
            st = os.stat(os.path.join(d, n))
            out.append((n, st.st_size, st.st_mtime_ns))
    return tuple(out)


def _cached_parse(text: str, source: str, data=None):
    """The parse of a shipped file's ``text`` kept in fwt_config/diskcache.py's directory (marshal: every
    float, int, string, bool and None as it was parsed, dict order kept), keyed by the sha256 of the text, of
    fwt_config's sources and of PyYAML's files: the data (None on a miss), or with ``data`` store it (a type
    marshal cannot hold, a YAML timestamp say, is not cached). Errors only cost the cache."""
    import marshal
    if not _shipped(source):
        return None
    from . import diskcache
    d = diskcache.cache_dir()
    if d is None:
        return None
    path = os.path.join(d, diskcache.key('yaml', ('fwt_config',), text, _yaml_stamp()) + '.marshal')
    try:
        if data is None:
            with open(path, 'rb') as fh:
                return marshal.loads(fh.read())
        diskcache.write_atomic(path, marshal.dumps(data))
    except (OSError, ValueError, EOFError, TypeError):
        return None
    return None


#: deepest nesting of mappings and lists a config file may have (fwt's files need 4-5)
MAX_DEPTH = 32


def _depth(data, limit: int = MAX_DEPTH) -> int:
    """Nesting depth of mappings and lists (counted until it passes ``limit``), iteratively (a recursive
    walk would itself overflow)."""
    deepest, stack = 0, [(data, 1)]
    while stack:
        x, d = stack.pop()
        if isinstance(x, dict):
            items = x.values()
        elif isinstance(x, list):
            items = x
        else:
            continue
        deepest = max(deepest, d)
        if deepest > limit:
            return deepest
        stack.extend((v, d + 1) for v in items)
    return deepest


def parse_yaml(text: str, source: str) -> Any:
    """YAML text to Python, as :func:`load_yaml` (duplicate keys refused, one-line errors)."""
    too_deep = (f'{source}: not a usable YAML file: nested more than {MAX_DEPTH} levels deep (no fwt file needs '
                f'more than a few)')
    hit = _cached_parse(text, source)
    if hit is not None:
        return hit
    yaml, _UniqueKeyLoader, _FastUniqueKeyLoader = _yaml()
    try:
        try:
            data = yaml.load(text, Loader=_FastUniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
        except (yaml.YAMLError, RecursionError):
            data = yaml.load(text, Loader=_UniqueKeyLoader)      # noqa: S506 - for PyYAML's own message
    except RecursionError:                              # PyYAML's own recursion, thousands of levels
        raise ConfigError(too_deep) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f' (line {mark.line + 1}, column {mark.column + 1})' if mark else ''
        problem = ' '.join(str(getattr(exc, 'problem', None) or exc).split())
        raise ConfigError(f'{source}: not valid YAML{where}: {problem}') from None
    if _depth(data) > MAX_DEPTH:                        # parsed, but too deep for the validation's recursion
        raise ConfigError(too_deep)
    if data is not None:
        _cached_parse(text, source, data)
    return data


def read_input(path: str, what: str, max_bytes: int, binary: bool = False):
    """The contents of an input file (str, or bytes if ``binary``), refusing before reading what is not a
    regular file (a device such as /dev/zero would be read without end, a FIFO would block) or is larger
    than ``max_bytes``.  what: the kind of file, for the message ('a YAML file', 'a CSV file', ...).

    The file is opened non-blocking (a FIFO swapped in after the check does not hang the open), checked
    again on the open descriptor, and read at most ``max_bytes`` + 1 bytes (a file that grows meanwhile)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise ConfigError(f'{path}: file not found') from None
    except (OSError, ValueError) as exc:        # ValueError: an embedded NUL byte
        raise ConfigError(f'{path}: cannot read ({getattr(exc, "strerror", None) or exc})') from None
    _check_regular(path, st, what, max_bytes)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, 'O_CLOEXEC', 0))
    except PermissionError:
        raise ConfigError(f'{path}: permission denied') from None
    except OSError as exc:
        raise ConfigError(f'{path}: cannot read ({exc.strerror or exc})') from None
    try:
        with os.fdopen(fd, 'rb') as fh:
            _check_regular(path, os.fstat(fh.fileno()), what, max_bytes)
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise ConfigError(f'{path}: cannot read ({exc.strerror or exc})') from None
    if len(data) > max_bytes:
        raise ConfigError(f'{path}: larger than the {max_bytes / 1e6:g} MB accepted for {what}')
    if binary:
        return data
    try:
        text = data.decode('utf-8')
    except UnicodeDecodeError:
        raise ConfigError(f'{path}: not a UTF-8 text file') from None
    return text.replace('\r\n', '\n').replace('\r', '\n')     # as open()'s universal newlines


def _check_regular(path: str, st: os.stat_result, what: str, max_bytes: int) -> None:
    if stat.S_ISDIR(st.st_mode):
        raise ConfigError(f'{path}: is a directory, expected {what}')
    if not stat.S_ISREG(st.st_mode):
        raise ConfigError(f'{path}: not a regular file (a device, pipe or socket), expected {what}')
    if st.st_size > max_bytes:
        raise ConfigError(f'{path}: {st.st_size / 1e6:.1f} MB, larger than the {max_bytes / 1e6:g} MB accepted '
                          f'for {what}')


def check_regular(path: str, what: str, max_bytes: int | None = None, option: str = '') -> None:
    """ConfigError unless ``path`` is an existing regular file (not a device, FIFO, socket or directory) of
    at most ``max_bytes``; for inputs that another library opens (a bag's storage, a DISCON parameter file)."""
    head = f'{option}: ' if option else ''
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise ConfigError(f'{head}{path}: file not found') from None
    except (OSError, ValueError) as exc:
        raise ConfigError(f'{head}{path}: cannot read ({getattr(exc, "strerror", None) or exc})') from None
    try:
        _check_regular(path, st, what, max_bytes if max_bytes is not None else float('inf'))
    except ConfigError as exc:
        raise ConfigError(f'{head}{exc}') from None


#: deepest nesting of a JSON input (fwt's results and stage files need about 10)
MAX_JSON_DEPTH = 64


def parse_json(text: str, source: str, max_depth: int = MAX_JSON_DEPTH) -> Any:
    """JSON text to Python; invalid or too deeply nested JSON is a one-line ConfigError naming ``source``
    (the json module's recursion would otherwise end in a RecursionError)."""
    import json
    too_deep = (f'{source}: not a usable JSON file: nested more than {max_depth} levels deep (no fwt file '
                f'needs more than a few)')
    try:
        data = json.loads(text)
    except RecursionError:
        raise ConfigError(too_deep) from None
    except ValueError as exc:
        raise ConfigError(f'{source}: not valid JSON ({exc})') from None
    if _depth(data, max_depth) > max_depth:
        raise ConfigError(too_deep)
    return data


def load_json(path: str, what: str = 'a JSON file', max_bytes: int | None = None) -> Any:
    """Read a JSON input with the checks of :func:`read_input` and :func:`parse_json`."""
    return parse_json(read_input(path, what, MAX_JSON_BYTES if max_bytes is None else max_bytes), path)


#: largest input files read: YAML configs, wind CSV, TurbSim .bts (a 1-h 31 x 31 full field is 0.4 GB), JSON
#: results (a full sweep's results file or paper stage is a few MB)
MAX_YAML_BYTES, MAX_CSV_BYTES, MAX_BTS_BYTES, MAX_JSON_BYTES = 10_000_000, 500_000_000, 4_000_000_000, 200_000_000


def load_yaml(path: str) -> Any:
    """Read a YAML file; any I/O or syntax problem becomes a ConfigError naming the file."""
    return parse_yaml(read_input(path, 'a YAML file', MAX_YAML_BYTES), path)


def merge_overrides(base: dict, over: Mapping) -> dict:
    """``base`` with ``over`` merged in, nested mappings key by key.

    A mapping that names a different ``type`` (a wind block ``{type: constant, ...}`` over a
    turbulent one, say) replaces the block whole: the keys of one type mean nothing to another.
    """
    out = dict(base)
    for k, v in over.items():
        old = out.get(k)
        if isinstance(v, Mapping) and isinstance(old, Mapping) and v.get('type', old.get('type')) == old.get('type'):
            out[k] = merge_overrides(old, v)
        else:
            out[k] = v
    return out


def load_mapping(path: str, overrides: Mapping | None = None) -> dict:
    """A YAML file that must hold a mapping (empty file: {}), with ``overrides`` merged in."""
    raw = load_yaml(path)
    if raw is None:
        raw = {}
    if not isinstance(raw, Mapping):
        raise ConfigError(f'{path}: expected a mapping at the top level')
    return merge_overrides(dict(raw), overrides or {})


def load_validated(path: str, spec: Mapping) -> dict:
    """Load ``path`` and validate it against ``spec``; relative paths resolve beside the file."""
    return validate(load_yaml(path), spec, path, base_dir=os.path.dirname(os.path.abspath(path)))


CONFIG_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'config')


def config_path(*parts: str) -> str:
    """Path of a file in the package's ``config/`` directory.

    Looks beside the source tree first (editable install, colcon --symlink-install),
    then in the ament share directory of an installed package.
    """
    candidates = [CONFIG_DIR]
    prefix = os.environ.get('AMENT_PREFIX_PATH', '')
    for p in prefix.split(os.pathsep):
        if p:
            candidates.append(os.path.join(p, 'share', 'fwt', 'config'))
    for c in candidates:
        path = os.path.join(c, *parts)
        if os.path.exists(path):
            return path
    return os.path.join(CONFIG_DIR, *parts)


def _config_dirs() -> list:
    """The directories :func:`config_path` looks in."""
    dirs = [CONFIG_DIR]
    for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if p:
            dirs.append(os.path.join(p, 'share', 'fwt', 'config'))
    return dirs


def check_named(values, subdir: str, kind: str, source: str, key: str) -> None:
    """Every entry of a list of shipped names or YAML paths resolves to a file; a ConfigError names the file
    and the key that listed a bad one (a study's ``spars``, say)."""
    for i, v in enumerate(values or []):
        where = f'{source} {v}' if source.startswith('--') else f"{source}: key '{key}[{i}]'"
        try:
            path = resolve_named(v, subdir, kind)
        except ConfigError as exc:
            raise ConfigError(f'{where}: {exc}') from None
        if not os.path.isfile(path):
            raise ConfigError(f"{where}: {v}: "
                              f"{'is a directory' if os.path.isdir(path) else 'no such file'}; expected a "
                              f'shipped {kind} name or a YAML path')


def resolve_named(name_or_path: str, subdir: str, kind: str) -> str:
    """Accept either a path to a YAML file or a short name of a shipped one."""
    if not isinstance(name_or_path, str) or not name_or_path.strip():
        raise ConfigError(f'{name_or_path!r} is not a {kind} name; expected a shipped name or a path to a YAML file')
    if name_or_path.endswith(('.yaml', '.yml')) or os.sep in name_or_path:
        return name_or_path
    path = config_path(subdir, name_or_path + '.yaml')
    if not os.path.exists(path):
        shipped = sorted(f[:-5] for f in os.listdir(config_path(subdir)) if f.endswith('.yaml'))
        raise ConfigError(f"unknown {kind} '{name_or_path}'; shipped {kind}s: {', '.join(shipped)} "
                          f'(or give a path to a YAML file)')
    return path
