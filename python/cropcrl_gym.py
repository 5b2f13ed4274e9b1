"""cropcrl's fertilization environment for Python: a Gymnasium ``Env`` on the native simulator.

One ``cropcrl env-server`` process per environment, spoken to in JSON lines (protocol
``cropcrl-env/1``; ``cropcrl env-server --help``). Each episode is a maize season at Ames, Iowa,
from planting to maturity; each step is a day; the action is that day's nitrogen dose; the
reward is the paper's Eq. 2 (w1*yield at harvest - w2*N - w3*leaching every day). With the
same options and seed, an episode is the one ``cropcrl simulate`` runs.

    import cropcrl_gym
    env = cropcrl_gym.CropcrlEnv(scenario="t+2,p-35", history=5)
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(15)   # 150 kg N/ha today

Keyword options are ``cropcrl env-server``'s long options, ``_`` for ``-`` (``weather=``,
``wgen=True``, ``task=``, ``scenario=``, ``population=``, ``actions="continuous"``,
``observation="table1,xlai"``, ``normalize=True``, ``history=5``, ``info="full"``,
``backend="dssat"``, ...). The executable is ``cropcrl=PATH``, else ``$CROPCRL``, else
``cropcrl`` on the PATH (``cargo install --path crates/cropcrl``).

With Gymnasium installed, ``CropcrlEnv`` is a ``gymnasium.Env`` (``Box`` observations of
float32, ``Discrete(21)`` or ``Box(0, 200, (1,))`` actions) and is registered as
``cropcrl/FertilizationServer-v0`` for ``gymnasium.make``. Without it, the same class works with
plain lists. Only the standard library is required.

``CropcrlVectorEnv(num_envs, **options)`` (Gymnasium only) is a ``gymnasium.vector.VectorEnv``
of ``num_envs`` envs stepped in parallel by one server (``--num-envs``), with same-step
autoreset: where an env ended, ``infos["final_obs"]`` and ``infos["final_info"]`` hold the
finished episode's last observation and info, and the returned observation is already the
next episode's first.
"""

import json
import os
import shutil
import subprocess
import tempfile

try:
    import numpy as np
    import gymnasium
    from gymnasium import spaces
    from gymnasium.vector import AutoresetMode, VectorEnv
    from gymnasium.vector.utils import batch_space

    _Base = gymnasium.Env
except ImportError:  # the adapter also runs on the standard library alone
    np = None
    gymnasium = None
    _Base = object

PROTOCOL = "cropcrl-env/1"
# (cropcrl/Fertilization-v0 is the in-process env of the `cropcrl` package)
ENV_ID = "cropcrl/FertilizationServer-v0"


class CropcrlError(RuntimeError):
    """The server refused a request, or could not start."""


def find_cropcrl(explicit=None):
    """The cropcrl executable: ``explicit``, ``$CROPCRL``, or ``cropcrl`` on the PATH."""
    path = explicit or os.environ.get("CROPCRL") or shutil.which("cropcrl")
    if not path:
        raise CropcrlError(
            "no cropcrl executable: pass cropcrl=PATH, set CROPCRL, or put cropcrl on the "
            "PATH (cargo install --path crates/cropcrl)"
        )
    return path


def server_arguments(options):
    """``cropcrl env-server`` arguments of keyword options: True is a flag, None/False omitted."""
    args = []
    for key, value in options.items():
        if value is None or value is False:
            continue
        flag = "--" + key.replace("_", "-")
        args += [flag] if value is True else [flag, str(value)]
    return args


