"""The design sections the report shows: files written, captions naming the model, the answers as key numbers."""

from groundres.runtime.design_report import design_sections
from groundres.runtime.parameters import time_domain_model


def test_design_sections(tmp_path):
    model = time_domain_model()  # the report's model of these sections: landing-gear damping of spec section 4
    sections = design_sections(model, quick=True, folder=tmp_path)
    assert [s.title for s in sections] == ["Design: elastomer stations with landing-gear damping",
                                           "Design: how much landing-gear damping?"]
    for section in sections:
        assert (tmp_path / section.figure).stat().st_size > 0
        assert all((tmp_path / name).exists() for name in section.csv)
    station, damping = sections
    # the captions name every parameter of the model but those a plane varies
    assert model.describe(skip=("xi1", "xi2")) in station.caption
    assert model.describe(skip=("zeta_roll", "zeta_pitch", "blade_damping_scale")) in damping.caption
    numbers = dict(damping.numbers)
    assert numbers["least zeta_roll with every sigma <= -0.05 1/s, xi1 = 0.1"].startswith("none")
    assert numbers["least zeta_roll with every sigma <= -0.05 1/s, xi1 = 0.04"].startswith("zeta_roll = 0.2")
