import csv
import json
import math
import sys
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir

from hmrl.cli import run_config
from hmrl.config import ConfigError, from_dict
from hmrl.training import RunConfig, train
from hmrl.training.checkpoint import load_checkpoint
from hmrl.training.policy import load_actor

CONF = Path(__file__).resolve().parents[1] / "conf"
TINY = ["train=smoke", "model=small", "algo.init_random_frames=80", "algo.batch_size=16",
        "model.actor_widths=[32,32]", "model.critic_widths=[32,32]", "logger.progress_bar=false",
        "algo.buffer_size=10000"]


def compose_run(*overrides) -> RunConfig:
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return run_config(compose(config_name="config", overrides=list(overrides)))


def test_tiny_run_checkpoints_and_resumes(tmp_path):
    cfg = compose_run(*TINY)
    summary = train(cfg, tmp_path)
    assert summary["frames"] == 400 and summary["updates"] > 0
    ckpt = load_checkpoint(tmp_path / "checkpoints" / "last.pt")
    assert ckpt["counters"]["frames"] == 400
    assert set(ckpt) >= {"learner", "policy", "env", "carrier", "counters", "rng", "config"}
    sigma_before = float(ckpt["learner"]["noise"]["sigma"])
    with pytest.raises(FileExistsError, match="resume=true"):
        train(cfg, tmp_path)
    longer = compose_run(*TINY, "train.total_frames=600", "resume=true")
    summary = train(longer, tmp_path)
    assert summary["frames"] == 600
    ckpt = load_checkpoint(tmp_path / "checkpoints" / "last.pt")
    assert ckpt["counters"]["frames"] == 600
    learner = ckpt["learner"]
    assert learner["td3"]["updates"] > 0 and float(learner["noise"]["sigma"]) < sigma_before
    frames = [int(r["frames"]) for r in csv.DictReader(open(tmp_path / "metrics.csv"))]
    assert frames == sorted(frames) and frames[-1] == 600 and len(set(frames)) == len(frames)
    # the saved actor is loadable and deterministic
    actor = load_actor(tmp_path / "actor.pt")
    td = {"observation": torch.rand(3, 24)}
    from tensordict import TensorDict

    a = actor(TensorDict(td, [3]))["action"]
    b = load_actor(tmp_path / "checkpoints" / "last.pt")(TensorDict(td, [3]))["action"]
    torch.testing.assert_close(a, b)
    assert json.loads((tmp_path / "config.json").read_text())["name"] == "basic_drl"


def test_resume_without_checkpoint_fails(tmp_path):
    with pytest.raises(FileNotFoundError, match="no checkpoint"):
        train(compose_run(*TINY, "resume=true"), tmp_path)


EXPERIMENTS = sorted(p.stem for p in (CONF / "experiment").glob("*.yaml"))
PAPER_SYSTEMS = ["basic_drl", "hmcdm", "ltp_drl", "hmdrl", "human_only"]


@pytest.mark.parametrize("experiment", PAPER_SYSTEMS)
def test_the_paper_systems_compose(experiment):
    cfg = compose_run(f"experiment={experiment}")
    assert cfg.name == experiment


@pytest.mark.slow  # ~10 s of Hydra composition over ~30 files: `make test-slow` (and CI)
@pytest.mark.parametrize("experiment", sorted(set(EXPERIMENTS) - set(PAPER_SYSTEMS)))
def test_every_experiment_composes(experiment):
    cfg = compose_run(f"experiment={experiment}")
    assert cfg.name == experiment


# env: tests/test_configs.py composes and builds every env option
@pytest.mark.parametrize("group", ["model", "train", "eval", "logger", "algo", "fusion", "human",
                                   "ltp"])
def test_every_group_option_composes(group):
    options = sorted(p.stem for p in (CONF / group).glob("*.yaml"))
    assert options
    for option in options:
        extra = ["human=expert"] if group == "fusion" and option != "none" else []
        if group == "human" and option == "ltp_guide":
            extra = ["ltp=paper"]
        if group == "algo" and option == "pvp":
            extra = ["fusion=takeover", "human=expert"]
        if group == "human" and option == "replay":
            extra = ["human.replay_file=session.jsonl"]
        compose_run(f"{group}={option}", *extra)