class _Server:
    """A ``cropcrl env-server`` process: its hello, requests and replies."""

    def __init__(self, cropcrl, options):
        self._stderr = tempfile.TemporaryFile(mode="w+")
        command = [find_cropcrl(cropcrl), "env-server", *server_arguments(options)]
        self._proc = subprocess.Popen(
            command,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self._stderr,
            text=True,
            bufsize=1,
        )
        try:
            self.hello = self._receive()
        except CropcrlError:
            self.close()
            raise
        if self.hello.get("protocol") != PROTOCOL:
            self.close()
            raise CropcrlError(
                f"{command[0]} speaks {self.hello.get('protocol')!r}, this adapter {PROTOCOL!r}"
            )
        self.discrete = self.hello["action"]["kind"].endswith("discrete")

    def request(self, request):
        if self._proc is None:
            raise CropcrlError("the environment is closed")
        try:
            self._proc.stdin.write(json.dumps(request) + "\n")
            self._proc.stdin.flush()
        except OSError:
            pass  # the server is gone; _receive says why
        reply = self._receive()
        if "error" in reply:
            raise CropcrlError(reply["error"])
        return reply

    def _receive(self):
        line = self._proc.stdout.readline()
        if not line:
            code = self._proc.wait()
            self._stderr.seek(0)
            message = self._stderr.read().strip()
            raise CropcrlError(f"cropcrl env-server exited with status {code}: {message}")
        return json.loads(line)

    def action(self, action):
        """A JSON action: an index (discrete), an amount (continuous), or [kg N/ha, mm] (the
        continuous all mode)."""
        if hasattr(action, "tolist"):
            action = action.tolist()
        if self.hello["action"]["kind"] == "all_continuous":
            return [float(a) for a in action]
        if isinstance(action, list) and len(action) == 1:
            action = action[0]
        return int(action) if self.discrete else float(action)

    def spaces(self):
        """The Gymnasium observation and action spaces of one env."""
        observation, action = self.hello["observation"], self.hello["action"]
        return _box(observation["low"], observation["high"]), action_space_of(action)

    def kill(self):
        """Stop the server at once (for tests of a server that died)."""
        self._proc.kill()
        self._proc.wait()

    def close(self):
        proc, self._proc = self._proc, None
        if proc is None:
            return
        if proc.poll() is None:
            try:
                proc.stdin.write('{"cmd": "close"}\n')
                proc.stdin.flush()
            except OSError:
                pass
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        for stream in (proc.stdin, proc.stdout, self._stderr):
            try:
                stream.close()
            except OSError:  # a server that died leaves unflushed input behind
                pass


def _observation(values):
    return np.asarray(values, dtype=np.float32) if np is not None else values


def _seed_from(np_random, seed):
    """The seed to send: the caller's, or one drawn from the env's generator."""
    if seed is None:
        return int(np_random.integers(0, 2**63 - 1))
    return int(seed)


class CropcrlEnv(_Base):
    """One maize season per episode, one day per step (see the module's documentation)."""

    metadata = {"render_modes": []}

    def __init__(self, cropcrl=None, render_mode=None, **options):
        self.render_mode = render_mode
        self._server = _Server(cropcrl, options)
        self.hello = self._server.hello
        self.observation_names = self.hello["observation"]["names"]
        self.observation_units = self.hello["observation"]["units"]
        if gymnasium is not None:
            self.observation_space, self.action_space = self._server.spaces()

    def reset(self, *, seed=None, options=None):
        """Start the season of ``seed`` (a new one from the env's generator when None)."""
        request = {"cmd": "reset"}
        if gymnasium is not None:
            super().reset(seed=seed)
            request["seed"] = _seed_from(self.np_random, seed)
        elif seed is not None:
            request["seed"] = int(seed)
        reply = self._server.request(request)
        return _observation(reply["obs"]), reply["info"]

    def step(self, action):
        """Apply today's dose (an index, or kg N/ha when continuous) and simulate the day."""
        reply = self._server.request({"cmd": "step", "action": self._server.action(action)})
        return (
            _observation(reply["obs"]),
            float(reply["reward"]),
            bool(reply["terminated"]),
            bool(reply["truncated"]),
            reply["info"],
        )

    def close(self):
        server = getattr(self, "_server", None)
        if server is not None:
            server.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


