"""A Stable-Baselines3 ``VecEnv`` on cropcrl's Rust vector env (``pip install stable-baselines3``).

    import cropcrl.sb3
    from stable_baselines3 import PPO
    env = cropcrl.sb3.VecEnv(64, history=5)
    PPO("MlpPolicy", env, gamma=1.0).learn(100_000)

SB3's conventions: ``reset()`` returns the observations only, ``step_wait()`` returns
``(obs, rewards, dones, infos)`` with ``dones = terminated | truncated`` and one info dict per
env; where an episode ended, its dict holds ``terminal_observation`` (the finished episode's
last observation, the returned one being the next episode's first), ``TimeLimit.truncated``
(ended by the season limit, not by maturity) and the finished episode's info (yield, N,
leaching, status, seed, ...); the other dicts are empty. ``seed(s)`` makes the next
``reset()`` play seed ``cropcrl.episode_seed(s, i, 0)`` in env i (SB3 would give ``s + i``).
"""

import numpy as np

from .envs import VectorEnv as _GymVectorEnv

try:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv as _Sb3VecEnv
except ImportError as error:  # the core below still imports, for tests without SB3
    _Sb3VecEnv = None
    _IMPORT_ERROR = error


class VecEnvCore:
    """SB3's step and reset conventions on the vector env, without SB3's base class."""

    def __init__(self, num_envs, **options):
        self.envs = _GymVectorEnv(num_envs, **options)
        self.num_envs = self.envs.num_envs
        self.observation_space = self.envs.single_observation_space
        self.action_space = self.envs.single_action_space
        self._base_seed = None
        self._actions = None

    def seed(self, seed=None):
        """The base seed of the next reset (None: drawn); the seeds env i will play first."""
        self._base_seed = seed
        if seed is None:
            return [None] * self.num_envs
        from . import episode_seed

        return [episode_seed(int(seed), i, 0) for i in range(self.num_envs)]

    def reset(self):
        obs, _ = self.envs.reset(seed=self._base_seed)
        self._base_seed = None
        return obs

    def step_async(self, actions):
        self._actions = actions

    def step_wait(self):
        actions, self._actions = self._actions, None
        if actions is None:
            from . import CropcrlError

            raise CropcrlError("step_wait() without step_async(actions)")
        if np.ndim(actions) == 2 and np.shape(actions)[1] == 1 and self._discrete():
            actions = np.reshape(actions, -1)  # SB3 may hand discrete actions as a column
        obs, rewards, terminated, truncated, infos = self.envs.step(actions)
        dones = terminated | truncated
        return obs, rewards.astype(np.float32), dones, self._info_list(infos, terminated, truncated)

    def _discrete(self):
        return not hasattr(self.action_space, "shape") or self.action_space.shape == ()

    def _info_list(self, infos, terminated, truncated):
        out = [{} for _ in range(self.num_envs)]
        if "final_obs" not in infos:
            return out
        final_info = infos["final_info"]
        for i in np.flatnonzero(infos["_final_obs"]):
            info = {
                key: values[i]
                for key, values in final_info.items()
                if not key.startswith("_") and not isinstance(values, dict)
            }
            info["terminal_observation"] = infos["final_obs"][i]
            info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            out[i] = info
        return out

    def close(self):
        self.envs.close()

    def get_attr(self, attr_name, indices=None):
        return [getattr(self.envs, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name, value, indices=None):
        from . import CropcrlError

        raise CropcrlError(
            f"set_attr({attr_name!r}): the envs are one Rust vector env; "
            "build another with the options you need"
        )

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        from . import CropcrlError

        raise CropcrlError(
            f"env_method({method_name!r}): the envs are one Rust vector env, with no "
            "per-env Python methods"
        )

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * len(self._indices(indices))

    def _indices(self, indices):
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices


if _Sb3VecEnv is not None:

    class VecEnv(VecEnvCore, _Sb3VecEnv):
        """``num_envs`` cropcrl envs as one SB3 ``VecEnv`` (options as cropcrl.VectorEnv's)."""

        def __init__(self, num_envs, **options):
            VecEnvCore.__init__(self, num_envs, **options)
            _Sb3VecEnv.__init__(self, self.num_envs, self.observation_space, self.action_space)

        def seed(self, seed=None):
            return VecEnvCore.seed(self, seed)

        def reset(self):
            if any(getattr(self, "_options", None) or []):  # SB3 2.x's set_options()
                from . import CropcrlError

                raise CropcrlError(f"reset options {self._options!r}: the env takes none")
            return VecEnvCore.reset(self)

else:

    def VecEnv(num_envs, **options):  # noqa: N802 (stands in for the class)
        """Needs Stable-Baselines3."""
        raise ImportError(
            "cropcrl.sb3.VecEnv needs Stable-Baselines3 (pip install stable-baselines3)"
        ) from _IMPORT_ERROR
