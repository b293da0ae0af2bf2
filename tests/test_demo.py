from PIL import Image

from hmrl.demo import main


def test_demo_writes_png_and_summary(tmp_path, capsys):
    main(["--seed", "0", "--out", str(tmp_path), "--episodes", "4"])
    out = capsys.readouterr().out.strip().splitlines()
    assert out[0].startswith("episode seed=0: outcome=")
    assert "GapFollowerPolicy over" in out[1]
    image = Image.open(tmp_path / "episode.png")
    assert image.size[0] > 300 and image.size[1] > 300
    # the picture is not blank: obstacles (dark), path (blue) and goal (red) pixels exist
    pixels = image.convert("RGB").getdata()
    colours = set(pixels)
    assert len(colours) > 50
