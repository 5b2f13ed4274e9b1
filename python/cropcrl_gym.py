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
``cropcrl/Fertilization-v0`` for ``gymnasium.make``. Without it, the same class works with
plain lists. Only the standard library is required.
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

    _Base = gymnasium.Env
except ImportError:  # the adapter also runs on the standard library alone
    np = None
    gymnasium = None
    _Base = object

PROTOCOL = "cropcrl-env/1"
ENV_ID = "cropcrl/Fertilization-v0"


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


class CropcrlEnv(_Base):
    """One maize season per episode, one day per step (see the module's documentation)."""

    metadata = {"render_modes": []}

    def __init__(self, cropcrl=None, render_mode=None, **options):
        self.render_mode = render_mode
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
        self.hello = self._receive()
        if self.hello.get("protocol") != PROTOCOL:
            self.close()
            raise CropcrlError(
                f"{command[0]} speaks {self.hello.get('protocol')!r}, this adapter {PROTOCOL!r}"
            )
        observation = self.hello["observation"]
        self.observation_names = observation["names"]
        self.observation_units = observation["units"]
        self._discrete = self.hello["action"]["kind"] == "discrete"
        if gymnasium is not None:
            self.observation_space = _box(observation["low"], observation["high"])
            self.action_space = self._gym_action_space()

    def _gym_action_space(self):
        action = self.hello["action"]
        if self._discrete:
            return spaces.Discrete(action["n"])
        return spaces.Box(0.0, action["max_kg_ha"], shape=(1,), dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        """Start the season of ``seed`` (a new one from the env's generator when None)."""
        if gymnasium is not None:
            super().reset(seed=seed)
            if seed is None:
                seed = int(self.np_random.integers(0, 2**63 - 1))
        request = {"cmd": "reset"} if seed is None else {"cmd": "reset", "seed": int(seed)}
        reply = self._request(request)
        return self._observation(reply["obs"]), reply["info"]

    def step(self, action):
        """Apply today's dose (an index, or kg N/ha when continuous) and simulate the day."""
        reply = self._request({"cmd": "step", "action": self._action(action)})
        return (
            self._observation(reply["obs"]),
            float(reply["reward"]),
            bool(reply["terminated"]),
            bool(reply["truncated"]),
            reply["info"],
        )

    def close(self):
        proc = getattr(self, "_proc", None)
        if proc is None:
            return
        self._proc = None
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

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def _action(self, action):
        if hasattr(action, "tolist"):
            action = action.tolist()
        if isinstance(action, list) and len(action) == 1:
            action = action[0]
        return int(action) if self._discrete else float(action)

    def _observation(self, values):
        return np.asarray(values, dtype=np.float32) if np is not None else values

    def _request(self, request):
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


def _box(low, high):
    low = np.array([-np.inf if v is None else v for v in low], dtype=np.float32)
    high = np.array([np.inf if v is None else v for v in high], dtype=np.float32)
    return spaces.Box(low, high, dtype=np.float32)


if gymnasium is not None and ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point=CropcrlEnv)
