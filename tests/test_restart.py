"""Restart is exact: 20 steps straight == 10 steps, checkpoint, restart, 10 more (bit for bit).
With block time-steps (physics.md 9.3) a step is a sub-step and step 10 falls inside a base
step, so the checkpoint must carry the rungs, the particles' ticks and the clock."""
import numpy as np
import pytest

from gdsph_cli import config as config_mod, driver
from gdsph_cli.errors import InputError
from gdsph_cli.io.checkpoint import read_checkpoint


@pytest.mark.parametrize("scene", [
    pytest.param({"generator": "sod", "nx": 32, "ny_left": 8, "nz_left": 8},
                 marks=pytest.mark.slow),
    {"generator": "kh", "nx": 20, "nz_layers": 6},
    # a Sedov blast with block time-steps: rungs 0-6 by step 10, in mid base step
    {"generator": "sedov", "nx": 12, "block_steps": True},
    # self-gravity (tree + grad-h term) with block time-steps: the Evrard collapse (issue 15)
    # (issue 15's acceptance: 40 steps straight = 20 + restart + 20)
    {"generator": "evrard", "nx": 12, "block_steps": True, "gravity": True, "steps": 40},
])
def test_restart_bit_for_bit(tmp_path, scene):
    scene = dict(scene)
    block = scene.pop("block_steps", False)
    gravity = scene.pop("gravity", False)
    total = scene.pop("steps", 20)
    half = total // 2
    base = {"ic": scene, "sph": {"kernel": "cubic", "neighbours": 58},
            "time": {"t_end": 5.0, "max_steps": 20, "block_steps": block}}
    if gravity:
        base["gravity"] = {"enabled": True, "G": 1.0}

    def cfg(out, steps):
        d = dict(base, output={"dir": str(out)})
        d["time"] = dict(base["time"], max_steps=steps)
        return config_mod.config_from_dict(d, "<test>")

    straight = tmp_path / "straight"
    assert driver.run(cfg(straight, total), outdir=str(straight), quiet=True) == 0
    split = tmp_path / "split"
    assert driver.run(cfg(split, half), outdir=str(split), quiet=True) == 0
    ck10 = split / "checkpoint_0000.h5"
    assert read_checkpoint(str(ck10)).state["step"] == half
    if block:       # inside a base step the particles are at different times: no switching
        with pytest.raises(InputError, match="time.block_steps must stay true"):
            driver.restart(str(ck10), ["time.block_steps=false"], quiet=True)
    assert driver.restart(str(ck10), [f"time.max_steps={total}"], quiet=True) == 0

    a = read_checkpoint(str(straight / "checkpoint_0000.h5"))
    b = read_checkpoint(str(split / "checkpoint_0001.h5"))
    assert a.state["step"] == b.state["step"] == total
    assert a.state["time"] == b.state["time"]
    if block:
        assert 0 < b.state["block_ti"] < 2 ** 40          # stopped inside a base step
    if block and not gravity:
        assert a.arrays["rung"].max() - a.arrays["rung"].min() >= 3
    if gravity:
        assert "phi" in a.arrays and a.arrays["phi"].min() < 0.0
    assert set(a.arrays) == set(b.arrays)
    for k in a.arrays:
        assert a.arrays[k].dtype == b.arrays[k].dtype
        assert np.array_equal(a.arrays[k], b.arrays[k]), k   # bitwise (no NaNs present)
