"""The Gymnasium envs on the compiled extension: one env, and a vector of envs stepped in Rust."""

import json
import os

import gymnasium
import numpy as np

import cropcrl_gym  # the JSON-lines adapter, shipped in the same wheel
from gymnasium import spaces
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from ._cropcrl import CropcrlError, NativeEnv, NativeVectorEnv

ENV_ID = "cropcrl/Fertilization-v0"


def register():
    """Register ``cropcrl/Fertilization-v0`` for ``gymnasium.make`` (the single env) and
    ``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")`` (the vector env)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(
            id=ENV_ID,
            entry_point="cropcrl.envs:FertilizationEnv",
            vector_entry_point="cropcrl.envs:VectorEnv",
        )


def options_json(options):
    """The keyword options as the JSON object the extension reads (paths as strings)."""
    return json.dumps(options, default=_plain)


def _plain(value):
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if isinstance(value, np.generic):
        return value.item()
    raise CropcrlError(f"option value {value!r}: give a string, number, boolean or path")


def spaces_of(description):
    """The observation and action spaces of one env, from its description."""
    observation, action = description["observation"], description["action"]
    low = np.array([-np.inf if v is None else v for v in observation["low"]], dtype=np.float32)
    high = np.array([np.inf if v is None else v for v in observation["high"]], dtype=np.float32)
    return spaces.Box(low, high, dtype=np.float32), action_space_of(action)


def action_space_of(action):
    """The Gymnasium action space of the description's ``action`` (docs/irrigation.md), as the
    JSON-lines adapter declares it: ``Discrete`` (N, water, or both flattened as ``k = n_index *
    irrigation_levels + irrigation_index``), a ``Box`` of one amount, or ``Box([kg N/ha, mm])``."""
    return cropcrl_gym.action_space_of(action)


def _seed_from(np_random, seed):
    """The episode seed: the caller's, or one drawn from the env's generator (as the
    JSON-lines adapter draws it)."""
    if seed is None:
        return int(np_random.integers(0, 2**63 - 1))
    return int(seed)


def _refuse_reset_options(options):
    if options:
        raise CropcrlError(f"reset(options={options!r}): the env takes no reset options")


def _refuse_render_mode(render_mode):
    if render_mode is not None:
        raise CropcrlError(f"render_mode={render_mode!r}: the env has no render modes")


class _Closed:
    """Stands in for the native env after close(): every call is refused."""

    def __getattr__(self, name):
        raise CropcrlError("the environment is closed")


class FertilizationEnv(gymnasium.Env):
    """One maize season per episode, one day per step (see the package's documentation)."""

    metadata = {"render_modes": []}

    def __init__(self, render_mode=None, **options):
        _refuse_render_mode(render_mode)
        self.render_mode = None
        self._native = NativeEnv(options_json(options))
        self.description = json.loads(self._native.description)
        self.observation_names = self.description["observation"]["names"]
        self.observation_units = self.description["observation"]["units"]
        self.observation_space, self.action_space = spaces_of(self.description)

    def reset(self, *, seed=None, options=None):
        """Start the season of ``seed`` (one drawn from the env's generator when None)."""
        _refuse_reset_options(options)
        super().reset(seed=seed)
        return self._native.reset(_seed_from(self.np_random, seed))

    def step(self, action):
        """Apply today's dose (an index, or kg N/ha when continuous) and simulate the day."""
        return self._native.step(action)

    def close(self):
        self._native = _Closed()


class VectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` envs stepped together in Rust, with same-step autoreset: where an env
    ended, ``infos["final_obs"]`` and ``infos["final_info"]`` hold the finished episode's
    last observation and info, and the returned observation is the next episode's first.
    Env i of ``reset(seed=S)`` plays the seed in ``infos["seed"][i]``
    (``cropcrl.episode_seed(S, i, 0)``), its next episodes ``episode_seed(S, i, 1)``, ..."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(self, num_envs, render_mode=None, **options):
        _refuse_render_mode(render_mode)
        self.render_mode = None
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)):
            raise CropcrlError(f"num_envs={num_envs!r}: give a whole number of envs")
        self._native = NativeVectorEnv(options_json(options), int(num_envs))
        self.num_envs = int(num_envs)
        self.description = json.loads(self._native.description)
        self.observation_names = self.description["observation"]["names"]
        self.observation_units = self.description["observation"]["units"]
        self.single_observation_space, self.single_action_space = spaces_of(self.description)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._discrete = isinstance(self.single_action_space, spaces.Discrete)
        self._full = options.get("info") == "full"

    def reset(self, *, seed=None, options=None):
        """Start every env; env i gets the seed its info shows, mixed from ``seed``."""
        _refuse_reset_options(options)
        if seed is not None and not isinstance(seed, (int, np.integer)):
            raise CropcrlError(
                f"reset(seed={seed!r}): give one base seed (env i plays episode_seed(seed, i, 0))"
            )
        super().reset(seed=seed)
        obs, infos = self._native.reset(_seed_from(self.np_random, seed))
        return obs, self._laid_out(infos)

    def step(self, actions):
        obs, rewards, terminated, truncated, infos, finals = self._native.step(
            self._actions(actions)
        )
        infos = self._laid_out(infos)
        # the summary infos come with final_obs / final_info laid out in Rust (finals is
        # empty); full infos list the ended envs in finals, laid out here
        for i, final_obs, final_info in finals:
            final_info["seed"] = np.uint64(final_info["seed"])
            infos = self._add_info(infos, {"final_obs": final_obs, "final_info": final_info}, i)
        return obs, rewards, terminated, truncated, infos

    def _actions(self, actions):
        """int64 indices (discrete) or float64 amounts (continuous; ``[kg N/ha, mm]`` rows
        in the ``all`` Box), one per env; anything else goes to the extension as it is, to be
        refused there with its message."""
        array = np.asarray(actions)
        if array.dtype.kind in "iu":
            return array.astype(np.int64, copy=False)
        if array.dtype.kind == "f":
            return array.astype(np.float64, copy=False)
        return array

    def _laid_out(self, infos):
        """Gymnasium's vector info layout: the summary comes laid out from Rust; full infos
        (nested daily state) come one per env and are laid out here."""
        if not self._full:
            return infos
        out = {}
        for i, info in enumerate(infos):
            info["seed"] = np.uint64(info["seed"])
            out = self._add_info(out, info, i)
        return out

    def close_extras(self, **kwargs):
        self._native = _Closed()
