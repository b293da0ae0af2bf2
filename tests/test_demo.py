import numpy as np
from PIL import Image

from hmrl.demo import main


def test_demo_writes_png_and_summary(tmp_path, capsys):
    main(["--seed", "0", "--out", str(tmp_path), "--episodes", "4", "--policy", "scripted"])
    out = capsys.readouterr().out.strip().splitlines()
    assert out[0].startswith("episode 0 (GapFollowerPolicy): outcome=")
    assert "GapFollowerPolicy over 4 evaluation episodes: success" in out[1]
    image = Image.open(tmp_path / "episode.png")
    assert image.size[0] > 300 and image.size[1] > 300
    # obstacles (grey 0.25), path (tab:blue) and goal (tab:red) are drawn
    rgb = np.asarray(image.convert("RGB")).reshape(-1, 3).astype(int)
    for colour, min_pixels in (((64, 64, 64), 2000), ((31, 119, 180), 50), ((214, 39, 40), 20)):
        close = (np.abs(rgb - colour).sum(-1) < 12).sum()
        assert close >= min_pixels, (colour, close)


def test_demo_runs_the_committed_policy(tmp_path, capsys):
    from hmrl.demo import DEFAULT_POLICY

    assert DEFAULT_POLICY.is_file(), "the committed Basic-DRL policy is missing"
    main(["--seed", "1", "--out", str(tmp_path), "--episodes", "5"])
    out = capsys.readouterr().out.strip().splitlines()
    assert out[0].startswith("episode 1 (actor.pt): outcome=")
    assert "actor.pt over 5 evaluation episodes" in out[1]
    assert "GapFollowerPolicy over 5 evaluation episodes" in out[2]
    assert (tmp_path / "episode.png").is_file()