def action_space_of(action):
    """The Gymnasium space of the hello's action: Discrete (N, water, or both flattened as
    k = n_index * irrigation_levels + irrigation_index), or a Box of kg N/ha, mm or both."""
    kind = action["kind"]
    if kind == "discrete":
        return spaces.Discrete(action["n"])
    if kind == "irrigation_discrete":
        return spaces.Discrete(action["levels"])
    if kind == "all_discrete":
        return spaces.Discrete(action["n_levels"] * action["irrigation_levels"])
    if kind == "all_continuous":
        high = np.array([action["max_kg_ha"], action["max_mm"]], dtype=np.float32)
        return spaces.Box(np.zeros(2, dtype=np.float32), high, dtype=np.float32)
    high = action["max_kg_ha"] if kind == "continuous" else action["max_mm"]
    return spaces.Box(0.0, high, shape=(1,), dtype=np.float32)


def _box(low, high):
    low = np.array([-np.inf if v is None else v for v in low], dtype=np.float32)
    high = np.array([np.inf if v is None else v for v in high], dtype=np.float32)
    return spaces.Box(low, high, dtype=np.float32)


if gymnasium is not None:

    class CropcrlVectorEnv(VectorEnv):
        """``num_envs`` envs stepped in parallel by one server, same-step autoreset."""

        metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.SAME_STEP}

        def __init__(self, num_envs, cropcrl=None, **options):
            self._server = _Server(cropcrl, {**options, "num_envs": int(num_envs)})
            self.hello = self._server.hello
            self.num_envs = int(num_envs)
            self.observation_names = self.hello["observation"]["names"]
            self.single_observation_space, self.single_action_space = self._server.spaces()
            self.observation_space = batch_space(self.single_observation_space, self.num_envs)
            self.action_space = batch_space(self.single_action_space, self.num_envs)

        def reset(self, *, seed=None, options=None):
            """Start every env; env i gets the seed its info shows, mixed from ``seed``."""
            if isinstance(seed, (list, tuple)):
                seed = seed[0]  # one base seed seeds them all
            super().reset(seed=seed)
            seed = _seed_from(self.np_random, seed)
            reply = self._server.request({"cmd": "reset", "seed": seed})
            return np.asarray(reply["obs"], dtype=np.float32), self._batched(reply["infos"])

        def step(self, actions):
            actions = [self._server.action(a) for a in actions]
            reply = self._server.request({"cmd": "step", "actions": actions})
            infos = self._batched(reply["infos"])
            for i, final in enumerate(reply["final"]):
                if final is not None:
                    obs = np.asarray(final["obs"], dtype=np.float32)
                    final_info = _uint64_seed(final["info"])
                    infos = self._add_info(infos, {"final_obs": obs, "final_info": final_info}, i)
            return (
                np.asarray(reply["obs"], dtype=np.float32),
                np.asarray(reply["rewards"], dtype=np.float64),
                np.asarray(reply["terminated"], dtype=np.bool_),
                np.asarray(reply["truncated"], dtype=np.bool_),
                infos,
            )

        def _batched(self, infos):
            """Gymnasium's vector layout of one info per env (a dict of arrays with `_key`
            masks), built key by key; nested values (`info="full"`) through `_add_info`."""
            out = {}
            for key, first in infos[0].items():
                values = [info[key] for info in infos]
                if first is None or isinstance(first, dict):
                    for i, value in enumerate(values):
                        out = self._add_info(out, {key: value}, i)
                    continue
                dtype = np.uint64 if key == "seed" else object if isinstance(first, str) else None
                out[key] = np.array(values, dtype=dtype)
                out["_" + key] = np.ones(len(infos), dtype=np.bool_)
            return out

        def close_extras(self, **kwargs):
            self._server.close()

    def _uint64_seed(info):
        """The info with its seed as NumPy uint64 (episode seeds use all 64 bits, and the
        vector infos are arrays)."""
        return {**info, "seed": np.uint64(info["seed"])}

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point=CropcrlEnv)
