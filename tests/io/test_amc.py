import numpy as np
import pytest

from arkit.errors import DataFormatError
from arkit.io.amc import CMU_AMC_DOFS, read_amc

from _samples import shared_file

HEAD = "#!OML:ASF x.asf\n:FULLY-SPECIFIED\n:DEGREES\n"


def write(tmp_path, text, name="t.amc"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_values_and_names(tmp_path):
    p = write(tmp_path, HEAD + "1\nroot 1 2 3 10 20 30\nrfoot -5 7\n2\nroot 1 2 3 11 21 31\nrfoot -6 8\n")
    f = read_amc(p, frame_rate=60)
    assert list(f.columns) == [("root", "Xposition"), ("root", "Yposition"), ("root", "Zposition"),
                               ("root", "Xrotation"), ("root", "Yrotation"), ("root", "Zrotation"),
                               ("rfoot", "Xrotation"), ("rfoot", "Zrotation")]
    np.testing.assert_array_equal(f.to_numpy(), [[1, 2, 3, 10, 20, 30, -5, 7], [1, 2, 3, 11, 21, 31, -6, 8]])
    assert f.attrs["frame_rate"] == 60 and f.index[1].total_seconds() == pytest.approx(1 / 60, abs=1e-6)  # pandas 2.2 rounds to microseconds


def test_radians_converted(tmp_path):
    p = write(tmp_path, ":RADIANS\n1\nroot 1 2 3 0.5 0 0\n")
    f = read_amc(p)
    assert f[("root", "Xposition")].iloc[0] == 1  # positions untouched
    assert f[("root", "Xrotation")].iloc[0] == pytest.approx(np.degrees(0.5))


@pytest.mark.parametrize("body, where", [
    ("2\nroot 0 0 0 0 0 0\n", "frame number 2, expected 1"),
    ("1\nroot 0 0 0 0 0\n", "has 5 values"),
    ("1\nroot 0 0 0 0 0 x\n", "not a number"),
    ("1\nroot 0 0 0 0 0 nan\n", "non-finite"),
    ("1\nnose 0\n", "unknown bone 'nose'"),
    ("1\nroot 0 0 0 0 0 0\nroot 0 0 0 0 0 0\n", "appears twice"),
    ("1\nroot 0 0 0 0 0 0\nrtibia 1\n2\nroot 0 0 0 0 0 0\n", "lacks bone 'rtibia'"),
    ("root 0 0 0 0 0 0\n", "before the first frame"),
    ("", "no frames"),
])
def test_bad_files_name_the_problem(tmp_path, body, where):
    with pytest.raises(DataFormatError, match=where):
        read_amc(write(tmp_path, HEAD + body))


def test_no_header(tmp_path):
    with pytest.raises(DataFormatError, match="DEGREES"):
        read_amc(write(tmp_path, "1\nroot 0 0 0 0 0 0\n"))


def test_cmu_13_29_against_its_text():
    path = shared_file("cmu_amc/13_29.amc")
    f = read_amc(path)
    assert f.shape == (4592, 62)  # shared/datasets/README.md: 4592 frames, 62 values per frame
    assert set(f.columns.get_level_values(0)) == set(CMU_AMC_DOFS)
    lines = path.read_text(encoding="latin-1").splitlines()
    # frame 1 starts after the three header lines: "1", then "root ...", ... "rhumerus ..." is the 9th bone
    assert lines[3] == "1"
    rhumerus = [float(v) for v in lines[3 + 9].split()[1:]]
    assert lines[3 + 9].startswith("rhumerus")
    np.testing.assert_allclose(f["rhumerus"].iloc[0].to_numpy(), rhumerus)