@pytest.mark.parametrize("override, match", [
    ("algo.tau=0", "tau"),
    ("algo.loss_function=huber", "loss_function"),
    ("model.critic_mode=frozen", "critic_mode"),
    ("+algo.learning_rate=0.1", "learning_rate"),
    ("train.frames_per_batch=250", "multiple"),
    ("fusion=hmcdm", "fusion"),
    ("human=ltp_guide", "ltp=paper"),
    ("ltp=paper ltp.w1=-1", "w1"),
    ("ltp=paper ltp.top_k=500", "top_k"),
])
def test_invalid_overrides_fail_clearly(override, match):
    with pytest.raises(ConfigError, match=match):
        compose_run(*override.split())


def test_run_config_defaults_match_dataclass():
    cfg = compose_run()
    assert cfg.algo == from_dict(type(cfg.algo), {})
    assert cfg.env == from_dict(type(cfg.env), {})


def test_tiny_hmcdm_run_logs_takeover_and_stores_fused_actions(tmp_path):
    cfg = compose_run(*TINY, "experiment=hmcdm", "human=oracle",
                      "human.simulated.bout_probability=0.2", "algo.imitation_weight=0.4")
    summary = train(cfg, tmp_path)
    assert summary["frames"] == 400
    rows = list(csv.DictReader(open(tmp_path / "metrics.csv")))
    # the imitation term (algo.imitation_weight) ran on the sampled human rows
    assert any(r["loss_imitation"] not in ("", "nan") and float(r["loss_imitation"]) >= 0
               for r in rows)
    takeover = [float(r["takeover_rate"]) for r in rows]
    assert all(0.0 <= t <= 1.0 for t in takeover) and max(takeover) > 0.0
    assert all(float(r["w_m"]) == pytest.approx(0.5) for r in rows)
    # the run's counters of human steps add up the windows' takeover rates
    counters = load_checkpoint(tmp_path / "checkpoints" / "last.pt")["counters"]
    frames = [0, *(int(r["frames"]) for r in rows)]
    human = sum(t * (b - a) for t, a, b in zip(takeover, frames[:-1], frames[1:], strict=True))
    assert counters["operator_steps"] == 400 and counters["human_steps"] == round(human) > 0


def test_training_costs_are_counted_from_the_env_flags():
    from tensordict import TensorDict

    from hmrl.training.loop import count_training_costs

    # 2 robots x 3 steps: robot 0 collides at its last step, robot 1 succeeds at step 1;
    # a collision flag on a step that is not done (never written by the env) is not counted
    done = torch.tensor([[False, False, True], [True, False, False]])[..., None]
    collision = torch.tensor([[False, True, True], [False, False, False]])[..., None]
    data = TensorDict({"next": {"done": done, "info": {"collision": collision}}}, [2, 3])
    counters = {"collisions": 1, "human_steps": 0, "operator_steps": 0}
    count_training_costs(counters, data)
    assert counters == {"collisions": 2, "human_steps": 0, "operator_steps": 0}
    data["human", "active"] = torch.tensor([[True, True, False], [False, False, True]])[..., None]
    count_training_costs(counters, data)
    assert counters == {"collisions": 3, "human_steps": 3, "operator_steps": 6}


def test_model_100ep_stops_after_its_episodes(tmp_path):
    cfg = compose_run(*TINY, "experiment=model_100ep", "train.max_episodes=6",
                      "train.total_frames=4000", "human=oracle", "train.torch_threads=1",
                      "env.termination.max_steps=60")
    summary = train(cfg, tmp_path)
    assert 6 <= summary["episodes"] and summary["frames"] < 4000


def test_human_only_evaluation_uses_the_operator():
    from hmrl.evaluation import evaluate
    from hmrl.policies import ConstantPolicy

    cfg = compose_run("experiment=human_only", "human=oracle")
    result = evaluate(ConstantPolicy((-1.0, 0.0)), cfg.env, epochs=1, episodes_per_epoch=4,
                      num_robots=4, fusion=cfg.fusion, human=cfg.human)
    assert result.summary["takeover_rate"] == 1.0
    # a machine that never moves, overridden by the operator: the robots go places
    assert all(ep["path_length"] > 1.0 for ep in result.episodes)
    # the human's steps and effort per episode: every step, a stick that moves
    assert all(ep["human_steps"] == ep["steps"] and 0 < ep["human_effort"] <= 1
               for ep in result.episodes)
    assert 0 < result.summary["human_effort"] <= 1


