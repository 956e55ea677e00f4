"""What an environment of fwt_learn is made of: its options checked, its scenarios loaded, its spaces, and one
:class:`fwt_compose.stepping.Episode` per reset (the scenario with the episode's wind and wave seeds).

No Gymnasium here: fwt_learn.env and fwt_learn.vector wrap it in Gymnasium's classes.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np

from fwt_compose.stepping import FEATURES, MODES, REWARD_TERMS, Episode, reward_weights

ENV_ID = 'fwt/FloatingTurbine-v0'

#: Default reward weights (docs/learning.md): rotor-speed regulation first, the platform's pitch rate second, a
#: little pitch travel; leaving the physical range costs 2 per remaining step (more than any step of a run
#: that stays in range is likely to cost, so ending an episode early never pays).
DEFAULT_REWARD = {'rotor_speed': 1.0, 'platform_pitch_rate': 0.5, 'tower_base_moment': 0.0, 'pitch_travel': 0.1,
                  'paper_J': 0.0, 'termination': 2.0}
#: ``reward='paper_J'``: eq. 15's integrand alone, k_φ²(φ̇ − Ω_rated)² + k_xt²(x_t − x_t,0)² per step (plus the
#: termination penalty).
PAPER_J_REWARD = {'paper_J': 1.0, 'termination': 2.0}
#: Largest residual a residual policy may add to the baseline's pitch, rad (the default 2 deg; at most 0.5 rad).
DEFAULT_RESIDUAL_LIMIT = math.radians(2.0)
OUT_OF_SPACE = ('error', 'clip')
SEEDS = ('episode', 'scenario')
MAX_HISTORY = 100


class LearnConfigError(ValueError):
    """An option of the environment (or its scenario) that it cannot run: the message names it and the accepted
    values."""


@dataclass
class Options:
    """The checked options of an environment (fwt_learn.env.FloatingTurbineEnv documents them)."""

    scenarios: tuple
    overrides: dict
    mode: str
    history: int
    residual_limit: float
    weights: np.ndarray
    out_of_space: str
    seeds: str
    keep_rows: bool


def _choice(name, value, choices):
    if value not in choices:
        raise LearnConfigError(f"{ENV_ID}: {name}={value!r}; accepted: {', '.join(map(repr, choices))}")
    return value


def check_options(scenario='learn', overrides=None, mode='pitch', history=0, residual_limit=DEFAULT_RESIDUAL_LIMIT,
                  reward=None, out_of_space='error', seeds='episode', keep_rows=True) -> Options:
    """Options with every value checked; LearnConfigError naming the option and its accepted range."""
    scenarios = (scenario,) if isinstance(scenario, str) else tuple(scenario)
    if not scenarios or not all(isinstance(s, str) and s for s in scenarios):
        raise LearnConfigError(f'{ENV_ID}: scenario={scenario!r}; expected a scenario name or YAML path, or a list '
                               f'of them')
    if overrides is not None and not isinstance(overrides, dict):
        raise LearnConfigError(f'{ENV_ID}: overrides={overrides!r}; expected a mapping of scenario keys, e.g. '
                               "{'platform': 'spar2', 'variant': {'model': '9dof'}}")
    _choice('mode', mode, MODES)
    if isinstance(history, bool) or not isinstance(history, (int, np.integer)) or not 0 <= history <= MAX_HISTORY:
        raise LearnConfigError(f'{ENV_ID}: history={history!r}; expected an integer in [0, {MAX_HISTORY}] (past '
                               f'measurements in the observation)')
    if isinstance(residual_limit, bool) or not isinstance(residual_limit, (int, float)) or \
            not math.isfinite(residual_limit) or not 0.0 < residual_limit <= 0.5:
        raise LearnConfigError(f'{ENV_ID}: residual_limit={residual_limit!r}; expected a number in (0, 0.5] rad')
    if reward is None:
        terms = DEFAULT_REWARD
    elif reward == 'paper_J':
        terms = PAPER_J_REWARD
    elif isinstance(reward, dict):
        terms = reward
    else:
        raise LearnConfigError(f"{ENV_ID}: reward={reward!r}; expected None (the defaults), 'paper_J' or a mapping "
                               f"{{term: weight}} of {', '.join(REWARD_TERMS)}")
    try:
        weights = reward_weights(terms, f'{ENV_ID}: reward')
    except ValueError as exc:
        raise LearnConfigError(str(exc)) from None
    _choice('out_of_space', out_of_space, OUT_OF_SPACE)
    _choice('seeds', seeds, SEEDS)
    return Options(scenarios, dict(overrides or {}), mode, int(history), float(residual_limit), weights,
                   out_of_space, seeds, bool(keep_rows))


class Scenarios:
    """The scenarios of an environment, each loaded and its model built once; :meth:`episode` makes the Episode
    of a reset."""

    def __init__(self, opts: Options):
        from fwt_compose.scenario import build_model_for, load_scenario
        from fwt_config.schema import ConfigError
        self.opts = opts
        self.base, self.models = [], []
        for name in opts.scenarios:
            try:
                scn = load_scenario(name, opts.overrides)
                model = build_model_for(scn)
            except ConfigError as exc:
                raise LearnConfigError(f'{ENV_ID}: scenario {name!r}: {exc}') from None
            self.base.append(scn)
            self.models.append(model)
        m0 = self.models[0]
        params = self._controller_params(self.base[0])
        for scn, model in zip(self.base[1:], self.models[1:]):
            p = self._controller_params(scn)
            if (p.min_pitch, p.max_pitch, p.max_torque) != (params.min_pitch, params.max_pitch, params.max_torque) \
                    or model.gearbox_ratio != m0.gearbox_ratio:
                raise LearnConfigError(f'{ENV_ID}: scenario {scn.source}: its pitch range, maximum torque or gearbox '
                                       f'ratio differ from those of {self.base[0].source}; one environment has one '
                                       f'action and observation space')
        self.params, self.gear = params, m0.gearbox_ratio

    @staticmethod
    def _controller_params(scn):
        from fwt_compose.scenario import build_controller
        return build_controller(scn).params

    def seedable(self, i: int) -> tuple[bool, bool]:
        """(wind, waves): whether scenario i's wind and waves take a seed (turbulent wind, JONSWAP sea)."""
        d = self.base[i].data
        wind = (d['wind'] or {}).get('_raw') or {}
        waves = (d['waves'] or {}).get('_raw') or {}
        return wind.get('type') == 'turbulent', waves.get('type') == 'jonswap'

    def scenario_with_seeds(self, i: int, wind_seed, wave_seed):
        """Scenario i with these seeds (None: the file's) where it takes them; (scenario, wind seed, wave seed)
        actually used (None where the input has no seed)."""
        from fwt_compose.scenario import Scenario
        base = self.base[i]
        sw, sv = self.seedable(i)
        data = copy.deepcopy(base.data)
        if sw and wind_seed is not None:
            data['wind']['_raw']['seed'] = int(wind_seed)
        if sv and wave_seed is not None:
            data['waves']['_raw']['seed'] = int(wave_seed)
        ws = data['wind']['_raw'].get('seed', 0) if sw else None
        vs = data['waves']['_raw'].get('seed', 0) if sv else None
        return Scenario(data=data, source=base.source, base_dir=base.base_dir), ws, vs

    def episode(self, i: int, wind_seed=None, wave_seed=None, keep_rows=None) -> tuple:
        """(Episode, scenario, wind seed, wave seed) of scenario i with these seeds."""
        from fwt_config.schema import ConfigError
        from fwt_sim.plant import PlantError
        o = self.opts
        scn, ws, vs = self.scenario_with_seeds(i, wind_seed, wave_seed)
        try:
            ep = Episode(scn, self.models[i], o.mode, o.history, o.residual_limit, o.weights,
                         o.keep_rows if keep_rows is None else keep_rows)
        except (ConfigError, PlantError, ValueError) as exc:
            raise LearnConfigError(f'{ENV_ID}: scenario {scn.source} (wind seed {ws}, wave seed {vs}): {exc}') \
                from None
        return ep, scn, ws, vs

    # ------------------------------------------------------------------ spaces (as arrays; env.py makes Boxes)
    def observation_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) of one observation: per measurement (FEATURES) the plant's range of the generator speed
        (rotor speed -1 to 5 rad/s, fwt_sim.plant), the pitch range, the torque range, unbounded nacelle velocity
        and acceleration; repeated for each past sample."""
        p = self.params
        lo = np.array([-1.0 * self.gear, p.min_pitch, 0.0, -np.inf, -np.inf])
        hi = np.array([5.0 * self.gear, p.max_pitch, p.max_torque, np.inf, np.inf])
        h = self.opts.history + 1
        return np.tile(lo, h), np.tile(hi, h)

    def action_bounds(self) -> tuple[np.ndarray, np.ndarray, tuple]:
        """(low, high, labels) of the action of the mode."""
        p = self.params
        mode = self.opts.mode
        if mode == 'pitch':
            return np.array([p.min_pitch]), np.array([p.max_pitch]), ('pitch demand (rad)',)
        if mode == 'pitch_torque':
            return (np.array([p.min_pitch, 0.0]), np.array([p.max_pitch, p.max_torque]),
                    ('pitch demand (rad)', 'generator torque demand (N m)'))
        return np.array([-1.0]), np.array([1.0]), (f'pitch residual (units of residual_limit = '
                                                   f'{self.opts.residual_limit:g} rad)',)


def feature_names(history: int) -> list[str]:
    """Names of the observation's entries: FEATURES at t_k, then at t_k-1, ... (``name@-j``)."""
    out = []
    for j in range(history + 1):
        out += [f'{n}' if j == 0 else f'{n}@-{j}' for n, _ in FEATURES]
    return out

