"""studies.passive_plane (docs/notes/lateral.md): its candidates are the embedded
model changed only where asked, its ratings are neckgym.rate's, stiffer passive tissue holds the
PMHS head back, and bad arguments are refused before any run."""

import json

import pytest

import neckgym
from neckgym import _core
from studies import passive_plane as study
from studies.nbdl_cases import SEVERITY_RECIPE

BASE = json.loads(_core.DEFAULT_MODEL_JSON)
# the embedded model's law: its calibrated rest length, the model file's default strain and shape,
# its stops' one stiffness
SHIPPED = study.shipped(BASE)


def test_the_shipped_point_is_on_the_grid_and_rates_as_the_embedded_model():
    assert all(v in study.GRID[k] for k, v in SHIPPED.items()), SHIPPED
    got = study.rate_model(study.candidate(BASE, **SHIPPED))
    jobs = [(s, SEVERITY_RECIPE) for s in study.NBDL_MEANS] + [(s, "passive") for s in study.PMHS]
    for (scenario, _), r in zip(jobs, neckgym.rate(jobs)):
        assert got["overall"][scenario] == pytest.approx(r["overall"], abs=1e-12), scenario
    assert not got["errors"]


def test_stiffer_passive_tissue_holds_the_pmhs_head_back():
    # the PE from the neutral length and stiff early (rest 1.0, Fmax at 30 % strain): in Kang
    # side the head rolls to ~53° (the PMHS mean peaks at 54°, docs/validation.md) where the
    # shipped law lets it go to ~84°; at least 20° less, and the frontal flexion less too
    soft = study.rate_model(study.candidate(BASE, **SHIPPED))
    stiff = study.rate_model(study.candidate(BASE, **dict(SHIPPED, rest=1.0, strain=0.3, shape=2.0)))
    assert stiff["peak_deg"]["kang-side"]["x"] < soft["peak_deg"]["kang-side"]["x"] - 20.0
    assert abs(stiff["peak_deg"]["kang-frontal"]["y"]) < soft["peak_deg"]["kang-frontal"]["y"]


def test_the_pareto_front_keeps_only_the_points_nothing_beats():
    points = [(0.7, 0.5), (0.6, 0.6), (0.65, 0.55), (0.6, 0.5), (0.72, 0.4), (0.6, 0.6)]
    assert study.pareto(points) == [1, 5, 2, 0, 4]


def test_the_lateral_stops_move_only_the_lateral_cases():
    # stops at 0.6 x the lateral ranges: the sagittal cases rate as before to 1e-12 (no level
    # bends laterally there), the Kang side roll peaks lower by at least 15 deg
    base = study.rate_model(study.candidate(BASE, **SHIPPED))
    closer = study.rate_model(study.candidate(BASE, **dict(SHIPPED, lateral_range=0.6)))
    for s in study.NBDL_MEANS + ["stemper-rear-1.8", "stemper-rear-2.6", "kang-frontal"]:
        assert closer["overall"][s] == pytest.approx(base["overall"][s], abs=1e-12), s
    assert closer["peak_deg"]["kang-side"]["x"] < base["peak_deg"]["kang-side"]["x"] - 15.0


def test_the_plot_draws_every_model_that_ran(tmp_path):
    ok = {"overall": {**{c: 0.7 for c in study.NBDL_MEANS}, "kang-side": 0.5}, "errors": []}
    diverged = {"overall": {}, "errors": ["kang-side: simulation stopped"]}
    rows = [(dict(SHIPPED), ok), (dict(SHIPPED, lateral_range=0.6), ok), (dict(SHIPPED, stops=3000.0), diverged)]
    study.plot(rows, tmp_path / "plane.png")
    assert (tmp_path / "plane.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("argv", [["--rest", "0.9"], ["--strain", "2"], ["--shape", "0"], ["--stops", "10000"],
                                  ["--rest", "nan"], ["--lateral-range", "0.2"]])
def test_out_of_range_arguments_are_refused_before_any_run(argv, capsys):
    with pytest.raises(SystemExit) as exit:
        study.main(argv)
    assert exit.value.code == 2
    assert "outside" in capsys.readouterr().err
