"""LTP failure classification (hmrl.ltp.diagnosis) and evaluation traces, on hand-built cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hmrl.evaluation import evaluate, read_traces
from hmrl.ltp import LTPConfig
from hmrl.ltp.diagnosis import classify_failure, segment_clearance, target_returns
from hmrl.policies import GapFollowerPolicy

from .conftest import exact_config, make_arena

# a wall: the box x in [1.9, 2.1], y in [-1, 1]
WALL = make_arena(boxes=[(2.0, 0.0, 0.1, 1.0, 0.0)], half=6.0)


def _trace(xs, target, engaged, stuck=None):
    xs = np.asarray(xs, float)
    pose = np.stack((xs, np.zeros_like(xs), np.zeros_like(xs)), -1)
    n = len(xs)
    return {"pose": pose, "target": np.tile(np.asarray(target, float), (n, 1)),
            "engaged": np.full(n, engaged), "stuck": np.zeros(n, bool) if stuck is None
            else np.asarray(stuck)}


def test_segment_clearance_is_the_closest_approach():
    # a segment along y = 1.5 passes 0.5 m above the wall's top face
    assert segment_clearance(WALL, (0.0, 1.5), (4.0, 1.5)) == pytest.approx(0.5, abs=1e-9)
    assert segment_clearance(WALL, (0.0, 0.0), (4.0, 0.0)) < 0  # through the wall


def test_collision_mechanisms():
    # robot drives along y = 0 into the wall at x = 1.9 - 0.35
    xs = np.linspace(0.0, 1.55, 12)
    # the target sits 0.2 m behind the wall face: not reachable safely
    assert classify_failure(WALL, _trace(xs, (1.7, 0.0), True), "collision") \
        == "target_at_obstacle"
    # a clear target beyond the wall: the straight line to it crosses the wall
    assert classify_failure(WALL, _trace(xs, (3.0, 0.0), True), "collision") \
        == "line_clips_obstacle"
    # a clear target with a clear line (to the side): the policy's own error
    assert classify_failure(WALL, _trace(xs, (0.0, 3.0), True), "collision") == "ltp_other"
    # no LTP drove in the last steps
    assert classify_failure(WALL, _trace(xs, (5.0, 0.0), False), "collision") == "goal_drove"


def test_timeout_mechanisms_and_target_returns():
    a, b, c = (0.0, 3.0), (3.0, 3.0), (0.0, -3.0)
    sequence = np.array([a] * 3 + [b] * 3 + [a] * 3 + [b] * 3 + [c] * 2, float)
    assert target_returns(sequence) == 2  # b -> a, a -> b: two returns; c is new
    trace = _trace(np.zeros(len(sequence)), a, True)
    trace["target"] = sequence
    assert classify_failure(WALL, trace, "timeout", oscillation_returns=2) \
        == "target_oscillation"
    assert classify_failure(WALL, trace, "timeout", oscillation_returns=3) == "too_slow"
    trace["stuck"][-1] = True
    assert classify_failure(WALL, trace, "timeout", oscillation_returns=3) == "trapped"
    with pytest.raises(ValueError, match="collision or timeout"):
        classify_failure(WALL, trace, "success")


def test_evaluation_traces_match_the_episode_rows_and_round_trip(tmp_path):
    config = exact_config(max_steps=40)  # short episodes: timeouts end them early
    result = evaluate(GapFollowerPolicy(), config, epochs=1, episodes_per_epoch=4,
                      num_robots=2, ltp=LTPConfig(enabled=True), trace=True)
    plain = evaluate(GapFollowerPolicy(), config, epochs=1, episodes_per_epoch=4,
                     num_robots=2, ltp=LTPConfig(enabled=True))
    assert [e["outcome"] for e in result.episodes] == [e["outcome"] for e in plain.episodes]
    for row, trace in zip(result.episodes, result.traces, strict=True):
        assert len(trace["pose"]) == row["steps"] + 1  # the reset row, then every step
        driven = np.hypot(*np.diff(trace["pose"][:, :2], axis=0).T).sum()
        assert driven == pytest.approx(row["path_length"], abs=1e-3)
        assert trace["engaged"][1:].mean() == pytest.approx(row["ltp_share"], abs=1e-4)
    result.write(tmp_path)
    back = read_traces(tmp_path / "traces.npz")
    for a, b in zip(result.traces, back, strict=True):
        for key in a:
            np.testing.assert_array_equal(a[key], b[key])
    np.savez(tmp_path / "other.npz", x=np.zeros(2))
    with pytest.raises(ValueError, match="not an hmrl trace file"):
        read_traces(tmp_path / "other.npz")


def test_trap_events_tell_frozen_from_turning_and_back_and_forth():
    from hmrl.ltp.diagnosis import trap_events

    steps = 60
    still = np.zeros((steps + 1, 3))
    target = np.tile([0.0, 1.0], (steps + 1, 1))  # to the left: bearing pi / 2
    engaged = np.r_[np.zeros(11, bool), np.ones(steps - 10, bool)]
    (event,) = trap_events({"pose": still, "target": target, "engaged": engaged})
    # flagged first after step 50; its window is poses 0..50, an LTP drove from pose 11 on
    assert event["step"] == 50 and event["kind"] == "frozen"
    assert event["ltp_share"] == pytest.approx(40 / 51)
    assert event["bearing"] == pytest.approx(math.pi / 2)
    assert not event["escaped"]  # still there when the episode ends
    assert event["excursion"] == 0.0 and event["still"] == 1.0
    leaves = still.copy()
    leaves[55:, 0] = 0.3 * np.arange(1, 7)  # drives off: 1.2 m from where it was flagged
    assert [e["escaped"] for e in trap_events({"pose": leaves, "target": target,
                                               "engaged": engaged})] == [True]
    assert [e["escaped"] for e in trap_events({"pose": leaves, "target": target,
                                               "engaged": engaged}, escape=2.0)] == [False]
    turning = still.copy()
    turning[:, 2] = 0.05 * np.arange(steps + 1)  # 2.5 rad over the window, in place
    assert [e["kind"] for e in trap_events({"pose": turning, "target": target,
                                            "engaged": engaged})] == ["turning"]
    shuttle = still.copy()
    out_and_back = np.r_[np.linspace(0, 1, 26), np.linspace(1, 0, 26)[1:]]  # 1 m out, back
    shuttle[:51, 0] = out_and_back
    (event,) = trap_events({"pose": shuttle, "target": target, "engaged": engaged})
    assert event["kind"] == "back_and_forth" and event["step"] == 50
    assert not event["turned_round"]  # went back and forth without turning (heading 0)
    # 1 m out and back at 0.04 m a step: never still; the turn-round point 1 m away
    assert event["excursion"] == pytest.approx(1.0) and event["still"] == 0.0
    reversal = shuttle.copy()
    reversal[22:29, 2] = np.linspace(0.0, math.pi, 7)  # turns round near the far end
    reversal[29:, 2] = math.pi  # and drives back along the same line
    (event,) = trap_events({"pose": reversal, "target": target, "engaged": engaged})
    assert event["turned_round"]
    creep = still.copy()
    creep[:, 0] = np.r_[np.zeros(30), np.linspace(0.0, 0.21, 21), np.full(10, 0.21)]
    (event,) = trap_events({"pose": creep, "target": target, "engaged": engaged}, window=50,
                           min_displacement=0.25)
    assert event["excursion"] == pytest.approx(0.21)
    assert event["still"] == pytest.approx(30 / 50)  # 30 steps unmoved, then 20 of 0.0105 m
    moving = still.copy()
    moving[:, 0] = 0.05 * np.arange(steps + 1)
    assert trap_events({"pose": moving, "target": target, "engaged": engaged}) == []


def test_ends_turning_in_place_by_hand():
    """The last 5 steps: standing and turning 0.5 rad (across +-pi) is a turn in place;
    driving 0.3 m, or standing without turning, is not; too short a trace is not."""
    from hmrl.ltp.diagnosis import ends_turning_in_place

    def trace(xs, headings):
        return {"pose": np.stack([np.asarray(xs, float), np.zeros(len(xs)),
                                  np.asarray(headings, float)], -1)}

    spin = trace([1.0] * 8, [3.0, 3.0, 3.0, 3.1, -3.1, -3.0, -2.9, -2.78])
    assert ends_turning_in_place(spin)
    drive = trace([0.0, 0.0, 0.0, 0.1, 0.15, 0.2, 0.25, 0.3], [0, 0, 0, 0.1, 0.2, 0.3, 0.4, 0.5])
    assert not ends_turning_in_place(drive)
    assert not ends_turning_in_place(trace([1.0] * 8, [0.0] * 8))
    assert not ends_turning_in_place(trace([1.0] * 3, [0.0, 1.0, 2.0]))


def test_first_engagement_tells_the_start_from_later():
    """The first step an LTP drove, and whether the robot was still within 0.3 m of its
    start then (a take-over during the turn-round at the start)."""
    from hmrl.ltp.diagnosis import first_engagement

    assert first_engagement(_trace([0.0] * 5, (1, 0), False)) == (None, False)
    at_start = _trace([0.0, 0.0, 0.05, 0.1, 0.5, 1.0], (1, 0), False)
    at_start["engaged"][3:] = True
    assert first_engagement(at_start) == (3, True)
    later = _trace([0.0, 0.1, 0.2, 0.3, 0.4, 0.5], (1, 0), False)
    later["engaged"][4] = True
    assert first_engagement(later) == (4, False)
    assert first_engagement(later, start_radius=0.5) == (4, True)


def test_trap_events_engagement_table_with_and_without_traces(tmp_path, capsys):
    """--engagement: from traces the share of episodes an LTP drove in, the share first at
    the start and the median first step; from episodes.csv alone only the share."""
    import csv

    from hmrl.evaluation import write_traces

    from .conftest import load_script

    start = _trace([0.0, 0.0, 0.05, 0.5, 1.0], (1, 0), False)
    start["engaged"][2:] = True  # first at step 2, 0.05 m from the start
    later = _trace([0.0, 0.2, 0.4, 0.6, 0.8], (1, 0), False)
    later["engaged"][4] = True  # first at step 4, 0.8 m away
    never = _trace([0.0, 0.1, 0.2, 0.3, 0.4], (1, 0), False)
    traced, plain = tmp_path / "traced" / "eval_rooms", tmp_path / "plain" / "eval_rooms"
    for folder, shares in ((traced, None), (plain, [0.5, 0.0, 0.0, 0.2])):
        folder.mkdir(parents=True)
        if shares is None:
            write_traces([start, later, never], folder / "traces.npz")
            continue
        with open(folder / "episodes.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=["episode", "outcome", "ltp_share"])
            w.writeheader()
            w.writerows({"episode": j, "outcome": "success", "ltp_share": s}
                        for j, s in enumerate(shares))
    load_script("trap_events").main([f"a={traced.parent}", f"b={plain.parent}",
                                     "--engagement", "--families", "rooms"])
    out = capsys.readouterr().out
    assert "| rooms | a | 3 | 66.7 | 33.3 | 3 |" in out
    assert "| rooms | b | 4 | 50.0 |  |  |" in out


def test_trap_events_anatomy_table_by_hand(tmp_path, capsys):
    """--anatomy: per family the times trapped, the median and upper-quartile excursion, the
    median still share of the window and the share escaped; an episode without events
    counts in the episodes only."""
    from hmrl.evaluation import write_traces

    from .conftest import load_script

    # stands 45 steps, creeps 0.15 m over 5 (flagged at step 50: 0.15 m from pose 0), then
    # drives off at 0.2 m a step (0.35 m from pose 1 at pose 51: one event)
    creep = np.r_[np.zeros(46), 0.03 * np.arange(1, 6), 0.15 + 0.2 * np.arange(1, 11)]
    cruise = 0.1 * np.arange(61)  # never flagged
    folder = tmp_path / "run" / "eval_maze"
    folder.mkdir(parents=True)
    write_traces([_trace(creep, (5, 0), True), _trace(cruise, (5, 0), False)],
                 folder / "traces.npz")
    load_script("trap_events").main([f"a={folder.parent}", "--anatomy", "--families", "maze"])
    out = capsys.readouterr().out
    assert "| maze | a | 2 | 50.0 |" in out  # one event in two episodes
    row = next(line for line in out.splitlines() if line.startswith("| maze | a |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    excursion, upper, still = float(cells[4]), float(cells[5]), cells[6]
    turned, escaped = cells[7], cells[8]
    assert excursion == upper == 0.15
    assert still == "90" and escaped == "100"  # 45 of 50 steps unmoved; 2 m away within 5 s
    assert turned == "0"  # heading constant
    # --figure draws the event's episode on the arena of the scenario it ran (regenerated
    # from eval_config.json); only with the trap tables
    import json

    from hmrl.config import to_dict
    from hmrl.experiment import compose

    (folder / "eval_config.json").write_text(json.dumps(to_dict(compose(["env=maze"]))))
    load_script("trap_events").main([f"a={folder.parent}", "--families", "maze",
                                     "--figure", str(tmp_path / "events")])
    assert "wrote" in capsys.readouterr().out and (tmp_path / "events.png").stat().st_size
    with pytest.raises(SystemExit):
        load_script("trap_events").main([f"a={folder.parent}", "--collisions",
                                         "--figure", str(tmp_path / "x")])


def test_evaluated_scenarios_are_the_episodes_an_evaluation_ran(tmp_path):
    """evaluated_scenarios regenerates, from an evaluation folder's eval_config.json, the
    scenario of each episode: the traced start poses of an evaluation from scenario 5 on are
    its starts, and a broken folder is refused by name."""
    import json

    from hmrl.config import to_dict
    from hmrl.evaluation import evaluated_scenarios
    from hmrl.experiment import compose

    cfg = compose(["env=cul_de_sac", "eval.first_scenario=5"])
    (tmp_path / "eval_config.json").write_text(json.dumps(to_dict(cfg)))
    scenarios = evaluated_scenarios(tmp_path, 3)
    assert [s.index for s in scenarios] == [5, 6, 7]
    result = evaluate(GapFollowerPolicy(), cfg.env, epochs=1, episodes_per_epoch=3,
                      num_robots=2, first_scenario=5, trace=True)
    for scenario, trace in zip(scenarios, result.traces, strict=True):
        np.testing.assert_allclose(trace["pose"][0, :2], scenario.start[:2], atol=1e-5)
        np.testing.assert_allclose(trace["target"][0], scenario.goal, atol=1e-5)
    with pytest.raises(FileNotFoundError, match="eval_config.json missing"):
        evaluated_scenarios(tmp_path / "nothing", 1)


def test_first_divergence_by_hand():
    """The first step two traces drive to different targets, the pose there and how long
    the first trace held its target; None while they agree."""
    from hmrl.ltp.diagnosis import first_divergence

    base = _trace([0.0, 0.1, 0.2, 0.3, 0.4, 0.5], (5, 0), True)
    pressed = {k: v.copy() for k, v in base.items()}
    pressed["target"][3:5] = (1.0, 2.0)  # a press at step 3, held 2 steps, then another point
    pressed["target"][5] = (4.0, 4.0)
    record = first_divergence(pressed, base)
    assert record["step"] == 3 and record["hold"] == 2
    np.testing.assert_allclose(record["pose"], (0.3, 0.0))
    np.testing.assert_allclose(record["target"], (1.0, 2.0))
    np.testing.assert_allclose(record["other_target"], (5.0, 0.0))
    held = {k: v.copy() for k, v in base.items()}
    held["target"][4:] = (1.0, 2.0)  # held to the end of the episode
    assert first_divergence(held, base)["hold"] == 2
    assert first_divergence(base, {k: v[:3] for k, v in base.items()}) is None


def test_compare_choices_counts_blocked_lines_on_the_true_arena(tmp_path, capsys):
    """compare_choices: over the episodes one system solved and the other did not, how
    often each system's target there lay behind an obstacle (the straight line from the
    robot nearer than the collision distance), on the arena the evaluation ran."""
    import csv
    import json

    from hmrl.config import to_dict
    from hmrl.evaluation import write_traces
    from hmrl.experiment import compose

    from .conftest import load_script

    world = tmp_path / "wall.yaml"  # a wall x in [1.9, 2.1], y in [-1, 1], as WALL
    world.write_text("name: wall\nsize: [12, 12]\nobstacles:\n"
                     "  - {type: box, center: [2.0, 0.0], size: [0.2, 2.0]}\n")
    config = json.dumps(to_dict(compose([f"env.scenario.map_file={world}"])))
    behind, beside = (4.0, 0.0), (0.0, 3.0)  # the first through the wall, the second clear
    a = _trace([0.0, 0.1, 0.2, 0.3], (5, 0), True)
    b = {k: v.copy() for k, v in a.items()}
    a["target"][1:], b["target"][1:] = behind, beside  # episode 0: only b solved
    c = _trace([0.0, 0.1, 0.2, 0.3], (5, 0), True)
    d = {k: v.copy() for k, v in c.items()}
    c["target"][2:], d["target"][2:] = beside, behind  # episode 1: only a solved
    same = _trace([0.0, 0.1, 0.2, 0.3], (5, 0), True)  # episode 2: both solved
    for name, traces, outcomes in (("a", [a, c, same], ["collision", "success", "success"]),
                                   ("b", [b, d, same], ["success", "timeout", "success"])):
        folder = tmp_path / name / "eval_rooms"
        folder.mkdir(parents=True)
        write_traces(traces, folder / "traces.npz")
        (folder / "eval_config.json").write_text(config)
        with open(folder / "episodes.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=["episode", "outcome"])
            w.writeheader()
            w.writerows({"episode": j, "outcome": o} for j, o in enumerate(outcomes))
    load_script("compare_choices").main(["--a", str(tmp_path / "a"), "--b", str(tmp_path / "b"),
                                         "--families", "rooms"])
    out = capsys.readouterr().out
    # only a solved: 1, a's line clear, b's blocked, a held 2 steps; only b solved: 1, a's
    # line blocked, b's clear, a held 3 steps
    assert "| rooms | 3 | 1 | 0 of 1 | 1 of 1 | 2 | 1 | 1 of 1 | 0 of 1 | 3 |" in out
    with pytest.raises(SystemExit):  # one folder each per seed
        load_script("compare_choices").main(["--a", str(tmp_path / "a"), "--b",
                                             str(tmp_path / "b"), str(tmp_path / "b")])
    # the shared reader refuses folders without traces and folders that do not pair
    from hmrl.evaluation import read_traced_pair

    pair = read_traced_pair(tmp_path / "a" / "eval_rooms", tmp_path / "b" / "eval_rooms")
    assert len(pair.traces) == 3 and pair.collision_distance == 0.35
    assert [r["outcome"] for r in pair.other_rows] == ["success", "timeout", "success"]
    (tmp_path / "b" / "eval_rooms" / "episodes.csv").write_text("episode,outcome\n0,success\n")
    with pytest.raises(ValueError, match="different episode counts"):
        read_traced_pair(tmp_path / "a" / "eval_rooms", tmp_path / "b" / "eval_rooms")
    (tmp_path / "a" / "eval_rooms" / "traces.npz").unlink()
    with pytest.raises(FileNotFoundError, match="eval.trace=true"):
        read_traced_pair(tmp_path / "a" / "eval_rooms", tmp_path / "b" / "eval_rooms")
