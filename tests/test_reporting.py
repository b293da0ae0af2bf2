"""report.py and plot.py on tiny logged runs made here."""

from __future__ import annotations

import csv
import json
import math
import statistics
import subprocess
import sys
from pathlib import Path

import pytest

from hmrl.reporting import aggregate, ema, load_evaluations, mean_ci, wilson_interval

from .conftest import load_script

ROOT = Path(__file__).resolve().parents[1]


def fake_eval(folder: Path, outcomes: list[str], per_epoch: int = 2) -> None:
    folder.mkdir(parents=True)
    episodes = [{"episode": j, "epoch": j // per_epoch, "outcome": o, "stuck": o == "timeout",
                 "steps": 10 + j, "return": 100.0 if o == "success" else -100.0,
                 "path_length": 1.0} for j, o in enumerate(outcomes)]
    epochs = []
    for e in range(len(outcomes) // per_epoch):
        eps = [x for x in episodes if x["epoch"] == e]
        epochs.append({"epoch": e, "episodes": len(eps),
                       "successes": sum(x["outcome"] == "success" for x in eps),
                       "collisions": sum(x["outcome"] == "collision" for x in eps),
                       "timeouts": sum(x["outcome"] == "timeout" for x in eps),
                       "success_rate": sum(x["outcome"] == "success" for x in eps) / len(eps),
                       "average_reward": 0.0, "local_optima": sum(x["stuck"] for x in eps)})
    for name, rows in (("episodes.csv", episodes), ("epochs.csv", epochs)):
        with open(folder / name, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    n = len(outcomes)
    (folder / "summary.json").write_text(json.dumps({
        "episodes": n, "success_rate": outcomes.count("success") / n,
        "collision_rate": outcomes.count("collision") / n,
        "local_optimum_episodes": outcomes.count("timeout"), "takeover_rate": 0.25}))


def fake_training(folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "metrics.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["frames", "episode_return", "q_max", "q_mean"])
        w.writerows([[256, -100.0, "nan", "nan"], [512, -50.0, 3.0, 1.0], [768, 20.0, 5.0, 2.0]])


def test_statistics_by_hand():
    assert ema([0.0, 10.0, 10.0], 0.5) == [0.0, 5.0, 7.5]
    low, high = wilson_interval(8, 10)
    assert low == pytest.approx(0.4902, abs=1e-4) and high == pytest.approx(0.9433, abs=1e-4)
    mean, lo, hi = mean_ci([0.8, 0.9])
    half = 12.706 * math.sqrt(0.005) / math.sqrt(2)
    assert mean == pytest.approx(0.85) and hi - mean == pytest.approx(half)


def test_report_aggregates_seeds_and_writes_the_table(tmp_path):
    fake_eval(tmp_path / "hmcdm_seed0" / "eval_standard", ["success"] * 3 + ["collision"])
    fake_eval(tmp_path / "hmcdm_seed1" / "eval_standard", ["success"] * 4)
    fake_eval(tmp_path / "basic_drl_seed0" / "eval_standard",
              ["success", "collision", "timeout", "success"])
    rows = {r.label: r for r in aggregate(load_evaluations(tmp_path))}
    assert rows["hmcdm"].seeds == 2 and rows["hmcdm"].episodes == 8
    assert rows["hmcdm"].success[0] == pytest.approx(0.875) and rows["hmcdm"].ci == "seeds"
    assert rows["basic_drl"].ci == "episodes"
    assert rows["basic_drl"].local_optimum == pytest.approx(0.25)
    doc = tmp_path / "results.md"
    doc.write_text("intro\n<!-- report:start -->\nold\n<!-- report:end -->\noutro\n")
    subprocess.run([sys.executable, str(ROOT / "scripts/report.py"), "--results", str(tmp_path),
                    "--write", str(doc)], check=True, capture_output=True, cwd=tmp_path)
    text = doc.read_text()
    assert text.startswith("intro\n") and text.endswith("outro\n") and "old" not in text
    hmcdm = next(line for line in text.splitlines() if line.startswith("| hmcdm |"))
    cells = [c.strip() for c in hmcdm.strip("|").split("|")]
    assert cells[2:4] == ["2", "8"]
    assert cells[4].startswith("87.5 [") and cells[4].endswith("(seeds)")
    assert cells[5] == "12.5" and cells[7] == "0.0" and cells[8] == "25.0"
    assert cells[10] == "83.50"
    basic = [c.strip() for c in next(line for line in text.splitlines()
                                     if line.startswith("| basic_drl |")).strip("|").split("|")]
    assert basic[6] == "25.0" and basic[7] == "25.0"  # the timeout was flagged and failed


def test_broken_summary_is_named(tmp_path):
    folder = tmp_path / "x_seed0" / "eval_standard"
    folder.mkdir(parents=True)
    (folder / "summary.json").write_text("{not json")
    with pytest.raises(ValueError, match="summary.json"):
        load_evaluations(tmp_path)


def test_plot_writes_png_and_svg(tmp_path):
    fake_training(tmp_path / "run")
    fake_eval(tmp_path / "run" / "eval_standard", ["success", "collision"] * 3)
    plot = load_script("plot")
    for args in (["training", f"a={tmp_path / 'run'}"],
                 ["epochs", f"a={tmp_path / 'run' / 'eval_standard'}"],
                 ["returns", f"a={tmp_path / 'run' / 'eval_standard'}"]):
        out = tmp_path / f"fig_{args[0]}"
        assert plot.main([*args, "--out", str(out)]) == 0
        png, svg = out.with_suffix(".png"), out.with_suffix(".svg")
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
        assert b"<svg" in svg.read_bytes()[:500]
    # a label with no evaluations: one line and exit 2 (argparse's), not a traceback
    with pytest.raises(SystemExit) as stop:
        plot.main(["seeds", "--results", str(tmp_path), "--label", "nothing_here",
                   "--out", str(tmp_path / "seeds")])
    assert stop.value.code == 2


def test_sign_test_by_hand():
    from hmrl.reporting import sign_test

    # 5 vs 1 discordant pairs: P(<= 1 of 6) = (1 + 6) / 64, two-sided 14 / 64
    assert sign_test(5, 1) == pytest.approx(14 / 64)
    assert sign_test(1, 5) == sign_test(5, 1)
    assert sign_test(3, 3) == 1.0 and sign_test(0, 0) == 1.0
    assert sign_test(10, 0) == pytest.approx(2 / 1024)
    with pytest.raises(ValueError):
        sign_test(-1, 2)


def test_paired_comparison_pools_common_seeds_episode_by_episode(tmp_path):
    from hmrl.reporting import paired_comparison, paired_table

    s, c = "success", "collision"
    fake_eval(tmp_path / "a_seed0/eval_trap", [s, s, c, s])
    fake_eval(tmp_path / "b_seed0/eval_trap", [s, c, c, c])  # a only: episodes 1, 3
    fake_eval(tmp_path / "a_seed1/eval_trap", [c, s, s, c])
    fake_eval(tmp_path / "b_seed1/eval_trap", [s, s, c, c])  # a only: 2, b only: 0
    fake_eval(tmp_path / "a_seed2/eval_trap", [s, s, s, s])  # no b: left out
    pair = paired_comparison(load_evaluations(tmp_path), "a", "b", "trap")
    assert pair.seeds == [0, 1] and pair.episodes == 8
    assert (pair.a_only, pair.b_only) == (3, 1)
    assert pair.differences == [0.5, 0.0]
    assert pair.p_value == pytest.approx(2 * 5 / 16)
    half = 100 * 12.706 * statistics.stdev([0.5, 0.0]) / math.sqrt(2)
    row = f"| a vs b | trap | 2 | 8 | +50.0 / +0.0 | +25.0 [{25 - half:+.1f}, {25 + half:+.1f}] |"
    assert row + " 3 | 1 | 0.625 |" in paired_table([pair])
    # alike: same outcome, steps and return (fake_eval's steps are 10 + j in both): seed 0
    # episodes 0 and 2, seed 1 episodes 1 and 3
    assert pair.alike == 4
    assert row + " 3 | 1 | 0.625 | 4 |" in paired_table([pair], alike=True)
    with pytest.raises(ValueError, match="no seed with both"):
        paired_comparison(load_evaluations(tmp_path), "a", "missing", "trap")
    out = subprocess.run([sys.executable, str(ROOT / "scripts/report.py"), "--results",
                          str(tmp_path), "--paired", "a:b"], capture_output=True, text=True)
    assert out.returncode == 0 and "| a vs b | trap | 2 | 8 |" in out.stdout
    bad = subprocess.run([sys.executable, str(ROOT / "scripts/report.py"), "--results",
                          str(tmp_path), "--paired", "a-b"], capture_output=True, text=True)
    assert bad.returncode != 0 and "LABEL_A:LABEL_B" in bad.stderr


def test_seed_curves_average_on_shared_frames_and_seed_plot_shows_each_seed(tmp_path):
    import matplotlib.pyplot as plt

    from hmrl.plots import _seed_curves, seed_success

    fig, ax = plt.subplots()
    _seed_curves(ax, "v", [([0, 1, 2], [0.0, 2.0, 4.0]), ([1, 2, 3], [4.0, 6.0, 9.0])])
    (line,) = ax.lines
    assert list(line.get_xdata()) == [1, 2] and list(line.get_ydata()) == [3.0, 5.0]
    assert line.get_label() == "v (2 seeds)"
    (band,) = ax.collections  # min-max band over the seeds
    ys = band.get_paths()[0].vertices[:, 1]
    assert min(ys) == 2.0 and max(ys) == 6.0
    plt.close(fig)
    s, c = "success", "collision"
    fake_eval(tmp_path / "a_seed0/eval_trap", [s, s, c, s])
    fake_eval(tmp_path / "a_seed1/eval_trap", [s, c, c, c])
    fake_eval(tmp_path / "b_seed0/eval_trap", [s, s, s, s])
    png, svg = seed_success(tmp_path, ["a", "b"], tmp_path / "seeds")
    assert png.stat().st_size > 5000 and b"<svg" in svg.read_bytes()[:500]
    plot_script = load_script("plot")  # in-process: the script's logic is under test
    assert plot_script.main(["epochs", f"a={tmp_path}/a_seed*/eval_trap",
                             "--out", str(tmp_path / "ep")]) == 0
    assert (tmp_path / "ep.png").is_file() and (tmp_path / "ep.svg").is_file()
    with pytest.raises(SystemExit) as stop:
        plot_script.main(["epochs", f"a={tmp_path}/nope*/eval_trap", "--out", str(tmp_path / "x")])
    assert "no such folder" in str(stop.value.code)  # SystemExit(message): exit status 1


def test_training_table_reads_summaries_and_logs(tmp_path):
    from hmrl.reporting import training_table

    for seed, take in ((0, 0.4), (1, 0.0)):
        run = tmp_path / f"hm_seed{seed}"
        run.mkdir()
        (run / "train_summary.json").write_text(json.dumps(
            {"frames": 3000, "updates": 700, "episodes": 12 + seed, "wall_s": 90.0}))
        with open(run / "metrics.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["frames", "success_rate", "takeover_rate"])
            w.writerows([[1000, 0.1, take], [2000, 0.5, take / 2], [3000, 0.75, "nan"]])
    fake_eval(tmp_path / "hm_seed0" / "eval_x", ["success", "collision"])  # ignored
    table = training_table(tmp_path, ["hm"])
    assert "| hm | 0 | 3,000 | 700 | 12 | 1.5 | 0.75 | 30 |" in table  # mean(0.4, 0.2)
    assert "| hm | 1 | 3,000 | 700 | 13 | 1.5 | 0.75 |  |" in table  # no human: blank
    assert training_table(tmp_path, ["other"]).count("\n") == 2  # header only


def _named_eval(folder: Path, name: str, seed: int, outcomes: list[str]) -> None:
    fake_eval(folder, outcomes)
    (folder / "eval_config.json").write_text(json.dumps({"name": name, "seed": seed}))


def test_runs_are_found_by_their_experiment_name_whatever_the_folder_suffix(tmp_path, capsys):
    """A sweep with an extra override names its folders <name>_<overrides>_seed<k>: --paired
    and --label still take the experiments' names (from the runs' configs)."""
    from hmrl.plots import seed_success
    from hmrl.reporting import pair_labels

    s, c = "success", "collision"
    for seed in (0, 1):
        _named_eval(tmp_path / f"hmcdm_300k_train=smoke_seed{seed}/eval_trap", "hmcdm_300k",
                    seed, [s, s, c, s])
        _named_eval(tmp_path / f"basic_drl_300k_train=smoke_seed{seed}/eval_trap",
                    "basic_drl_300k", seed, [s, c, c, s])
    records = load_evaluations(tmp_path)
    assert pair_labels(records, "hmcdm_300k", "basic_drl_300k") == [
        ("hmcdm_300k_train=smoke", "basic_drl_300k_train=smoke")]
    report = load_script("report")
    assert report.main(["--results", str(tmp_path), "--paired", "hmcdm_300k:basic_drl_300k",
                        "--paired-only"]) == 0
    assert "| hmcdm_300k_train=smoke vs basic_drl_300k_train=smoke | trap | 2 | 8 |" in \
        capsys.readouterr().out
    assert report.main(["--results", str(tmp_path), "--label", "basic_drl_300k"]) == 0
    table = capsys.readouterr().out
    assert "basic_drl_300k_train=smoke" in table and "hmcdm_300k_train" not in table
    png, _ = seed_success(tmp_path, ["hmcdm_300k", "basic_drl_300k"], tmp_path / "seeds")
    assert png.exists()
    # two variants of one, one of the other: nothing in common, said by name
    _named_eval(tmp_path / "hmcdm_300k_fusion.w_m=0.25_seed0/eval_trap", "hmcdm_300k", 0,
                [s, s, s, s])
    _named_eval(tmp_path / "basic_drl_300k_seed0/eval_trap", "basic_drl_300k", 0, [s, s, s, c])
    with pytest.raises(ValueError, match="no evaluation labelled 'ltp_drl'"):
        pair_labels(load_evaluations(tmp_path), "ltp_drl", "basic_drl_300k")
    with pytest.raises(ValueError, match="no variant in common"):  # the exact label wins
        pair_labels(load_evaluations(tmp_path), "hmcdm_300k", "basic_drl_300k")


def test_learning_curves_from_evals_csv_by_frames_and_by_minutes(tmp_path):
    from hmrl.plots import learning_curves

    for seed, rates in enumerate(([0.0, 0.5, 0.9], [0.1, 0.6, 0.95])):
        run = tmp_path / f"fast_seed{seed}"
        run.mkdir()
        with open(run / "evals.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["frames", "train_s", "success_rate", "training_collisions"])
            w.writerows([[1000 * (k + 1), 60.0 * k + seed, r, 5 * k + seed]
                         for k, r in enumerate(rates)])
    folders = {"fast": sorted(tmp_path.glob("fast_seed*"))}
    plot = load_script("plot")
    (tmp_path / "fast_seed0.log").write_text("a training log beside its folder\n")
    # the glob also matches the log: the run folders are kept
    assert plot._pairs([f"fast={tmp_path / 'fast_seed*'}"]) == folders
    for x in ("frames", "minutes"):
        png, svg = learning_curves(folders, tmp_path / f"curves_{x}", x=x, target=0.9)
        assert png.stat().st_size > 0 and svg.exists()
    with pytest.raises(ValueError, match="frames' or 'minutes"):
        learning_curves(folders, tmp_path / "bad", x="hours")


def test_curve_table_gives_success_costs_and_what_reaching_80_percent_took(tmp_path):
    from hmrl.reporting import curve_table

    fields = ["frames", "success_rate", "training_collisions", "human_steps", "takeover_share"]
    logs = {"hm_seed0": [[10000, 0.5, 10, 2000, 0.2], [30000, 0.85, 20, 3000, 0.1]],
            "hm_seed1": [[10000, 0.7, 14, 2500, 0.25], [30000, 0.9, 30, 5000, 0.15]],
            "basic_seed0": [[10000, 0.2, 40, 0, ""], [30000, 0.6, 90, 0, ""]]}
    for name, rows in logs.items():
        (tmp_path / name).mkdir()
        with open(tmp_path / name / "evals.csv", "w", newline="") as f:
            csv.writer(f).writerows([fields, *rows])
    table = curve_table(tmp_path, ["basic", "hm"])
    lines = table.splitlines()
    assert lines[2] == "| basic | 1 | 10,000 | 20 | 40 |  | never (0 of 1) |  |"
    assert lines[3] == "|  |  | 30,000 | 60 | 90 |  |  |  |"
    # hm: mean over 2 seeds with the t-interval (t = 12.71, sd 14.14 / sqrt 2 -> +-127),
    # clipped to what a rate or a count can be
    assert lines[4].startswith("| hm | 2 | 10,000 | 60 [0, 100] | 12 [0, 37] | 22 [")
    assert lines[4].endswith("| 30,000 (2 of 2) | 4,000 |")  # both at 30k, 3000 and 5000
    assert lines[5].startswith("|  |  | 30,000 | 88 [")
    with pytest.raises(ValueError, match="no evals.csv"):
        curve_table(tmp_path, ["pvp"])


def test_suite_bars_accept_an_interval_that_rounds_past_a_100_percent_mean(tmp_path):
    """A family solved in every episode: the Wilson bound can sit a rounding error below the
    mean; the bar chart must still draw (matplotlib refuses negative error bars)."""
    from hmrl.plots import suite_success
    from hmrl.reporting import Row

    rows = [Row("a", "clutter", 1, 100, (1.0, 0.963, 1.0 - 1e-12), "episodes", 0.0, 0.0),
            Row("a", "maze", 1, 100, (0.0, 1e-12, 0.037), "episodes", 0.0, 0.0)]
    png, svg = suite_success(rows, tmp_path / "bars")
    assert png.stat().st_size > 0 and svg.is_file()


def test_family_mean_averages_each_seed_over_families_and_needs_the_same_seeds(tmp_path,
                                                                              capsys):
    from hmrl.reporting import family_mean, paired_comparison, paired_table

    s, c = "success", "collision"
    fake_eval(tmp_path / "a_seed0/eval_rooms", [s, s, c, s])
    fake_eval(tmp_path / "b_seed0/eval_rooms", [s, c, c, c])  # +50 points
    fake_eval(tmp_path / "a_seed1/eval_rooms", [c, s, s, c])
    fake_eval(tmp_path / "b_seed1/eval_rooms", [s, s, c, c])  # +0
    fake_eval(tmp_path / "a_seed0/eval_maze", [c, c])
    fake_eval(tmp_path / "b_seed0/eval_maze", [s, c])  # -50 (2 episodes weigh as 4)
    fake_eval(tmp_path / "a_seed1/eval_maze", [s, s])
    fake_eval(tmp_path / "b_seed1/eval_maze", [c, c])  # +100
    records = load_evaluations(tmp_path)
    pairs = [paired_comparison(records, "a", "b", arena) for arena in ("rooms", "maze")]
    mean = family_mean(pairs)
    assert mean.arena == "mean of 2 families" and mean.seeds == [0, 1]
    assert mean.differences == [0.0, 0.5]  # seed 0: (50 - 50) / 2, seed 1: (0 + 100) / 2
    assert (mean.episodes, mean.a_only, mean.b_only) == (12, 5, 2)
    assert mean.alike == 4 + 1  # rooms: 0 and 2 / 1 and 3; maze: seed 0 episode 1
    assert "| a vs b | mean of 2 families | 2 | 12 | +0.0 / +50.0 |" in paired_table([mean])
    fake_eval(tmp_path / "a_seed2/eval_maze", [s, s])
    fake_eval(tmp_path / "b_seed2/eval_maze", [s, s])
    uneven = paired_comparison(load_evaluations(tmp_path), "a", "b", "maze")
    with pytest.raises(ValueError, match="seeds"):
        family_mean([pairs[0], uneven])
    report = load_script("report")
    (tmp_path / "a_seed2").rename(tmp_path / "x_seed2")  # back to two common seeds
    capsys.readouterr()
    assert report.main(["--results", str(tmp_path), "--paired", "a:b", "--arena", "rooms",
                        "maze", "--family-mean", "--paired-only"]) == 0
    assert "| a vs b | mean of 2 families | 2 | 12 | +0.0 / +50.0 |" in capsys.readouterr().out
    assert report.main(["--results", str(tmp_path), "--paired", "a:b", "--arena", "rooms",
                        "--family-mean", "--paired-only"]) == 0
    assert "mean of" not in capsys.readouterr().out  # one arena: no mean row


def test_curve_pairs_give_per_seed_differences_and_their_interval(tmp_path):
    from hmrl.reporting import curve_pairs_table

    fields = ["frames", "success_rate", "training_collisions"]
    logs = {"new_seed0": [[10000, 0.60, 40], [30000, 0.77, 78]],
            "new_seed1": [[10000, 0.50, 38], [30000, 0.81, 63]],
            "new_seed2": [[10000, 0.61, 40], [30000, 0.86, 67]],
            "old_seed0": [[10000, 0.54, 36], [30000, 0.71, 69]],
            "old_seed1": [[10000, 0.65, 30], [30000, 0.71, 60]],
            "old_seed7": [[10000, 0.10, 99], [30000, 0.20, 99]]}  # no partner: left out
    for name, rows in logs.items():
        (tmp_path / name).mkdir()
        with open(tmp_path / name / "evals.csv", "w", newline="") as f:
            csv.writer(f).writerows([fields, *rows])
    lines = curve_pairs_table(tmp_path, [("new", "old")]).splitlines()
    # seeds 0 and 1: at 10k +6 and -15 (mean -4.5, sd 14.85, t(1) 12.706 -> +-133.4);
    # collisions +4 and +8: +6 +- 25.4
    assert lines[2] == ("| new - old | 2 | 10,000 | -4.5 [-137.9, +128.9] | +6 / -15 | "
                        "+6.0 [-19.4, +31.4] |")
    # at 30k +6 and +10: mean +8, sd 2.83 -> +-25.4; collisions +9 and +3: +6 +- 38.1
    assert lines[3] == "|  |  | 30,000 | +8.0 [-17.4, +33.4] | +6 / +10 | +6.0 [-32.1, +44.1] |"
    (tmp_path / "lone_seed5").mkdir()
    with open(tmp_path / "lone_seed5" / "evals.csv", "w", newline="") as f:
        csv.writer(f).writerows([fields, [10000, 0.5, 1]])
    with pytest.raises(ValueError, match="share no seed"):
        curve_pairs_table(tmp_path, [("lone", "old")])
    with pytest.raises(ValueError, match="no evals.csv"):
        curve_pairs_table(tmp_path, [("new", "missing")])
