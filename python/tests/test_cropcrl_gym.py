"""Tests of the Python adapter against a built cropcrl (``CROPCRL=target/release/cropcrl``).

Run by ``cargo test`` (crates/cropcrl/tests/python_gym.rs), or alone:
``CROPCRL=target/release/cropcrl python3 python/tests/test_cropcrl_gym.py``. With
``CROPCRL_REQUIRE_GYMNASIUM=1`` a missing Gymnasium fails instead of skipping its tests.
"""

import json
import os
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import cropcrl_gym  # noqa: E402

CROPCRL = cropcrl_gym.find_cropcrl()
HAVE_GYMNASIUM = cropcrl_gym.gymnasium is not None
if os.environ.get("CROPCRL_REQUIRE_GYMNASIUM") == "1" and not HAVE_GYMNASIUM:
    raise SystemExit("CROPCRL_REQUIRE_GYMNASIUM=1 but gymnasium does not import")


def simulate(policy, seed, *extra):
    """`cropcrl simulate` of one episode, as its JSON report."""
    out = subprocess.run(
        [CROPCRL, "simulate", "--policy", policy, "--seed", str(seed), "--episodes", "1",
         "--actions", "discrete", "--format", "json", "--quiet", *extra],
        check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(out)["episodes"][0]


def run_schedule(env, seed, doses_by_step):
    """Total reward and last info of an episode applying doses_by_step[k] on step k (else 0)."""
    env.reset(seed=seed)
    total, step, done = 0.0, 0, False
    while not done:
        _, reward, terminated, truncated, info = env.step(doses_by_step.get(step, 0))
        total += reward
        step += 1
        done = terminated or truncated
    return total, info


class AdapterTest(unittest.TestCase):
    def setUp(self):
        self.env = cropcrl_gym.CropcrlEnv(cropcrl=CROPCRL)

    def tearDown(self):
        self.env.close()

    def test_farmer_episode_is_the_one_cropcrl_simulate_runs(self):
        # farmer:150 applies action 15 at planting, the first step
        total, info = run_schedule(self.env, 3, {0: 15})
        reference = simulate("farmer:150", 3)
        self.assertAlmostEqual(total, reference["reward"], delta=1e-6 * abs(reference["reward"]))
        self.assertAlmostEqual(info["yield_kg_ha"], reference["yield_kg_ha"], delta=0.05)
        self.assertEqual(info["n_applied_kg_ha"], 150.0)
        self.assertEqual(info["status"], "matured")

    def test_same_seed_same_episode_and_another_seed_another(self):
        first = run_schedule(self.env, 7, {0: 6, 30: 8})
        again = run_schedule(self.env, 7, {0: 6, 30: 8})
        other = run_schedule(self.env, 8, {0: 6, 30: 8})
        self.assertEqual(first, again)
        self.assertNotEqual(first[0], other[0])

    def test_observation_is_named_table1(self):
        obs, info = self.env.reset(seed=0)
        names = self.env.observation_names
        self.assertEqual(len(obs), len(names))
        self.assertEqual(names[:5], ["cumsumfert", "dap", "istage", "pltpop", "rain"])
        self.assertEqual(names[-4:], ["tmax", "tmin", "vstage", "xlai"])
        self.assertEqual(info["seed"], 0)

    def test_bad_action_is_refused_and_the_episode_goes_on(self):
        self.env.reset(seed=1)
        with self.assertRaisesRegex(cropcrl_gym.CropcrlError, r"Discrete\(21\)"):
            self.env.step(21)
        _, _, _, _, info = self.env.step(0)
        self.assertEqual(info["steps"], 1)

    def test_a_dead_server_is_an_error_and_close_still_works(self):
        self.env.reset(seed=0)
        self.env._server.kill()
        with self.assertRaisesRegex(cropcrl_gym.CropcrlError, "exited with status"):
            self.env.step(0)
        self.env.close()
        self.env.close()

    def test_bad_option_reports_the_server_message(self):
        with self.assertRaisesRegex(cropcrl_gym.CropcrlError, r"scenario item \"q-3\""):
            cropcrl_gym.CropcrlEnv(cropcrl=CROPCRL, scenario="q-3")

    def test_continuous_history_and_full_info(self):
        env = cropcrl_gym.CropcrlEnv(
            cropcrl=CROPCRL, actions="continuous", history=3, info="full", observation="xlai"
        )
        try:
            obs, _ = env.reset(seed=2)
            self.assertEqual(env.observation_names, ["xlai@t-2", "xlai@t-1", "xlai"])
            self.assertEqual(list(obs), [0.0, 0.0, 0.0])
            _, _, _, _, info = env.step([35.5])
            self.assertEqual(info["n_applied_kg_ha"], 35.5)
            self.assertIn("sw", info["state"])
        finally:
            env.close()


@unittest.skipUnless(HAVE_GYMNASIUM, "gymnasium is not installed")
class GymnasiumTest(unittest.TestCase):
    def test_passes_gymnasiums_env_checker(self):
        from gymnasium.utils.env_checker import check_env

        env = cropcrl_gym.CropcrlEnv(cropcrl=CROPCRL)
        try:
            check_env(env, skip_render_check=True)
        finally:
            env.close()

    def test_make_and_spaces(self):
        import gymnasium

        env = gymnasium.make(cropcrl_gym.ENV_ID, cropcrl=CROPCRL, scenario="t+2")
        try:
            self.assertEqual(env.action_space, gymnasium.spaces.Discrete(21))
            obs, _ = env.reset(seed=5)
            self.assertEqual(obs.dtype.name, "float32")
            self.assertTrue(env.observation_space.contains(obs))
            total = 0.0
            done = False
            while not done:
                obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
                total += reward
                done = terminated or truncated
            self.assertTrue(env.observation_space.contains(obs))
        finally:
            env.close()


    def test_gymnasium_vector_env_runs_the_single_env_episodes(self):
        from gymnasium.vector import SyncVectorEnv

        envs = SyncVectorEnv([lambda: cropcrl_gym.CropcrlEnv(cropcrl=CROPCRL)] * 2)
        try:
            obs, _ = envs.reset(seed=[4, 9])
            self.assertEqual(obs.shape, (2, len(envs.single_observation_space.low)))
            totals, ended = [0.0, 0.0], [False, False]
            while not all(ended):
                _, rewards, terminated, truncated, _ = envs.step([3, 0])
                for i in range(2):
                    if not ended[i]:
                        totals[i] += rewards[i]
                        ended[i] = bool(terminated[i] or truncated[i])
        finally:
            envs.close()
        for i, (seed, action) in enumerate([(4, 3), (9, 0)]):
            env = cropcrl_gym.CropcrlEnv(cropcrl=CROPCRL)
            try:
                total, _ = run_schedule(env, seed, {k: action for k in range(400)})
            finally:
                env.close()
            self.assertAlmostEqual(totals[i], total, places=6)

    def test_vector_env_runs_the_episodes_of_single_envs(self):
        actions = [15, 0, 3]
        envs = cropcrl_gym.CropcrlVectorEnv(3, cropcrl=CROPCRL)
        try:
            self.assertEqual(envs.action_space.shape, (3,))
            obs, infos = envs.reset(seed=5)
            self.assertEqual(obs.shape, (3, len(envs.observation_names)))
            seeds = [int(s) for s in infos["seed"]]
            self.assertEqual(len(set(seeds)), 3)
            totals, finals = [0.0] * 3, [None] * 3
            while any(f is None for f in finals):
                obs, rewards, terminated, truncated, infos = envs.step(actions)
                for i in range(3):
                    if finals[i] is None:
                        totals[i] += rewards[i]
                        if terminated[i] or truncated[i]:
                            self.assertTrue(infos["_final_obs"][i])
                            final_info = infos["final_info"]  # Gymnasium: dict of arrays
                            finals[i] = {k: final_info[k][i] for k in ("yield_kg_ha", "seed")}
                            # already the next episode's first day
                            self.assertEqual(infos["steps"][i], 0)
                            self.assertTrue(envs.single_observation_space.contains(obs[i]))
        finally:
            envs.close()
        for i, seed in enumerate(seeds):
            env = cropcrl_gym.CropcrlEnv(cropcrl=CROPCRL)
            try:
                total, info = run_schedule(env, seed, {k: actions[i] for k in range(400)})
            finally:
                env.close()
            self.assertAlmostEqual(totals[i], total, places=6)
            self.assertEqual(finals[i]["yield_kg_ha"], info["yield_kg_ha"])
            self.assertEqual(finals[i]["seed"], seed)


if __name__ == "__main__":
    unittest.main(verbosity=2)