def test_console_scripts_train_and_evaluate(tmp_path, monkeypatch, capsys):
    """The installed ``hmrl-train`` script in a subprocess (the console script is what is under
    test; a fresh process also shows that importing hmrl prints no pybullet build banner),
    then ``hmrl-eval``'s entry point in-process on what it wrote."""
    import subprocess

    from hmrl.cli import eval_main

    bin_dir = Path(sys.executable).parent
    run_dir = tmp_path / "run"
    env = {"RL_WARNINGS": "0", "PATH": str(bin_dir)}
    out = subprocess.run([str(bin_dir / "hmrl-train"), *TINY, f"hydra.run.dir={run_dir}"],
                         capture_output=True, text=True, env=env, timeout=120, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-2000:]
    assert json.loads(out.stdout.strip().splitlines()[-1])["frames"] == 400
    assert "pybullet build time" not in out.stdout + out.stderr
    monkeypatch.setattr(sys, "argv", [
        "hmrl-eval", f"eval.checkpoint={run_dir}/actor.pt", "eval.epochs=1",
        "eval.episodes_per_epoch=3", "eval.num_robots=3", f"eval.out_dir={tmp_path / 'eval'}",
        "logger.progress_bar=false", f"hydra.run.dir={tmp_path / 'hydra'}"])
    eval_main()
    printed = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    summary = json.loads((tmp_path / "eval" / "summary.json").read_text())
    assert summary["episodes"] == 3 and printed["episodes"] == 3



def test_an_invalid_config_is_one_line_naming_the_option(tmp_path, monkeypatch, capsys):
    from hmrl.cli import train_main

    monkeypatch.setattr(sys, "argv", ["hmrl-train", "algo.tau=2",
                                      f"hydra.run.dir={tmp_path / 'bad'}"])
    with pytest.raises(SystemExit) as exit_info:
        train_main()
    assert exit_info.value.code == 2
    message = capsys.readouterr().err.strip()
    assert "algo.tau" in message and "\n" not in message


def test_runtime_user_errors_are_one_line_with_exit_code_2(tmp_path, monkeypatch, capsys):
    from hmrl.cli import eval_main, train_main

    monkeypatch.delenv("HYDRA_FULL_ERROR", raising=False)
    cases = [
        (train_main, ["resume=true", f"hydra.run.dir={tmp_path / 'none'}"], "no checkpoint"),
        (eval_main, [f"eval.checkpoint={tmp_path / 'missing.pt'}",
                     f"hydra.run.dir={tmp_path / 'e'}"], "no policy file"),
        (eval_main, ["env.scenario.map_file=/nonexistent/map.yaml", "eval.scripted=gap_follower",
                     f"hydra.run.dir={tmp_path / 'm'}"], "map file not found"),
    ]
    for main, argv, expected in cases:
        monkeypatch.setattr(sys, "argv", ["hmrl", *argv])
        with pytest.raises(SystemExit) as exit_info:
            main()
        err = capsys.readouterr().err.strip().splitlines()
        assert exit_info.value.code == 2 and len(err) == 1 and expected in err[0], err


def test_training_on_the_mixed_suite_logs_success_per_family(tmp_path):
    train(compose_run(*TINY, "env=mixed", "env.termination.max_steps=30",
                      "train.log_every_frames=200"), tmp_path)
    rows = list(csv.DictReader(open(tmp_path / "metrics.csv", newline="")))
    families = ["clutter", "cul_de_sac", "maze", "office", "procedural", "rooms"]
    assert [k for k in rows[0] if k.startswith("success_rate/")] == [
        f"success_rate/{f}" for f in families]
    logged = {k for r in rows for k, v in r.items() if k.startswith("success_rate/") and v}
    assert len(logged) >= 3  # 30-step episodes of 4 robots: most families come up
    assert "success_rate/procedural" in logged  # the procedural arena is tagged too
    values = [float(v) for r in rows for k, v in r.items() if k in logged and v]
    assert all(0.0 <= v <= 1.0 for v in values)


