"""Tests of the installed ``cropcrl`` package (``pip install ./python``): the in-process envs.

Run by ``cargo test`` (crates/cropcrl/tests/python_package.rs, with ``CROPCRL`` set to the
built executable, used for ``cropcrl simulate`` references), or alone from the repository root:
``CROPCRL=target/release/cropcrl python3 -m pytest python/tests``. Without the package these
tests skip, unless ``CROPCRL_REQUIRE_PYTHON_PACKAGE=1``.
"""

import json
import os
import subprocess
import sys

import pytest

if os.environ.get("CROPCRL_REQUIRE_PYTHON_PACKAGE") == "1":
    import cropcrl
else:
    cropcrl = pytest.importorskip("cropcrl", reason="the cropcrl package is not installed")

import gymnasium  # noqa: E402 (a dependency of the package)
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import cropcrl_gym  # noqa: E402 (the JSON-lines adapter, as a reference)

CROPCRL = os.environ.get("CROPCRL")
needs_cli = pytest.mark.skipif(CROPCRL is None, reason="CROPCRL (the cropcrl executable) unset")


def simulate(policy, seed, *extra):
    """`cropcrl simulate` of one episode, as its JSON report's episode."""
    out = subprocess.run(
        [CROPCRL, "simulate", "--policy", policy, "--seed", str(seed), "--episodes", "1",
         "--actions", "discrete", "--format", "json", "--quiet", *extra],
        check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(out)["episodes"][0]


def run_schedule(env, seed, doses_by_step):
    """Total reward, last info and step count of an episode applying doses_by_step[k] on
    step k (else 0)."""
    env.reset(seed=seed)
    total, step, done, info = 0.0, 0, False, None
    while not done:
        _, reward, terminated, truncated, info = env.step(doses_by_step.get(step, 0))
        total += reward
        step += 1
        done = terminated or truncated
    return total, info, step


def trajectory(env, seed, action_of_step):
    """Every (obs, reward, terminated, truncated, info) of one episode."""
    obs, info = env.reset(seed=seed)
    steps = [(obs, None, False, False, info)]
    k = 0
    while not (steps[-1][2] or steps[-1][3]):
        steps.append(env.step(action_of_step(k)))
        k += 1
    return steps


@pytest.fixture
def env():
    env = cropcrl.FertilizationEnv()
    yield env
    env.close()


# --- episodes: the ones `cropcrl simulate` and the env-server run -------------------------


@needs_cli
def test_farmer_episode_is_the_one_cropcrl_simulate_runs(env):
    total, info, _ = run_schedule(env, 3, {0: 15})  # farmer:150 = action 15 at planting
    reference = simulate("farmer:150", 3)
    assert total == pytest.approx(reference["reward"], rel=1e-9)
    assert info["yield_kg_ha"] == pytest.approx(reference["yield_kg_ha"], abs=0.05)
    assert info["n_applied_kg_ha"] == 150.0
    assert info["status"] == "matured"


@needs_cli
@pytest.mark.parametrize("options", [{}, {"history": 3, "normalize": True, "scenario": "t+2"},
                                     {"actions": "continuous", "info": "full",
                                      "observation": "table1,sw"}])
def test_every_step_is_the_env_servers(options):
    native = cropcrl.FertilizationEnv(**options)
    server = cropcrl_gym.CropcrlEnv(cropcrl=CROPCRL, **options)
    try:
        assert native.observation_space == server.observation_space
        assert native.action_space == server.action_space
        assert native.observation_names == server.observation_names
        continuous = options.get("actions") == "continuous"
        dose = (lambda k: [12.5] if k % 20 == 0 else [0.0]) if continuous else (lambda k: k % 4)
        ours, theirs = trajectory(native, 11, dose), trajectory(server, 11, dose)
        assert len(ours) == len(theirs) > 100
        for (o1, r1, te1, tr1, i1), (o2, r2, te2, tr2, i2) in zip(ours, theirs):
            assert o1.dtype == np.float32 and np.array_equal(o1, o2)
            assert (r1, te1, tr1) == (r2, te2, tr2)
            assert i1 == i2
    finally:
        native.close()
        server.close()


@pytest.mark.parametrize("options", [{"actions": "all"},
                                     {"actions": "all", "action_space": "continuous"},
                                     {"actions": "irrigation", "irrigation_levels": "0:30:5"}])
def test_irrigation_modes_step_as_the_env_server_does(options):
    native = cropcrl.FertilizationEnv(**options)
    server = cropcrl_gym.CropcrlEnv(cropcrl=CROPCRL, **options)
    try:
        assert native.action_space == server.action_space
        space = native.action_space
        if isinstance(space, gymnasium.spaces.Box):
            assert space.shape == ((2,) if options["actions"] == "all" else (1,))
            act = (lambda k: np.array([30.0, 20.0]) if k % 25 == 0 else np.zeros(2))
        else:
            # all: k = n_index * 6 + irrigation_index (0..50 mm in 10 mm steps)
            assert space.n == (21 * 6 if options["actions"] == "all" else 7)
            act = (lambda k: 3 * 6 + 2 if k % 25 == 0 else 0) if options["actions"] == "all" \
                else (lambda k: 4 if k % 25 == 0 else 0)
        ours, theirs = trajectory(native, 5, act), trajectory(server, 5, act)
        assert len(ours) == len(theirs) > 100
        for (o1, r1, te1, tr1, i1), (o2, r2, te2, tr2, i2) in zip(ours, theirs):
            assert np.array_equal(o1, o2) and (r1, te1, tr1) == (r2, te2, tr2) and i1 == i2
        water = sum(step[4]["irrigation_today_mm"] for step in ours[1:])
        assert water > 0
        assert water == pytest.approx(ours[-1][4]["irrigation_mm"], rel=1e-12)
    finally:
        native.close()
        server.close()


def test_vector_env_takes_kg_and_mm_rows_in_the_continuous_all_mode():
    envs = cropcrl.VectorEnv(2, actions="all", action_space="continuous")
    try:
        assert envs.single_action_space.shape == (2,)
        envs.reset(seed=1)
        _, _, _, _, infos = envs.step(np.array([[40.0, 10.0], [0.0, 25.0]]))
        assert list(infos["n_today_kg_ha"]) == [40.0, 0.0]
        assert list(infos["irrigation_today_mm"]) == [10.0, 25.0]
        with pytest.raises(cropcrl.CropcrlError, match=r"shape \(2, 2\)"):
            envs.step(np.array([40.0, 10.0]))
        with pytest.raises(cropcrl.CropcrlError, match="0..=50"):
            envs.step(np.array([[0.0, 80.0], [0.0, 0.0]]))
    finally:
        envs.close()


SHARED_WEATHER = os.path.join(os.path.dirname(os.path.abspath(__file__)),
                              "../../../shared/data/dssat/Weather/IUAF9901.WTH")


@needs_cli
def test_dssat_backend_episode_is_the_one_cropcrl_simulate_runs():
    if not os.path.exists(SHARED_WEATHER):
        pytest.skip("no ../shared weather")
    options = {"backend": "dssat", "weather": SHARED_WEATHER, "fill_missing": True}
    try:
        env = cropcrl.FertilizationEnv(**options)
    except cropcrl.CropcrlError as error:
        if os.environ.get("CROPCRL_REQUIRE_DSSAT") == "1":
            raise
        pytest.skip(f"no DSSAT-CSM here: {error}")
    try:
        total, info, _ = run_schedule(env, 0, {0: 15})
    finally:
        env.close()
    reference = simulate("farmer:150", 0, "--backend", "dssat", "--weather", SHARED_WEATHER,
                         "--fill-missing")
    assert total == pytest.approx(reference["reward"], rel=1e-9)
    assert info["yield_kg_ha"] == pytest.approx(reference["yield_kg_ha"], abs=0.05)


@needs_cli
def test_each_vector_env_plays_the_episode_cropcrl_simulate_runs_for_its_seed():
    envs = cropcrl.VectorEnv(3)
    actions = np.array([15, 0, 15])
    try:
        _, infos = envs.reset(seed=21)
        seeds = [int(s) for s in infos["seed"]]
        assert seeds == [cropcrl.episode_seed(21, i, 0) for i in range(3)]
        totals, finals, step = np.zeros(3), [None] * 3, 0
        while any(f is None for f in finals):
            today = np.where(np.array([step == 0] * 3), actions, 0)
            _, rewards, terminated, truncated, infos = envs.step(today)
            step += 1
            for i in range(3):
                if finals[i] is None:
                    totals[i] += rewards[i]
                    if terminated[i] or truncated[i]:
                        finals[i] = infos["final_info"]["yield_kg_ha"][i]
    finally:
        envs.close()
    for i, seed in enumerate(seeds):
        reference = simulate("farmer:150" if actions[i] else "none", seed)
        assert totals[i] == pytest.approx(reference["reward"], rel=1e-9)
        assert finals[i] == pytest.approx(reference["yield_kg_ha"], abs=0.05)


def test_vector_envs_autoreset_in_the_same_step_into_their_next_seed():
    envs = cropcrl.VectorEnv(2, history=2)
    try:
        envs.reset(seed=4)
        for _ in range(400):
            obs, _, terminated, truncated, infos = envs.step(np.array([0, 3]))
            if "final_obs" in infos:
                break
        ended = np.flatnonzero(terminated | truncated)
        assert len(ended) > 0
        assert list(infos["_final_obs"]) == list(terminated | truncated)
        assert list(infos["_final_info"]) == list(terminated | truncated)
        for i in ended:
            single = cropcrl.FertilizationEnv(history=2)
            first, info = single.reset(seed=cropcrl.episode_seed(4, i, 1))
            assert np.array_equal(obs[i], first)  # already the next episode's first day
            assert infos["seed"][i] == info["seed"] and infos["steps"][i] == 0
            assert infos["final_info"]["status"][i] in ("matured", "truncated")
            assert infos["final_info"]["seed"][i] == cropcrl.episode_seed(4, i, 0)
            assert infos["final_obs"][i].shape == obs[i].shape
            single.close()
    finally:
        envs.close()


def test_vector_infos_are_the_single_envs_in_gymnasiums_layout():
    envs = cropcrl.VectorEnv(2)
    single = cropcrl.FertilizationEnv()
    try:
        envs.reset(seed=9)
        _, _, _, _, infos = envs.step(np.array([2, 2]))
        single.reset(seed=cropcrl.episode_seed(9, 1, 0))
        _, _, _, _, info = single.step(2)
        assert set(infos) == set(info) | {"_" + k for k in info}
        for key, value in info.items():
            assert infos[key][1] == value, key
            assert infos["_" + key].dtype == np.bool_ and infos["_" + key].all()
        assert infos["seed"].dtype == np.uint64 and infos["steps"].dtype == np.int64
        assert infos["yield_kg_ha"].dtype == np.float64 and infos["status"].dtype == object
    finally:
        envs.close()
        single.close()


def gymnasium_layout(infos, finals):
    """Gymnasium's own vector info layout (``VectorEnv._add_info``, as its vector envs build
    it) of the single envs' ``infos``, with ``finals``: env index -> (final observation, final
    info) of the envs whose episode ended."""
    layout = gymnasium.vector.VectorEnv()
    layout.num_envs = len(infos)
    out = {}
    for i, info in enumerate(infos):
        out = layout._add_info(out, dict(info, seed=np.uint64(info["seed"])), i)
    for i, (obs, info) in sorted(finals.items()):
        final = {"final_obs": obs, "final_info": dict(info, seed=np.uint64(info["seed"]))}
        out = layout._add_info(out, final, i)
    return out


def assert_same_layout(got, want, path="infos"):
    """Same keys in the same order, same dtypes, same values (None where Gymnasium has None)."""
    assert list(got) == list(want), path
    for key, value in want.items():
        where = f"{path}[{key!r}]"
        if isinstance(value, dict):
            assert_same_layout(got[key], value, where)
            continue
        assert got[key].dtype == value.dtype and got[key].shape == value.shape, where
        for g, w in zip(got[key], value):
            if isinstance(w, np.ndarray) or isinstance(g, np.ndarray):
                assert isinstance(g, np.ndarray) and g.dtype == w.dtype, where
                assert np.array_equal(g, w), where
            else:
                assert g == w and type(g) is type(w), where


def test_vector_infos_and_final_infos_are_gymnasiums_layout_of_the_single_envs():
    n, base = 4, 13
    envs = cropcrl.VectorEnv(n)
    singles = [cropcrl.FertilizationEnv() for _ in range(n)]
    try:
        _, infos = envs.reset(seed=base)
        current = [e.reset(seed=cropcrl.episode_seed(base, i, 0))[1] for i, e in enumerate(singles)]
        assert_same_layout(infos, gymnasium_layout(current, {}))
        episodes, ended = [1] * n, 0
        for step in range(330):
            actions = np.array([(step * (i + 1)) % 5 for i in range(n)])
            obs, _, terminated, truncated, infos = envs.step(actions)
            finals = {}
            for i, single in enumerate(singles):
                final_obs, _, term, trunc, current[i] = single.step(int(actions[i]))
                assert (term, trunc) == (terminated[i], truncated[i])
                if term or trunc:
                    finals[i] = (final_obs, current[i])
                    first, current[i] = single.reset(
                        seed=cropcrl.episode_seed(base, i, episodes[i]))
                    episodes[i] += 1
                    assert np.array_equal(obs[i], first)
            ended += len(finals)
            assert_same_layout(infos, gymnasium_layout(current, finals), f"step {step}")
        assert ended >= n, "every env finished a season"
    finally:
        envs.close()
        for single in singles:
            single.close()


def test_full_vector_infos_hold_each_envs_daily_state():
    envs = cropcrl.VectorEnv(2, info="full")
    try:
        _, infos = envs.reset(seed=0)
        assert infos["seed"].dtype == np.uint64
        assert infos["state"]["_sw"].all() and infos["state"]["xlai"].shape == (2,)
    finally:
        envs.close()


# --- Gymnasium: checker, make, make_vec, seeding ---------------------------------------------


@pytest.mark.parametrize("options", [{}, {"actions": "continuous", "history": 5},
                                     {"actions": "all", "action_space": "continuous"},
                                     {"actions": "irrigation"}])
def test_passes_gymnasiums_env_checker(options):
    from gymnasium.utils.env_checker import check_env

    env = cropcrl.FertilizationEnv(**options)
    try:
        check_env(env, skip_render_check=True)
    finally:
        env.close()


def test_make_runs_a_season_in_the_declared_spaces():
    env = gymnasium.make(cropcrl.ENV_ID, scenario="t+2", history=5)
    try:
        assert env.action_space == gymnasium.spaces.Discrete(21)
        assert env.observation_space.shape == (100,)
        obs, _ = env.reset(seed=5)
        env.action_space.seed(5)
        done = False
        while not done:
            assert env.observation_space.contains(obs)
            obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
            done = terminated or truncated
    finally:
        env.close()


def test_make_vec_gives_the_rust_vector_env_or_gymnasiums():
    native = gymnasium.make_vec(cropcrl.ENV_ID, num_envs=3, vectorization_mode="vector_entry_point",
                                history=2)
    sync = gymnasium.make_vec(cropcrl.ENV_ID, num_envs=2, vectorization_mode="sync")
    try:
        assert isinstance(native.unwrapped, cropcrl.VectorEnv)
        assert native.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.SAME_STEP
        obs, _ = native.reset(seed=1)
        assert obs.shape == (3, 40) and obs.dtype == np.float32
        assert native.action_space == gymnasium.spaces.MultiDiscrete([21] * 3)
        obs, rewards, terminated, truncated, _ = native.step(native.action_space.sample())
        assert rewards.dtype == np.float64 and terminated.dtype == np.bool_
        obs, _ = sync.reset(seed=1)
        assert obs.shape == (2, 20)
    finally:
        native.close()
        sync.close()


def test_seeds_give_their_episodes_and_none_draws_from_the_envs_generator(env):
    assert run_schedule(env, 7, {0: 6, 30: 8}) == run_schedule(env, 7, {0: 6, 30: 8})
    assert run_schedule(env, 7, {0: 6})[0] != run_schedule(env, 8, {0: 6})[0]
    other = cropcrl.FertilizationEnv()
    try:
        env.reset(seed=3)
        other.reset(seed=3)
        drawn = [env.reset()[1]["seed"] for _ in range(3)]
        assert drawn == [other.reset()[1]["seed"] for _ in range(3)]
        assert len(set(drawn)) == 3 and 3 not in drawn
    finally:
        other.close()


def test_vector_reset_seeds_every_env_from_one_base_seed():
    envs = cropcrl.VectorEnv(4)
    try:
        _, infos = envs.reset(seed=8)
        assert [int(s) for s in infos["seed"]] == [cropcrl.episode_seed(8, i, 0) for i in range(4)]
        again = envs.reset(seed=8)[0]
        assert np.array_equal(envs.reset(seed=8)[0], again)
        with pytest.raises(cropcrl.CropcrlError, match="one base seed"):
            envs.reset(seed=[1, 2, 3, 4])
    finally:
        envs.close()


def test_observation_at_dssats_precision_rounds_the_native_state():
    exact = cropcrl.FertilizationEnv(observation="sw,xlai")
    rounded = cropcrl.FertilizationEnv(observation="sw,xlai", observation_precision="dssat")
    for env in (exact, rounded):
        env.reset(seed=3)
    for _ in range(60):
        obs_exact = exact.step(0)[0].astype(np.float64)
        obs_rounded = rounded.step(0)[0].astype(np.float64)
    # soil water to 3 decimals (SoilWat.OUT), LAI to 2 (PlantGro.OUT), from the same state
    scale = 10.0 ** np.array([3] * (len(obs_exact) - 1) + [2])
    assert np.allclose(obs_rounded, np.floor(obs_exact * scale + 0.5) / scale, atol=1e-6)
    assert not np.allclose(obs_rounded, obs_exact, atol=1e-6)
    exact.close()
    rounded.close()


# --- refusals: Python exceptions with cropcrl's messages -------------------------------------


@pytest.mark.parametrize("options, message", [
    ({"histroy": 5}, r"unknown field `histroy`, expected one of .*`history`"),
    ({"history": 0}, r"--history must be at least 1"),
    ({"history": "five"}, r"option history: invalid type: string \"five\""),
    ({"scenario": "q-3"}, r"scenario item \"q-3\""),
    ({"weather": "no/such/IUAF9901.WTH"}, r"no/such/IUAF9901.WTH"),
    ({"wgen": True, "weather": "x.WTH"}, r"--weather cannot be used with --wgen"),
    ({"observation": "lai_of_mars"}, r"lai_of_mars"),
    ({"actions": "binary"}, r"unknown variant `binary`"),
    ({"observation_precision": "rounded"}, r"unknown variant `rounded`, expected .*`dssat`"),
    ({"start_date": "1999-02-30"}, r"option start_date: \"1999-02-30\" is not a date"),
    ({"population": object()}, r"give a string, number, boolean or path"),
])
def test_bad_options_raise_cropcrl_errors_with_the_rust_message(options, message):
    with pytest.raises(cropcrl.CropcrlError, match=message):
        cropcrl.FertilizationEnv(**options)
    with pytest.raises(cropcrl.CropcrlError, match=message):
        cropcrl.VectorEnv(2, **options)


@needs_cli
def test_bad_options_get_the_env_servers_message():
    for options in ({"history": 0}, {"scenario": "q-3"}, {"observation": "lai_of_mars"}):
        with pytest.raises(cropcrl_gym.CropcrlError) as server:
            cropcrl_gym.CropcrlEnv(cropcrl=CROPCRL, **options)
        with pytest.raises(cropcrl.CropcrlError) as native:
            cropcrl.FertilizationEnv(**options)
        assert str(native.value) in str(server.value)


def test_bad_actions_are_refused_and_the_episode_goes_on(env):
    env.reset(seed=1)
    for action, message in [(21, r"Discrete\(21\)"), (-1, r"action -1: .*Discrete\(21\)"),
                            (1.5, r"action 1.5: .*give an integer 0..=20"),
                            ("ten", r"action 'ten'"), ([1, 2], r"action \[1, 2\]")]:
        with pytest.raises(cropcrl.CropcrlError, match=message):
            env.step(action)
    _, _, _, _, info = env.step(np.array([3]))
    assert info["steps"] == 1 and info["n_today_kg_ha"] == 30.0
    continuous = cropcrl.FertilizationEnv(actions="continuous")
    continuous.reset(seed=1)
    with pytest.raises(cropcrl.CropcrlError, match=r"0..=200 kg N/ha"):
        continuous.step(np.array([250.0], dtype=np.float32))
    assert continuous.step(np.float32(35.5))[4]["n_applied_kg_ha"] == 35.5
    continuous.close()


def test_bad_vector_actions_are_refused_and_change_nothing():
    envs = cropcrl.VectorEnv(3)
    try:
        envs.reset(seed=0)
        for actions, message in [(np.array([1, 2]), r"2 actions for 3 envs"),
                                 (np.array([1, 2, 30]), r"env 2: .*Discrete\(21\)"),
                                 (np.array([0.0, 1.0, 2.0]), r"env 0: action 0: .*integer"),
                                 (np.array(["a", "b", "c"]), r"give a NumPy array of 3")]:
            with pytest.raises(cropcrl.CropcrlError, match=message):
                envs.step(actions)
        _, _, _, _, infos = envs.step(np.array([1, 2, 3]))
        assert list(infos["steps"]) == [1, 1, 1]
        assert list(infos["n_applied_kg_ha"]) == [10.0, 20.0, 30.0]
    finally:
        envs.close()


def test_reset_options_and_render_modes_are_refused(env):
    with pytest.raises(cropcrl.CropcrlError, match="no reset options"):
        env.reset(seed=0, options={"weather": "x"})
    with pytest.raises(cropcrl.CropcrlError, match="no render modes"):
        cropcrl.FertilizationEnv(render_mode="human")


# --- close and reset semantics ---------------------------------------------------------------


def test_step_before_reset_and_use_after_close_are_errors():
    env = cropcrl.FertilizationEnv()
    with pytest.raises(cropcrl.CropcrlError, match="reset"):
        env.step(0)
    env.reset(seed=0)
    env.close()
    with pytest.raises(cropcrl.CropcrlError, match="closed"):
        env.step(0)
    with pytest.raises(cropcrl.CropcrlError, match="closed"):
        env.reset(seed=0)
    env.close()  # twice is fine
    envs = cropcrl.VectorEnv(2)
    with pytest.raises(cropcrl.CropcrlError, match="reset"):
        envs.step(np.array([0, 0]))
    envs.close()
    with pytest.raises(cropcrl.CropcrlError, match="closed"):
        envs.reset(seed=0)
    envs.close()


def test_a_reset_in_mid_season_starts_the_season_again(env):
    first, _ = env.reset(seed=2)
    for _ in range(30):
        env.step(5)
    again, info = env.reset(seed=2)
    assert np.array_equal(first, again)
    assert info["steps"] == 0 and info["n_applied_kg_ha"] == 0.0


# --- Stable-Baselines3 conventions -------------------------------------------------------------


def test_sb3_core_reports_terminal_observations_and_truncation():
    from cropcrl.sb3 import VecEnvCore

    venv = VecEnvCore(2, max_days=40)  # seasons cut at 40 days: truncated, not terminated
    try:
        seeds = venv.seed(6)
        assert seeds == [cropcrl.episode_seed(6, i, 0) for i in range(2)]
        obs = venv.reset()
        assert obs.shape == (2, venv.observation_space.shape[0])
        for step in range(40):
            venv.step_async(np.array([[1], [0]]))
            obs, rewards, dones, infos = venv.step_wait()
            assert rewards.dtype == np.float32 and len(infos) == 2
            if step < 39:
                assert not dones.any() and infos == [{}, {}]
        assert dones.all()
        for i, info in enumerate(infos):
            assert info["TimeLimit.truncated"] is True
            assert info["status"] == "truncated" and info["steps"] == 40
            assert info["seed"] == seeds[i]
            assert info["terminal_observation"].shape == venv.observation_space.shape
            assert not np.array_equal(info["terminal_observation"], obs[i])
    finally:
        venv.close()


def test_sb3_vec_env_passes_sb3s_checks():
    pytest.importorskip("stable_baselines3", reason="Stable-Baselines3 is not installed")
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_checker import check_env
    from stable_baselines3.common.vec_env import VecCheckNan, VecMonitor

    import cropcrl.sb3

    single = cropcrl.FertilizationEnv()
    check_env(single)  # SB3's own checker on the single env
    single.close()
    venv = VecMonitor(VecCheckNan(cropcrl.sb3.VecEnv(4, history=2), raise_exception=True))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=0)
    model.learn(total_timesteps=4 * 64 * 2)
    venv.close()
