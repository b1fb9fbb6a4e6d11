"""results.json's writer (flexsim/output/files.py): ``dumps`` writes json.dumps(indent=1, allow_nan=False)'s text of
clean_json's plain data, byte for byte, and json's own errors where the data is not plain."""

import json
import math

import numpy as np
import pytest

from flexsim.output.files import clean_json, dumps, write_json

CASES = [
    {}, [], [[]], {"a": {}}, {"a": []}, (1.0, 2.0), [1, 2.5, True, False, None, "x\u00e9\u2028\n\"q"],
    {"k": [1e300, -0.0, 5e-324, 0.1, 1 / 3, 123456789.0, 1e16]}, {"nested": [{"re": [0.5, -1.25], "im": []}, []]},
    [[1.0, 2.0], [3.0], [None, 1.0]], {"\u00fc": 1, "b": {"c": [1, 2, 3]}},
]


@pytest.mark.parametrize("data", CASES)
def test_the_text_is_json_dumps_own(data):
    assert dumps(data) == json.dumps(data, indent=1, allow_nan=False)


@pytest.mark.parametrize("data", [[1.0, math.nan], [math.inf, 1.0], {"a": -math.inf}])
def test_a_value_json_refuses_is_refused_as_json_refuses_it(data):
    with pytest.raises(ValueError, match="Out of range float values are not JSON compliant"):
        dumps(data)


def test_what_is_not_plain_data_is_written_by_json_itself():
    class Number(float):
        pass

    data = {1: [Number(0.5), np.float64(2.0)], "s": [3]}
    assert dumps(data) == json.dumps(data, indent=1, allow_nan=False)


def test_a_sweep_as_the_runner_writes_it(tmp_path):
    rng = np.random.default_rng(3)
    data = {"sweeps": [{"modes": [{"name": f"m{i}", "g": rng.normal(size=300), "omega": np.r_[rng.random(299), np.nan],
                                   "V": rng.random(300) * 1e3} for i in range(4)], "k": np.geomspace(0.02, 3.0, 300)}],
            "flutter": [{"speed_m_s": np.float64(136.97), "mode": "bending", "complex": 1 + 2j, "n": np.int64(40),
                         "ok": np.bool_(True)}]}
    write_json(tmp_path / "r.json", data)
    text = (tmp_path / "r.json").read_text()
    assert text == json.dumps(clean_json(data), indent=1, allow_nan=False) + "\n"
    assert json.loads(text)["sweeps"][0]["modes"][0]["omega"][-1] is None