def test_a_run_that_would_never_update_is_refused(tmp_path):
    with pytest.raises(ConfigError, match="init_random_frames"):
        train(compose_run("train=smoke"), tmp_path)  # 5000 random frames > 400 frames


def test_human_replay_is_a_group_option():
    cfg = compose_run("human=replay", "human.replay_file=session.jsonl")
    assert cfg.human.operator == "replay" and cfg.human.replay_file == "session.jsonl"
    with pytest.raises(ConfigError, match="replay_file"):
        compose_run("human=replay")


EVALS = [*TINY, "train.eval_every_frames=160", "train.eval_episodes=2",
         "env.termination.max_steps=40", "train.eval_seed=7"]


def _evals(run_dir):
    return list(csv.DictReader(open(run_dir / "evals.csv", newline="")))


def test_periodic_evaluation_at_its_frames_also_after_a_resume(tmp_path):
    whole, split = tmp_path / "whole", tmp_path / "split"
    every = ["train.eval_every_frames=80"]
    train(compose_run(*EVALS, *every, "train.total_frames=240"), whole)
    train(compose_run(*EVALS, *every, "train.total_frames=120"), split)
    train(compose_run(*EVALS, *every, "train.total_frames=240", "resume=true"), split)
    rows, ref = _evals(split), _evals(whole)
    # due at the first batch (40 frames), then every 80 frames; the cadence survives a resume
    assert [int(r["frames"]) for r in rows] == [int(r["frames"]) for r in ref] == [40, 120, 200]
    assert [r["success_rate"] for r in rows] == [r["success_rate"] for r in ref]
    assert all(int(r["episodes"]) == 2 for r in rows)
    train_s = [float(r["train_s"]) for r in rows]
    assert train_s == sorted(train_s) and train_s[0] >= 0 and float(rows[-1]["eval_s"]) > 0
    counters = load_checkpoint(split / "checkpoints" / "last.pt")["counters"]
    # the training clock excludes the evaluations' time
    assert counters["eval_s"] == pytest.approx(float(rows[-1]["eval_s"]), abs=0.01)
    assert float(rows[-1]["train_s"]) <= counters["wall_s"] - counters["eval_s"] + 0.01


def test_training_stops_at_the_first_evaluation_reaching_its_target(tmp_path, capsys):
    # a goal radius that every start lies within: every evaluation episode succeeds
    summary = train(compose_run(*EVALS, "env.termination.goal_radius=40",
                                "train.stop_at_eval_success=0.9"), tmp_path)
    assert summary["frames"] == 40
    assert [float(r["success_rate"]) for r in _evals(tmp_path)] == [1.0]
    assert "evaluation success 1.00 >= 0.9" in capsys.readouterr().out


def test_ltp_drl_train_continues_a_policy_and_stores_the_ltp_goal(tmp_path):
    """Algorithm 2: starts from a trained actor (frozen here for the whole run, so the final
    actor is the given one), and the transitions it stores see the LTP in force as the goal."""
    from torchrl.collectors import Collector

    from hmrl.geometry import goal_polar
    from hmrl.training.loop import _Run

    source = tmp_path / "hmcdm"
    train(compose_run(*TINY), source)
    run_args = [*TINY, "experiment=ltp_drl_train", f"train.init_from={source / 'actor.pt'}",
                "train.total_frames=200", "train.actor_freeze_frames=1000",
                "train.eval_episodes=0", "train.torch_threads=1"]
    summary = train(compose_run(*run_args), tmp_path / "continued")
    assert summary["updates"] > 0
    before = load_checkpoint(source / "actor.pt")["actor"]
    after = load_checkpoint(tmp_path / "continued" / "actor.pt")["actor"]
    assert all(torch.equal(before[k], after[k]) for k in before)

    run = _Run(compose_run(*run_args), tmp_path / "wiring")
    collector = Collector(run.stack.env, run.policy, frames_per_batch=80, total_frames=80)
    data = next(iter(collector))
    collector.shutdown()
    assert data["ltp", "engaged"].any()  # some steps drove to an LTP, not to the goal
    torch.testing.assert_close(data["observation"][..., 20:22],
                               goal_polar(data["pose"], data["ltp", "selected"]))
    run.learner.observe(data)
    stored = run.learner.buffer[:]
    torch.testing.assert_close(stored["observation"], data.reshape(-1)["observation"])


