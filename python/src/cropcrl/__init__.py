"""cropcrl's maize nitrogen-fertilization environment, in the Python process.

Each episode is a maize season at Ames, Iowa (or the weather, soil and cultivar you give), from
planting to maturity; each step is a day; the action is that day's nitrogen dose; the reward is
the paper's Eq. 2 (w1*yield at harvest - w2*N - w3*leaching every day). The simulator is
cropcrl's native CERES-Maize (or, with ``backend="dssat"``, the real DSSAT-CSM 4.8), compiled
into this package: no executable, no pipe.

    import cropcrl, gymnasium
    env = cropcrl.FertilizationEnv(scenario="t+2,p-35", history=5)
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(15)   # 150 kg N/ha today

    envs = cropcrl.VectorEnv(1024)                            # stepped in parallel in Rust
    envs = gymnasium.make_vec("cropcrl/Fertilization-v0", num_envs=64,
                              vectorization_mode="vector_entry_point")

Keyword options are ``cropcrl env-server``'s long options, ``_`` for ``-`` (``weather=``,
``wgen=True``, ``task=``, ``task_name=``, ``filex=``, ``treatment=`` (a DSSAT FileX treatment,
e.g. gym-DSSAT's UFGA8201 treatment 1), ``replace_management=True``, ``scenario=``,
``population=``,
``actions="continuous"``, ``observation="table1,xlai"``, ``normalize=True``, ``history=5``,
``info="full"``, ``backend="dssat"``, ...); ``None`` means the default. With the same options
and seed an episode is the one ``cropcrl simulate`` runs. A refused option or action raises
:class:`CropcrlError` with cropcrl's message.

``cropcrl.sb3.VecEnv`` is a Stable-Baselines3 ``VecEnv`` on the same vector env.
"""

from ._cropcrl import PROTOCOL, VERSION, CropcrlError, episode_seed
from .envs import ENV_ID, FertilizationEnv, VectorEnv, register

__all__ = [
    "ENV_ID",
    "PROTOCOL",
    "VERSION",
    "CropcrlError",
    "FertilizationEnv",
    "VectorEnv",
    "episode_seed",
    "register",
]
__version__ = VERSION

register()
