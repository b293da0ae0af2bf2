"""hmrl-bench: one system on several families, the report layout, the table and figures."""

import json

from hmrl.bench import BenchConfig, run_bench
from hmrl.envs import ScenarioConfig, make_scenario_source
from hmrl.envs.families import write_map_server
from hmrl.reporting import load_evaluations


def test_bench_writes_per_family_evaluations_table_and_figures(tmp_path):
    import numpy as np

    maps = tmp_path / "my_maps"
    office = make_scenario_source(ScenarioConfig(family="office"))
    write_map_server(office.sample(np.random.default_rng(0)).arena, maps / "floor.yaml")
    out = tmp_path / "gap_seed0"
    bench = BenchConfig(families=("cul_de_sac", f"maps:{maps}"), episodes=2, epochs=1,
                        trajectories=1, label="gap_follower")
    result = run_bench(["eval.scripted=gap_follower", "eval.num_robots=2",
                        "env.termination.max_steps=40", "logger.progress_bar=false"], out, bench)
    assert set(result["families"]) == {"cul_de_sac", "maps_my_maps"}
    for family in result["families"]:
        summary = json.loads((out / f"eval_{family}" / "summary.json").read_text())
        assert summary["episodes"] == 2 and "times_trapped" in summary
        assert summary["spl"] >= 0  # every suite scenario has its shortest path
    table = (out / "suite.md").read_text()
    assert table.count("| gap_follower |") == 2 and "SPL" in table
    for figure in ("suite_success.png", "suite_trajectories.png"):
        assert (out / figure).stat().st_size > 1000
    # the report layout: <label>_seed<k>/eval_<family>/
    records = load_evaluations(tmp_path)
    assert {(r.label, r.seed, r.arena) for r in records} == {
        ("gap", 0, "cul_de_sac"), ("gap", 0, "maps_my_maps")}


def test_stack_digest_repeats_and_sees_a_changed_result():
    # scripts/stack_digest.py is the proof that a refactor is result-neutral: it must give the
    # same digest twice and a different one when any output changes
    from .conftest import load_script

    digest = load_script("stack_digest").stack_digest
    args = dict(steps=30, robots=2, phase="eval", checkpoint=None)
    first, _, _ = digest(["experiment=basic_drl"], **args)
    again, _, _ = digest(["experiment=basic_drl"], **args)
    changed, _, _ = digest(["experiment=basic_drl", "env.noise.range_std=0.11"], **args)
    assert first == again and len(first) == 64
    assert changed != first