def test_init_from_refuses_a_policy_of_other_widths(tmp_path):
    source = tmp_path / "src"
    train(compose_run(*TINY), source)
    cfg = compose_run(*TINY, f"train.init_from={source / 'actor.pt'}",
                      "model.actor_widths=[16,16]")
    with pytest.raises(ValueError, match="actor_widths"):
        train(cfg, tmp_path / "dst")


def test_evaluation_at_listed_budgets_survives_a_resume_and_collisions_add_up(tmp_path):
    at = [*EVALS, "train.eval_every_frames=0", "train.eval_at_frames=[100,250]"]
    train(compose_run(*at, "train.total_frames=200"), tmp_path)
    train(compose_run(*at, "train.total_frames=400", "resume=true"), tmp_path)
    # the first batches past 100 and 250 frames (40 frames each)
    assert [int(r["frames"]) for r in _evals(tmp_path)] == [120, 280]
    rows = list(csv.DictReader(open(tmp_path / "metrics.csv", newline="")))
    collisions, before = 0, 0
    for r in rows:  # each window's collision share of its episodes, from the env's flags
        collisions += round(float(r["collision_rate"]) * (int(r["episodes"]) - before))
        before = int(r["episodes"])
        assert int(r["training_collisions"]) == collisions
    assert collisions > 0
    evals = _evals(tmp_path)  # the learning curve of cost: collisions so far at each budget
    counted = [int(r["training_collisions"]) for r in evals]
    assert counted == sorted(counted) and counted[-1] <= collisions
    assert all(r["human_steps"] == "0" and r["takeover_share"] == "" for r in evals)
    # each point of the curve keeps its actor; the 120-frame one was not the final one
    kept = sorted(p.name for p in (tmp_path / "actors").iterdir())
    assert kept == ["actor_120.pt", "actor_280.pt"]
    early = load_checkpoint(tmp_path / "actors" / "actor_120.pt")
    final = load_checkpoint(tmp_path / "actor.pt")
    assert early["frames"] == 120 and final["frames"] == 400
    assert any(not torch.equal(early["actor"][k], final["actor"][k]) for k in final["actor"])
    from hmrl.training.policy import load_actor

    actor = load_actor(tmp_path / "actors" / "actor_120.pt")  # what eval.checkpoint= loads
    assert all(torch.equal(v, early["actor"][k]) for k, v in actor.state_dict().items())


def test_eval_at_frames_must_increase():
    with pytest.raises(ConfigError, match="eval_at_frames"):
        compose_run(*TINY, "train.eval_at_frames=[300,100]")


def test_actor_average_decay_is_per_actor_update():
    from hmrl.training.config import AlgoConfig

    # 1000 frames at 4 updates a frame, the actor every 2nd: 2000 actor updates
    algo = AlgoConfig(actor_average_frames=1000, utd_ratio=4.0, policy_delay=2)
    assert algo.actor_average_decay() == pytest.approx(math.exp(-1 / 2000))
    with pytest.raises(ValueError, match="not averaged"):
        AlgoConfig().actor_average_decay()
    for bad in (-1, True, 2.5):
        with pytest.raises(ValueError, match="actor_average_frames"):
            AlgoConfig(actor_average_frames=bad)


