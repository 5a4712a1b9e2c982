"""Pictures: literal labels and gadget captions on reduced instances, panels, path overlay, CLI."""

from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
from pathlib import Path

import pytest
from datapaths import SATLIB

from muexact import jsonio
from muexact.errors import InputError
from muexact.exact.examples import demo_grid, demo_path
from muexact.exact.gridio import dump_grid, grid_to_json
from muexact.exact.render import auto_panels, render_grid
from muexact.exact.solution import Solution
from reductions import CNF, assignment_to_path, load_dimacs, reduce_cnf, witness_solution
from reductions.picture import render

PAPER = CNF(3, ((1, -2, -3), (-1, -2, 3)))
CRIMSON = "#dc143c"  # the path colour


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = struct.unpack(">II", data[16:24])
    return w, h


def test_reduced_instance_has_literal_labels_and_captions(tmp_path: Path) -> None:
    problem = reduce_cnf(PAPER)
    out = tmp_path / "ex.svg"
    render(problem, out, path=assignment_to_path(problem, [True, False, True]))
    svg = out.read_text()
    # every opening cell carries its literal (plus one legend entry per scenario)
    for lit, cells in (("x1", 2), ("¬x1", 2), ("x2", 1), ("¬x2", 3), ("x3", 2), ("¬x3", 2)):
        assert svg.count(f">{lit}<") + svg.count(f"> {lit}<") >= cells, lit
    for caption in ("variable x1", "variable x3", "clause c1: x1 ∨ ¬x2 ∨ ¬x3",
                    "clause c2: ¬x1 ∨ ¬x2 ∨ x3"):
        assert caption in svg
    assert CRIMSON in svg


def test_no_path_no_overlay_and_plain_instances(tmp_path: Path) -> None:
    problem = reduce_cnf(PAPER)
    render(problem, tmp_path / "bare.svg")
    assert CRIMSON not in (tmp_path / "bare.svg").read_text()
    render_grid(demo_grid(), tmp_path / "demo.svg", path=demo_path(), title="two doors")
    svg = (tmp_path / "demo.svg").read_text()
    assert "upper door blocked (p=1/10)" in svg and "two doors" in svg and CRIMSON in svg
    assert "nothing injected" not in svg  # a scenario without obstacles draws nothing


def test_auto_panels() -> None:
    assert auto_panels(35, 3) == 1
    assert auto_panels(7, 5) == 1
    assert auto_panels(849, 3) == 7
    assert auto_panels(10021, 3) == 12
    assert auto_panels(100, 100) == 1


@pytest.mark.slow
def test_wide_instance_is_cut_into_panels(tmp_path: Path) -> None:
    cnf = load_dimacs(SATLIB / "uf20-91" / "uf20-01.cnf")
    problem = reduce_cnf(cnf)
    out, one = tmp_path / "uf20.png", tmp_path / "uf20-one.png"
    render(problem, out)
    render(problem, one, panels=1)
    w, h = png_size(out)
    w1, h1 = png_size(one)
    assert w / h < 4 < w1 / h1  # seven stacked panels instead of one 849 x 3 sliver


def test_bad_arguments(tmp_path: Path) -> None:
    problem = reduce_cnf(PAPER)
    with pytest.raises(InputError, match=r"\.svg or \.png"):
        render(problem, tmp_path / "x.jpg")
    with pytest.raises(InputError, match="positive integer"):
        render(problem, tmp_path / "x.svg", panels=0)
    with pytest.raises(InputError, match="does not exist|No such file"):
        render(problem, tmp_path / "no" / "x.png")


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "muexact", *args], capture_output=True,
                          text=True, timeout=120)


@pytest.mark.slow
def test_cli_render(tmp_path: Path) -> None:
    problem = reduce_cnf(PAPER)
    inst, sol = tmp_path / "ex.json", tmp_path / "sol.json"
    dump_grid(problem, inst)
    jsonio.write_text(sol, jsonio.dumps(witness_solution(problem, [1, -2, 3]).to_json()))
    r = run_cli("render", str(inst), "--solution", str(sol), "-o", str(tmp_path / "ex.png"))
    assert r.returncode == 0, r.stderr
    assert png_size(tmp_path / "ex.png")[0] > 500
    r = run_cli("render", str(inst), "-o", str(tmp_path / "ex.svg"), "--title", "Fig. 4")
    assert r.returncode == 0 and "Fig. 4" in (tmp_path / "ex.svg").read_text()
    before = inst.read_text()
    for args, msg in (
        ((str(inst), "-o", str(inst)), "overwrite"),
        ((str(inst), "--solution", str(sol), "-o", str(sol)), "overwrite"),
        ((str(inst), "-o", str(tmp_path / "ex.gif")), ".svg or .png"),
        ((str(tmp_path / "none.json"), "-o", str(tmp_path / "n.svg")), "no such file"),
        ((str(inst), "-o", str(tmp_path / "p.svg"), "--panels", "0"), "at least 1"),
    ):
        r = run_cli("render", *args)
        assert r.returncode == 2 and msg in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert inst.read_text() == before
    off = tmp_path / "off.json"
    jsonio.write_text(off, jsonio.dumps(Solution("feasible", path=((0, 1), (-1, 1))).to_json()))
    r = run_cli("render", str(inst), "--solution", str(off), "-o", str(tmp_path / "o.svg"))
    assert r.returncode == 2 and "leaves the grid" in r.stderr


