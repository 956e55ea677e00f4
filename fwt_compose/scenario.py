"""Scenarios: what to simulate (config/scenarios/*.yaml).

A scenario names the turbine, the platform, the controller (file, kind, gains,
sample time), the wind and waves, the duration, the integration step and the
output file.  Loading validates every key; :func:`build` turns a scenario into
the model, the controller and the input objects shared by the in-process run and
the ROS 2 nodes.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

from fwt_config.schema import ConfigError, Field, load_mapping, resolve_named, validate
from fwt_sim.variant import validate_variant


def _any_mapping(value, source, key, base_dir):
    if value is None:
        return None
    if not isinstance(value, dict):
        raise ConfigError(f"{source}: key '{key}': expected a mapping")
    return {'_raw': value, '_source': source, '_key': key, '_base_dir': base_dir}


SCENARIO_SPEC = {
    'name': Field('str', default='scenario'),
    'description': Field('str', default=''),
    'turbine': Field('str', default='nrel5mw'),
    'platform': Field('str'),
    'controller': {
        'file': Field('str', default='nrel5mw_oc3'),
        'kind': Field('choice', choices=('baseline', 'nacelle_feedback'), default='baseline'),
        'gains': _any_mapping,
        'dt': Field('float', 0.001, 1.0, 's', default=0.05),
        'k_nv': Field('float', -10.0, 10.0, 'rad/(m/s)', default=None),
    },
    'wind': _any_mapping,
    'waves': _any_mapping,
    'duration': Field('float', 0.0, 1e6, 's', lo_open=True),
    'substeps': Field('int', 1, 1000, default=2),
    'initial': Field('choice', choices=('steady', 'rest'), default='steady'),
    'initial_wind': Field('float', 0.5, 70.0, 'm/s', default=None),
    'output': Field('str', default='out/{name}.csv'),
    'variant': validate_variant,
}


@dataclass
class Scenario:
    """A validated scenario (see SCENARIO_SPEC); ``source`` is the file it came from."""

    data: dict
    source: str
    base_dir: str

    @property
    def name(self) -> str:
        return self.data['name']

    @property
    def duration(self) -> float:
        return self.data['duration']

    @property
    def dt(self) -> float:
        return self.data['controller']['dt']

    def input_files(self) -> list[str]:
        """Absolute paths of the files this scenario reads: itself, the turbine (and its rotor table),
        platform and controller files, a published added-mass set, a wind file.  Outputs must not be
        any of them (fwt_config.files)."""
        from fwt_config.schema import config_path
        d = self.data
        out = [self.source]
        for name, sub, kind in ((d['turbine'], 'turbine', 'turbine'), (d['platform'], 'platforms', 'platform'),
                                (d['controller']['file'], 'controller', 'controller')):
            try:
                out.append(resolve_named(name, sub, kind))
            except ConfigError:
                pass
        am = d['variant']['added_mass']
        if am not in ('platform', 'strip_theory'):
            out.append(config_path('added_mass', am + '.yaml'))
        out.append(config_path('rotor', 'Cp_Ct_Cq.NREL5MW.txt'))
        for block in (d['wind'], d['waves']):
            raw = (block or {}).get('_raw') or {}
            f = raw.get('file')
            if isinstance(f, str) and f:
                out.append(f if os.path.isabs(f) else os.path.join(block['_base_dir'], f))
        return [os.path.abspath(p) for p in out]

    @property
    def output(self) -> str:
        out = self.data['output'].format(name=self.name)
        return out if os.path.isabs(out) else os.path.join(os.getcwd(), out)


def load_scenario(path_or_name: str, overrides: dict | None = None, labels: dict | None = None) -> Scenario:
    """Load a scenario file (or a shipped name such as 'default').

    overrides: nested dict merged into the file's content before validation (the
    CLI uses it for --platform, --wind, --duration, ...).  labels: {top-level key: where the
    override came from, e.g. '--output'}, so that an error blames the option, not the file.
    """
    path = resolve_named(path_or_name, 'scenarios', 'scenario')
    try:
        return _load_scenario(path, overrides)
    except ConfigError as exc:
        msg = str(exc)
        for key, label in (labels or {}).items():
            if key in (overrides or {}):
                head = f"{path}: key '{key}"
                if msg.startswith(head):
                    rest = msg[len(head):]
                    sub = rest[:rest.index("'")] if "'" in rest else ''
                    raise ConfigError(f'{label}{" (" + key + sub + ")" if sub else ""}{rest[len(sub) + 1:]}') \
                        from None
        raise


def _load_scenario(path: str, overrides: dict | None) -> Scenario:
    raw = load_mapping(path, overrides)
    base = os.path.dirname(os.path.abspath(path))
    data = validate(raw, SCENARIO_SPEC, path, base_dir=base)
    for key, value, sub, kind in (('turbine', data['turbine'], 'turbine', 'turbine'),
                                  ('platform', data['platform'], 'platforms', 'platform'),
                                  ('controller.file', data['controller']['file'], 'controller', 'controller')):
        try:
            ref = resolve_named(value, sub, kind)
        except ConfigError as exc:
            raise ConfigError(f"{path}: key '{key}': {exc}") from None
        if not os.path.isabs(ref) and not os.path.exists(ref):
            ref = os.path.join(base, ref)        # a path relative to the scenario file
        if not os.path.isfile(ref):
            raise ConfigError(f"{path}: key '{key}': {value}: file not found; expected a shipped {kind} "
                              f'name or a path to a YAML file')
        if value.endswith(('.yaml', '.yml')) or os.sep in value:   # a path: keep it absolute for the nodes
            ref = os.path.abspath(ref)
            if key == 'controller.file':
                data['controller']['file'] = ref
            else:
                data[key] = ref
    if data['wind'] is None:
        raise ConfigError(f"{path}: key 'wind': missing; expected a mapping such as "
                          '{type: constant, speed: 16.0}')
    from fwt_sim.stepsize import check_whole_steps
    check_whole_steps(data['duration'], data['controller']['dt'], f"{path}: key 'duration'")
    w = data['wind'].get('_raw', {}) if isinstance(data['wind'], dict) else {}
    rec = w.get('duration') if isinstance(w, dict) and w.get('type') == 'turbulent' else None
    if isinstance(rec, (int, float)) and rec < data['duration']:
        raise ConfigError(f"{path}: key 'wind.duration': the turbulence record of {rec:g} s is shorter than the "
                          f"{data['duration']:g} s run and would repeat; expected at least {data['duration']:g} s "
                          f'(or leave it out: the record then spans the run)')
    name = data['name']
    if not isinstance(name, str) or not name or name in ('.', '..') or '/' in name or os.sep in name or '\0' in name:
        raise ConfigError(f"{path}: key 'name': {name!r} is not a plain name (no path separators, not '.' or "
                          f"'..'); it names the output files")
    try:
        data['output'].format(name=data['name'])
    except (KeyError, IndexError, ValueError, AttributeError) as exc:
        raise ConfigError(f"{path}: key 'output': {data['output']!r} is not a valid file name template "
                          f"({type(exc).__name__}: {exc}); the only placeholder is {{name}}") from None
    return Scenario(data=data, source=path, base_dir=base)


def build_wind(scn: Scenario):
    from fwt_env.wind import wind_from_config
    w = scn.data['wind']
    return wind_from_config(w['_raw'], w['_source'], w['_key'], w['_base_dir'])


def build_waves(scn: Scenario):
    w = scn.data['waves']
    if w is None:
        return None
    from fwt_env.waves import waves_from_config
    from fwt_sim.turbine import load_turbine
    turbine = load_turbine(scn.data['turbine'])
    return waves_from_config(w['_raw'], w['_source'], w['_key'], w['_base_dir'],
                             site_depth=turbine.env['water_depth'],
                             site=f"{turbine.source} (environment.water_depth)")


def build_controller(scn: Scenario):
    """The controller object of a scenario (baseline or nacelle feedback).

    The scenario's ``controller`` block overrides the controller file's sample time and gains; a bad
    override is reported against the scenario's key (controller.gains.kp, ...), not the file."""
    from fwt_controller.baseline import BaselineController, load_controller_params
    c = scn.data['controller']
    path = resolve_named(c['file'], 'controller', 'controller')
    gains = c['gains']['_raw'] if c['gains'] else None
    overrides = {'dt': c['dt'], **(gains or {})}
    tag = '<controller overrides>'
    try:
        params = load_controller_params(path, overrides, tag)
    except ConfigError as exc:
        msg = str(exc)
        if msg.startswith(tag):
            msg = msg[len(tag):]
            for k in ('kp', 'Ti', 'KP', 'KI'):
                msg = msg.replace(f"key 'gains.{k}'", f"key 'controller.gains.{k}'")
            msg = msg.replace("key 'gains'", "key 'controller.gains'").replace("key 'dt'", "key 'controller.dt'")
            raise ConfigError(f'{scn.source}{msg} (over {path})') from None
        raise
    if c['kind'] == 'nacelle_feedback':
        from fwt_controller.floating_feedback import NacelleFeedbackController
        return NacelleFeedbackController(params, k_nv=c['k_nv'])
    return BaselineController(params)


def build_model_for(scn: Scenario):
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    turbine = load_turbine(scn.data['turbine'])
    platform = load_platform(scn.data['platform'], turbine, scn.data['variant']['added_mass'])
    return build_model(turbine, platform, model=scn.data['variant']['model'])