def test_the_averaged_actor_is_the_moving_average_of_the_trained_one():
    from tensordict import TensorDict
    from torchrl.data import Bounded

    from hmrl.training.config import AlgoConfig, ModelConfig
    from hmrl.training.learner import Learner

    algo = AlgoConfig(actor_average_frames=2, utd_ratio=1.0, policy_delay=1, batch_size=8,
                      init_random_frames=0, buffer_size=100)
    spec = Bounded(-1.0, 1.0, shape=(2,))
    learner = Learner(spec, 24, ModelConfig(actor_widths=(8, 8), critic_widths=(8, 8)), algo)
    assert learner.deployed_actor is learner.actor  # nothing averaged yet
    gen = torch.Generator().manual_seed(0)
    batch = TensorDict({
        "observation": torch.rand(16, 24, generator=gen),
        "action": torch.rand(16, 2, generator=gen) * 2 - 1,
        ("next", "observation"): torch.rand(16, 24, generator=gen),
        ("next", "reward"): torch.rand(16, 1, generator=gen),
        ("next", "done"): torch.zeros(16, 1, dtype=torch.bool),
        ("next", "terminated"): torch.zeros(16, 1, dtype=torch.bool)}, [16])
    learner.observe(batch)
    decay = math.exp(-1 / 2)  # 2 frames x 1 actor update a frame
    expected = None
    for _ in range(3):
        learner.update()
        now = {k: v.detach().clone() for k, v in learner.actor.state_dict().items()}
        expected = now if expected is None else {
            k: decay * expected[k] + (1 - decay) * now[k] for k in now}
    deployed = learner.deployed_actor
    assert deployed is not learner.actor
    for k, v in deployed.state_dict().items():
        torch.testing.assert_close(v, expected[k])
    assert any(not torch.equal(v, learner.actor.state_dict()[k])
               for k, v in deployed.state_dict().items())
    # the average survives a state_dict round trip
    other = Learner(spec, 24, ModelConfig(actor_widths=(8, 8), critic_widths=(8, 8)), algo)
    other.load_state_dict(learner.state_dict())
    for k, v in other.deployed_actor.state_dict().items():
        torch.testing.assert_close(v, expected[k])
    # a learner that averages refuses a state without an average, naming the option
    state = learner.state_dict()
    del state["actor_average"]
    with pytest.raises(KeyError, match="actor_average_frames"):
        other.load_state_dict(state)


def test_an_averaged_run_deploys_the_average_and_trains_as_without_it(tmp_path):
    every = ["train.eval_every_frames=80", "train.total_frames=200"]
    averaged = [*EVALS, *every, "algo.actor_average_frames=40"]
    train(compose_run(*EVALS, *every), tmp_path / "plain")
    train(compose_run(*averaged), tmp_path / "avg")
    plain = load_checkpoint(tmp_path / "plain" / "checkpoints" / "last.pt")["learner"]
    avg = load_checkpoint(tmp_path / "avg" / "checkpoints" / "last.pt")["learner"]
    # the extra evaluation of the trained actor leaves training as it was
    for k, v in plain["td3"]["loss"].items():
        assert torch.equal(v, avg["td3"]["loss"][k]), k
    online = list(csv.DictReader(open(tmp_path / "avg" / "evals_online.csv", newline="")))
    assert [r["frames"] for r in online] == [r["frames"] for r in _evals(tmp_path / "avg")] \
        == [r["frames"] for r in _evals(tmp_path / "plain")] == ["40", "120", "200"]
    assert [r["success_rate"] for r in online] == \
        [r["success_rate"] for r in _evals(tmp_path / "plain")]
    # actor.pt holds the average, not the trained actor
    deployed = load_checkpoint(tmp_path / "avg" / "actor.pt")["actor"]
    average = {k.removeprefix("module."): v for k, v in avg["actor_average"].items()
               if k.startswith("module.")}
    trained = load_checkpoint(tmp_path / "plain" / "actor.pt")["actor"]
    assert all(torch.equal(v, average[k]) for k, v in deployed.items())
    assert any(not torch.equal(v, trained[k]) for k, v in deployed.items())
    # a resumed run goes on with its average: every actor update of both parts counted
    train(compose_run(*averaged, "train.total_frames=120"), tmp_path / "split")
    train(compose_run(*averaged, "resume=true"), tmp_path / "split")
    split = load_checkpoint(tmp_path / "split" / "checkpoints" / "last.pt")["learner"]
    assert int(split["actor_average"]["n_averaged"]) == split["td3"]["updates"] // 2 > 0
    assert len(list(csv.DictReader(open(tmp_path / "split" / "evals_online.csv")))) == 3
