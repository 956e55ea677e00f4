"""Where a result came from: content hashes of the input files, the code version, atomic writes.

Results that feed other studies (the optimal-gains file of ``fwt optimize``, the stages of ``fwt
paper``) record the files that define the plant and the controller with their SHA-256, the fwt version
and a hash of fwt's own source, so that a consumer can refuse a result made from other inputs and a
rerun can reuse one made from the same inputs.
"""
from __future__ import annotations

import hashlib
import json
import os

from fwt_config.schema import config_path, resolve_named

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
#: the packages whose source changes numbers.  The report renderer is left out: it only formats what
#: fwt_studies/report_numbers.py (hashed) decides; its templates (fwt_studies/templates/*.j2) are not read either,
#: since only each package's own .py files are.
_CODE_PACKAGES = ('fwt_config', 'fwt_sim', 'fwt_controller', 'fwt_env', 'fwt_compose', 'fwt_studies', 'fwt_cli')
_CODE_EXCLUDE = ('fwt_studies/paper_report.py', 'fwt_cli/paper.py')
_CODE_HASH: str | None = None


def sha256_file(path: str) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, 'rb') as fh:
        for block in iter(lambda: fh.read(1 << 20), b''):
            h.update(block)
    return h.hexdigest()


def sha256_json(obj) -> str:
    """Hex SHA-256 of a JSON-able object (keys sorted, floats as repr: equal values, equal hash)."""
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()


def display_path(path: str) -> str:
    """A path relative to the source tree when inside it (stable across checkouts), else absolute."""
    p = os.path.abspath(path)
    try:
        rel = os.path.relpath(p, _ROOT)
    except ValueError:              # pragma: no cover - other drive
        return p
    return p if rel.startswith('..') else rel


def file_record(path: str) -> dict:
    """{'path': shown path, 'sha256': content hash} of one input file."""
    return {'path': display_path(path), 'sha256': sha256_file(path)}


def fwt_version() -> str:
    """The installed package version (setup.py), e.g. '0.1.0'."""
    try:
        from importlib.metadata import version
        return version('fwt')
    except Exception:               # pragma: no cover - not installed
        return 'unknown'


def code_hash() -> str:
    """SHA-256 over fwt's Python source (the packages of _CODE_PACKAGES; the nodes are left out) and the pinned
    requirements: any change of code or dependency versions that could move a number changes it."""
    global _CODE_HASH
    if _CODE_HASH is None:
        h = hashlib.sha256()
        for pkg in _CODE_PACKAGES:
            d = os.path.join(_ROOT, pkg)
            for name in sorted(os.listdir(d)):
                if name.endswith('.py') and f'{pkg}/{name}' not in _CODE_EXCLUDE:
                    h.update(f'{pkg}/{name}\0'.encode())
                    with open(os.path.join(d, name), 'rb') as fh:
                        h.update(fh.read())
        req = os.path.join(_ROOT, 'requirements.txt')
        if os.path.exists(req):
            with open(req, 'rb') as fh:
                h.update(fh.read())
        _CODE_HASH = h.hexdigest()
    return _CODE_HASH


def records_code_hash(modules=()) -> str:
    """SHA-256 over the sources that change a study's records: the packages below the studies (fwt_config,
    fwt_sim, fwt_controller, fwt_env, fwt_compose), the study's own ``modules`` (paths from the repository root)
    and the pinned requirements. Stored in a study's cache or run log, so a resume never mixes records of
    two code versions (the co-design cache, the compare-spars run log)."""
    from fwt_config import jitcache
    h = hashlib.sha256(jitcache.sources_digest(packages=('fwt_config', 'fwt_sim', 'fwt_controller', 'fwt_env',
                                                         'fwt_compose')).encode())
    for rel in tuple(modules) + ('requirements.txt',):
        with open(os.path.join(_ROOT, rel), 'rb') as fh:
            h.update(rel.encode() + b'\0' + fh.read())
    return h.hexdigest()


def code_record() -> dict:
    return {'fwt_version': fwt_version(), 'code_sha256': code_hash()}


def plant_files(turbine: str, platforms, controller: str, added_mass: str | None = None) -> dict:
    """The files that define the plant and the controller, with their content hashes:

    {'turbine': rec, 'rotor_table': rec, 'hull_mass_model': rec, 'controller': rec,
     'added_mass_set': rec (only for a published set), 'platforms': {name: rec}}.

    The hull mass model (config/design_space.yaml) is listed because the spars of Table 1 take their
    mass from it (``mass_model: hull``).
    """
    from fwt_config.schema import load_yaml
    from fwt_sim.variant import added_mass_sets
    tpath = resolve_named(turbine, 'turbine', 'turbine')
    out = {'turbine': file_record(tpath)}
    table = (load_yaml(tpath).get('rotor') or {}).get('table')
    if table:
        tp = table if os.path.isabs(table) else os.path.join(os.path.dirname(tpath), table)
        if os.path.exists(tp):
            out['rotor_table'] = file_record(tp)
    ds = config_path('design_space.yaml')
    if os.path.exists(ds):
        out['hull_mass_model'] = file_record(ds)
    out['controller'] = file_record(resolve_named(controller, 'controller', 'controller'))
    if added_mass and added_mass in added_mass_sets():
        out['added_mass_set'] = file_record(config_path('added_mass', added_mass + '.yaml'))
    out['platforms'] = {p: file_record(resolve_named(p, 'platforms', 'platform')) for p in platforms}
    return out


def diff_files(have: dict, want: dict, spars=None) -> list[str]:
    """Human-readable differences between two :func:`plant_files` records (only the platforms in
    ``spars`` if given): ['platform spar2 (config/platforms/spar2.yaml): content differs', ...]."""
    out = []
    for role in sorted(set(have) | set(want)):
        if role == 'platforms':
            continue
        a, b = have.get(role), want.get(role)
        if a is None or b is None:
            r = role.replace('_', ' ')
            out.append(f'{r} {b["path"]}: not used by the file' if a is None else
                       f'{r} {a["path"]}: used by the file, not now')
        elif a['sha256'] != b['sha256']:
            out.append(f'{role.replace("_", " ")} ({b["path"]}): content differs'
                       + (f' (was {a["path"]})' if a['path'] != b['path'] else ''))
    hp, wp = have.get('platforms', {}), want.get('platforms', {})
    for name in (spars if spars is not None else sorted(set(hp) | set(wp))):
        a, b = hp.get(name), wp.get(name)
        if a is None:
            out.append(f'platform {name}: not in the file')
        elif b is not None and a['sha256'] != b['sha256']:
            out.append(f'platform {name} ({b["path"]}): content differs')
    return out


def write_atomic(path: str, data: bytes | str) -> str:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename (the output
    rule of fwt_config.files): a reader sees the old file or the new one, never a part."""
    from fwt_config.files import atomic_output
    p = os.path.abspath(path)
    if isinstance(data, str):
        data = data.encode()
    with atomic_output(p) as tmp:
        with open(tmp, 'wb') as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
    return p


def write_json_atomic(path: str, obj) -> str:
    return write_atomic(path, json.dumps(obj, indent=1, sort_keys=False, allow_nan=True) + '\n')
