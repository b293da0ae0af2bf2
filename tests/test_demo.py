import numpy as np
import pytest
from PIL import Image

from hmrl.demo import MODELS, main
from hmrl.reporting import read_csv


@pytest.mark.slow  # four committed policies evaluated (~10 s): `make test-slow` (and CI) runs it
def test_demo_compares_the_committed_policies(tmp_path, capsys):
    for label, (checkpoint, _) in MODELS.items():
        assert checkpoint.is_file(), f"the committed {label} policy is missing"
    main(["--episodes", "4", "--epochs", "2", "--seed", "1", "--out", str(tmp_path),
          "--suite-episodes", "0"])  # the suite part: the next test
    out = capsys.readouterr().out
    rows = {line.split("|")[1].strip(): line for line in out.splitlines()
            if line.startswith("| ") and "standard" in line}
    assert list(rows) == ["basic_drl", "hmcdm", "ltp_drl", "hmdrl"]
    for label in rows:
        epochs = read_csv(tmp_path / label / "eval_standard" / "epochs.csv")
        assert [e["episodes"] for e in epochs] == [2, 2]
        success = 100 * sum(e["successes"] for e in epochs) / 4
        assert f"| {success:.1f} [" in rows[label]  # the table shows what the CSVs hold
    for name in ("epochs", "trajectory"):
        image = Image.open(tmp_path / f"{name}.png")
        assert image.size[0] > 300 and (tmp_path / f"{name}.svg").is_file()
    # the trajectory shows obstacles (grey 0.25), the path (tab:blue), LTPs (tab:purple)
    rgb = np.asarray(Image.open(tmp_path / "trajectory.png").convert("RGB")).reshape(-1, 3)
    for colour, min_pixels in (((64, 64, 64), 2000), ((31, 119, 180), 50),
                               ((148, 103, 189), 10)):
        close = (np.abs(rgb.astype(int) - colour).sum(-1) < 12).sum()
        assert close >= min_pixels, (colour, close)


def test_demo_suite_table(tmp_path, capsys, monkeypatch):
    import argparse

    from hmrl import demo

    # two of the systems, with short episodes (the table's shape is under test, not success)
    monkeypatch.setattr(demo, "MODELS", {
        k: (demo.MODELS[k][0], [*demo.MODELS[k][1], "env.termination.max_steps=60"])
        for k in ("basic_drl", "ltp_drl")})
    demo._suite(argparse.Namespace(out=tmp_path, seed=0, suite_episodes=1,
                                   suite_families=["rooms"]))
    suite = [line for line in capsys.readouterr().out.splitlines()
             if line.startswith("| rooms |")]
    assert [line.split("|")[2].strip() for line in suite] == ["basic_drl", "ltp_drl"]
    assert (tmp_path / "suite" / "suite_success.png").is_file()