@pytest.mark.slow
def test_lone_surrogates_are_drawn_not_a_crash(tmp_path: Path) -> None:
    """A name with a lone surrogate (JSON "\\ud800", or a non-UTF-8 byte in an argument) is
    drawn with U+FFFD in its place; matplotlib cannot draw the surrogate itself."""
    doc = grid_to_json(demo_grid())
    doc["name"] = "bad \ud800 name"
    doc["maps"][0]["name"] = "map \udfff"
    inst = tmp_path / "inst.json"
    inst.write_text(json.dumps(doc))  # ASCII, the surrogates escaped: valid JSON text
    assert '"bad \\ud800 name"' in inst.read_text()
    out = tmp_path / "name.svg"
    r = run_cli("render", str(inst), "-o", str(out))
    assert r.returncode == 0, r.stderr
    svg = out.read_text(encoding="utf-8")
    assert "bad \ufffd name" in svg and "map \ufffd" in svg
    # --title from the command line with a byte that is not UTF-8 (Python: surrogate \udcff)
    title = out.with_name("title.png")
    r2 = subprocess.run([sys.executable, "-m", "muexact", "render", str(inst), "-o", str(title),
                         "--title", b"caf\xff"], capture_output=True, timeout=120)
    assert r2.returncode == 0, r2.stderr
    assert png_size(title)[0] > 100
    # a picture named with such a byte is written under that name, and reported without a crash
    odd = os.fsencode(tmp_path) + b"/\xff.svg"
    r3 = subprocess.run([sys.executable, "-m", "muexact", "render", str(inst), "-o", odd],
                        capture_output=True, timeout=120,
                        env={**os.environ, "PYTHONIOENCODING": "utf-8"})  # strict stdout
    assert r3.returncode == 0 and r3.stderr == b"", r3.stderr
    assert os.path.exists(odd) and r3.stdout.startswith(b"wrote ")
    render_grid(demo_grid(), tmp_path / "api.svg", title="t\udc80")
    assert "t\ufffd" in (tmp_path / "api.svg").read_text(encoding="utf-8")


def test_picture_through_a_link_and_no_temporary_left(tmp_path: Path) -> None:
    real = tmp_path / "real.svg"
    real.write_text("old")
    link = tmp_path / "pic.svg"
    link.symlink_to("real.svg")
    render_grid(demo_grid(), link)
    assert link.is_symlink() and "<svg" in real.read_text()
    with pytest.raises(InputError, match="is a FIFO with no reader"):
        os.mkfifo(tmp_path / "fifo.png")
        render_grid(demo_grid(), tmp_path / "fifo.png")
    assert (tmp_path / "fifo.png").is_fifo()
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == []


# ---- scenes (muexact render SCENE --poses P.json): drawn without planning -------------------

def test_render_a_scene_with_a_poses_path(tmp_path: Path) -> None:
    from muexact.cli import main
    from muexact.planning.scenes.primitives import apply_primitives
    from muexact.planning.scenes.sceneio import builtin_scene, dump_scene

    scene = builtin_scene("BL")
    path = [list(scene.start)]
    for _ in range(6):
        path.append(apply_primitives(path[-1], scene)[0].tolist())
    poses = tmp_path / "p.json"
    poses.write_text(json.dumps({"format": "muexact-poses/1", "poses": path}))
    src = tmp_path / "bl.json"
    dump_scene(scene, src)
    bare, drawn = tmp_path / "bare.svg", tmp_path / "drawn.svg"
    assert main(["render", str(src), "-o", str(bare)]) == 0
    assert main(["render", "BL", "--poses", str(poses), "-o", str(drawn)]) == 0
    # the path adds one footprint outline per pose (matplotlib paths in the SVG)
    assert drawn.read_text().count("<path") >= bare.read_text().count("<path") + len(path)


def test_render_a_reduced_scene_as_the_reduction_draws_it(tmp_path: Path) -> None:
    import re

    from muexact.cli import main
    from muexact.planning.scenes.sceneio import dump_scene
    from reductions.sat_to_scene import reduce_cnf_to_scene

    reduced = reduce_cnf_to_scene(PAPER)
    src, plain = tmp_path / "r.json", tmp_path / "plain.json"
    src.write_text(json.dumps(reduced.document()))
    dump_scene(reduced.scene, plain)  # the same scene without its reduction record
    wide, narrow = tmp_path / "r.svg", tmp_path / "plain.svg"
    assert main(["render", str(src), "-o", str(wide)]) == 0
    assert main(["render", str(plain), "-o", str(narrow)]) == 0

    def width(svg: Path) -> float:
        return float(re.search(r'width="([0-9.]+)pt"', svg.read_text()).group(1))

    # the reduction's picture: a corridor-wide figure with the doors' literals, not Fig. 1-3's
    assert width(wide) > 2 * width(narrow)


@pytest.mark.parametrize("extra, flag", [(["--solution", "s.json"], "--solution"),
                                         (["--panels", "2"], "--panels")])
def test_render_a_scene_refuses_grid_options(extra: list[str], flag: str, tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    from muexact.cli import main

    assert main(["render", "MG-SU", *extra, "-o", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and flag in err


def test_render_a_grid_refuses_poses(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from muexact.cli import main

    grid = tmp_path / "g.json"
    dump_grid(demo_grid(), grid)
    assert main(["render", str(grid), "--poses", "p.json", "-o", str(tmp_path / "x.svg")]) == 2
    assert "--poses" in capsys.readouterr().err
