"""docs/python.md must run: every ```python block is executed (in a temporary folder, each
in a fresh namespace that has mvtf and numpy imported), so the guide cannot rot."""
import os
import re

import numpy as np
import pytest

import mvtf
from conftest import ROOT

DOC = ROOT / "docs" / "python.md"


def python_blocks():
    return re.findall(r"^```python\n(.*?)^```", DOC.read_text(encoding="utf-8"), flags=re.S | re.M)


def test_the_guide_has_a_worked_example():
    blocks = python_blocks()
    assert len(blocks) >= 2 and any("guideme.run" in b and "render" in b for b in blocks)


@pytest.mark.parametrize("number", range(len(python_blocks())))
def test_python_block_runs(number, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = python_blocks()[number]
    exec(compile(code, f"{DOC}:block{number}", "exec"), {"mvtf": mvtf, "np": np, "__name__": "__doc__"})
    if "edema.png" in code:
        image = mvtf.io.read_png("edema.png")
        assert image.shape == (320, 320, 4)
        assert image[..., :3].max() > 0  # something was drawn
        assert mvtf.io.read_png("edema-slice.png").shape == (108, 80, 3)
        assert mvtf.tf.read("edema-tf.json").kind == "binary"
        assert sorted(os.listdir("tumor"))[0].endswith(".nrrd")
