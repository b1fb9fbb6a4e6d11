"""Files and paths that cannot crash the reader, and inputs checked instead of ignored (issue 21): the TOML pre-scan
(flexsim/spec/toml_scan.py) follows TOML's quoting rules and refuses no legal file; paths with a NUL byte, bytes that
are not UTF-8 or beyond the system's lengths are refused naming their field; a fine exact mesh is blamed on its
element mode with an n_elements that passes; a curved beam that winds around onto itself is found; the states
limit refuses before anything is built. The corpus (tests/data/robustness, AIRCRAFT_INPUTS and SCENARIOS_INPUTS
of make_corpus.py) holds the file cases; this module the ones a TOML text cannot hold or that need more than an
exit status."""

import contextlib
import io
import math
import re
import subprocess
import sys
import time
import tomllib
from dataclasses import replace
from pathlib import Path

import pytest

import flexsim
from flexsim.cli import main
from flexsim.errors import OutputError, SpecError
from flexsim.spec.toml_file import MAX_DEPTH, _depth, read_toml
from flexsim.spec.toml_scan import nesting_problem
from flexsim.structure.crossing import closest_approach
from flexsim.structure.strain_beam import StrainBeam

ROOT = Path(__file__).resolve().parents[1]
CORPUS = ROOT / "tests" / "data" / "robustness"


def _cli(*args) -> tuple[int, str]:
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        rc = main(list(args))
    return rc, err.getvalue() + out.getvalue()


# ---------------------------------------------------------------- the TOML pre-scan

SCANS = [  # (text, the problem's start with max_depth = 3, or None)
    ("a.b.c = 1", None),
    ("a.b.c.d = 1", "line 1: a dotted key of more than 3 parts"),
    ("a . b . \"c\" . 'd' = 1", "line 1: a dotted key of more than 3 parts"),
    ('"a.b.c.d.e" = 1', None),  # one quoted part
    ("'a.b.c.d.e' = 1", None),
    ('x = "a.b.c.d.e [[[[["', None),
    ('x = "a\\"b.c.d.e.f [[[["', None),  # an escaped quote does not end the string
    ('x = "a\\\\"\ny.z.w.v = 1', "line 2: a dotted key"),  # an escaped backslash does
    ('x = """a.b.c.d.e\n" "" \\""" [[[[\n"""\ny = 1', None),  # quotes and escapes inside a multi-line string
    ("x = '''a.b.c.d.e\n'' \\ [[[[ '''\ny = 1", None),  # no escapes in a literal one
    ('x = """a""""\ny.z.w.v = 1', "line 2: a dotted key"),  # one or two quotes before the closing three
    ('x = """a"""""\ny.z.w.v = 1', "line 2: a dotted key"),
    ("x = '''a'''''\ny.z.w.v = 1", "line 2: a dotted key"),
    ('x = """\n\n\n"""\na.b.c.d = 1', "line 5: a dotted key"),  # lines counted inside strings
    ("# a.b.c.d.e [[[[[\nx = 1", None),  # comments
    ("x = 1 # a.b.c.d.e {{{{{\n", None),
    ("x = 1.5\nt = 07:32:00.25\nd = 1979-05-27T07:32:00.999-07:00", None),  # numbers and dates: 2 parts
    ("[a.b.c]\nx = 1", None),
    ("[[a.b.c.d]]\nx = 1", "line 1: a dotted key"),
    ("x = [[1]]", None),
    ("x = [[[[1]]]]", "line 1: arrays or inline tables nested more than 3 deep"),
    ("x = {a = {b = {c = {}}}}", "line 1: arrays or inline tables nested more than 3 deep"),
    ("x = {a.b.c.d = 1}", "line 1: a dotted key"),
    ('x = "unterminated\na.b.c.d.e = 1', None),  # the parser stops at the string: so does the scan
    ('x = """unterminated\na.b.c.d.e = 1', None),
]


@pytest.mark.parametrize("text,problem", SCANS)
def test_the_scan_follows_toml_quoting(text, problem):
    """Dots and brackets inside strings and comments are text; every refusal of a text that tomllib parses is of
    one nested beyond the limit once parsed."""
    found = nesting_problem(text, 3)
    assert (found is None) if problem is None else (found is not None and found.startswith(problem)), found
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return
    if found is not None:
        assert _depth(data, 10) > 3


def _toml_files():
    seen = set()
    for pattern in ("aircraft/*.toml", "scenarios/*.toml", "tests/data/**/*.toml", "examples/**/*.toml",
                    "benchmarks/**/*.toml", "pyproject.toml"):
        for p in sorted(ROOT.glob(pattern)):
            if p not in seen:
                seen.add(p)
                yield p


def test_the_scan_refuses_no_shipped_file():
    """Every shipped TOML file (aircraft, scenarios, test data, the corpus) passes the scan at the depth it has
    once parsed (at least 2: a number's dot), except the corpus files whose expectation is the scan's refusal."""
    n = 0
    for p in _toml_files():
        raw = p.read_bytes()
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            continue
        problem = nesting_problem(text, MAX_DEPTH)
        if problem is not None:  # never parsed: tomllib would need gigabytes for some of these
            head = text.split("\n", 1)[0]
            assert p.is_relative_to(CORPUS) and head.startswith("# expect: 2 ") and head[12:] in problem, (p, problem)
            continue
        try:
            data = tomllib.loads(text)
        except (tomllib.TOMLDecodeError, RecursionError):
            continue
        n += 1
        assert nesting_problem(text, max(_depth(data, 100), 2)) is None, p
    assert n >= 120


def test_a_dotted_key_of_100000_parts_is_refused_before_parsing():
    """The issue's file (200 kB, one dotted key of 100,000 parts: tomllib needed 8 GB) is refused in well under a
    second, naming the line and the limit."""
    path = CORPUS / "aircraft" / "dotted_key_100k_parts.toml"
    assert path.stat().st_size > 200_000
    t = time.perf_counter()
    with pytest.raises(SpecError, match=r"dotted_key_100k_parts.toml: line 3: a dotted key of more than 16 parts"):
        read_toml(path)
    assert time.perf_counter() - t < 1.0


# ---------------------------------------------------------------- paths

SMALL = """title = "small"
aircraft = "{aircraft}"
[[step]]
kind = "flutter"
label = "sweep"
case = "CW:wing"
aero = ["QS"]
speeds = {{min = 50.0, max = 150.0, n = 5}}
"""


@pytest.fixture
def small(tmp_path) -> Path:
    scen = tmp_path / "small.toml"
    scen.write_text(SMALL.format(aircraft=ROOT / "aircraft" / "goland_wing.toml"))
    return scen


def test_command_paths_that_are_no_paths_are_refused_naming_them(small, tmp_path):
    """FILE, SCENARIO and --out: bytes that are not UTF-8 (Python's surrogates), more than 4096 bytes, a name of
    more than 255 bytes: exit 2 with the argument named, nothing created."""
    cases = [
        (["check", "\udcff\udcfe.toml"], "FILE must be UTF-8 text (byte 0xff at character 1 is not)"),
        (["check", "a" * 5000], "FILE must be at most 4096 bytes long (got 5000)"),
        (["run", "x" * 300 + ".toml", "--out", str(tmp_path / "o1")],
         "SCENARIO must have file and folder names of at most 255 bytes (got one of 305)"),
        (["run", str(small), "--out", str(tmp_path / "o\udce9")], "--out must be UTF-8 text (byte 0xe9 at character"),
        (["run", str(small), "--out", str(tmp_path / ("o" * 256))],
         "--out must have file and folder names of at most 255 bytes (got one of 256)"),
    ]
    for args, fragment in cases:
        rc, text = _cli(*args)
        assert rc == 2 and fragment in text and "Traceback" not in text, text
        assert len(text) < 400, text  # the path shortened
    assert sorted(p.name for p in tmp_path.iterdir()) == ["small.toml"]


def test_undecodable_arguments_of_the_command_line(tmp_path):
    """The same through a real command line (argv bytes that are not UTF-8)."""
    p = subprocess.run([sys.executable.encode(), b"-m", b"flexsim.cli", b"check", b"caf\xe9.toml"], capture_output=True,
                       timeout=60)
    assert p.returncode == 2 and b"FILE must be UTF-8 text (byte 0xe9 at character 4 is not)" in p.stderr, p.stderr


def test_a_nul_byte_in_a_path_of_the_api(small, tmp_path):
    """load_aircraft and run_scenario given a path with a NUL byte: SpecError and OutputError (exit status 2),
    not Python's ValueError."""
    with pytest.raises(SpecError, match=r"the path must not contain a NUL byte \(at character 7\)"):
        flexsim.load_aircraft("goland\x00.toml")
    with pytest.raises(OutputError, match="the output folder must not contain a NUL byte"):
        flexsim.run_scenario(small, tmp_path / "o\x00ut")


# ---------------------------------------------------------------- exact beams

def test_a_fine_exact_mesh_is_blamed_on_its_element_mode(tmp_path):
    """The HALE wing at 150 elements: its highest clamped frequency (1.74e6 Hz) is the mode of its 0.107 m
    elements, above the 1e6 Hz flexsim follows, with an n_elements that passes (checked by loading it). Loaded with
    that said (a warning), since trims and static equilibria do not follow the modes; refused, with the same
    words, by a step that follows every mode (a modes step: exit 2 before anything is built), a static step
    taking it. A beam too stiff for any mesh is still refused when loaded, blaming its stiffness and mass."""
    path = ROOT / "aircraft" / "hale_wing.toml"
    spec = flexsim.load_aircraft(path, {"component.wing.n_elements": 150})
    (text,) = [w for w in spec.warnings if "highest clamped natural frequency" in w]
    assert "highest clamped natural frequency, 1.74e+06 Hz, is above the 1e+06 Hz" in text, text
    assert "the mode of its 150 elements of 0.107 m" in text and "stiffness" not in text, text
    n = int(re.search(r"use fewer elements \(n_elements = (\d+) gives", text).group(1))
    assert 100 <= n < 150  # 120 elements pass (1e6 Hz is reached between 124 and 125)
    assert not flexsim.load_aircraft(path, {"component.wing.n_elements": n}).fine_meshes
    scenario = tmp_path / "fine.toml"
    scenario.write_text(f"""title = "fine mesh"
aircraft = "{path.as_posix()}"

[[step]]
kind = "static"
label = "tip load"
case = "CW:wing"
load_scale = [0.0, 20.0]
overrides = {{"component.wing.n_elements" = 150}}

[[step]]
kind = "modes"
label = "frequencies"
case = "CW:wing"
aero = ["QS"]
at_speeds = [20.0]
density = 0.0889
n_modes = 6
overrides = {{"component.wing.n_elements" = 150}}
""")
    from flexsim.scenario.loading import load_scenario

    with pytest.raises(SpecError) as e:
        load_scenario(scenario)
    step = str(e.value)
    assert "step 'frequencies': a modes step follows every mode" in step and text.split(": the analyses")[0] in step
    load_scenario(scenario, steps=["tip load"])  # the static step alone takes it
    stiff = {f"component.wing.station.{j}.{k}": v for j in (1, 2) for k, v in (("EI_flap", 1e14), ("m", 1e-6),
                                                                               ("I_theta", 1e-6))}
    with pytest.raises(SpecError, match="check the stiffness and mass per length"):
        flexsim.load_aircraft(path, stiff)


def _bend(turns: float, n: int):
    """The 45-degree bend's beam (tests/data/curved_cantilever.toml) curved through ``turns`` full circles."""
    spec = flexsim.load_aircraft(ROOT / "tests" / "data" / "curved_cantilever.toml")
    c = spec.components[0]
    kappa = 2 * math.pi * turns / c.length
    return replace(c, n_elements=n, stations=tuple(replace(st, curvature_chord=kappa) for st in c.stations))


@pytest.mark.parametrize("turns,n,found", [(0.95, 40, False), (0.5, 40, False), (1.0, 40, True), (1.02, 40, True),
                                           (2.0, 40, True), (2.0, 200, True)])
def test_a_curved_beam_that_winds_onto_itself_is_found(turns, n, found):
    """Unloaded, a beam curved through more than one circle lies on itself (points a circumference apart along it
    coincide): the closest points found are within a sample spacing (1/8 of an element) of each other and a
    circumference apart along the beam; below one circle nothing is found."""
    c = _bend(turns, n)
    element = c.length / n
    hit = closest_approach(StrainBeam.of(c), 0.25 * element)
    assert (hit is not None) == found
    if found:
        d, s1, s2 = hit
        circumference = c.length / turns
        assert d <= element / 8
        assert min(abs((s2 - s1) - k * circumference) for k in (1, 2)) <= element / 8 + 1e-9


def test_a_full_circle_is_refused_naming_the_curvature():
    with pytest.raises(SpecError, match=r"component 'bend': its initial curvature \(curvature_flap, curvature_chord\) "
                                        r"makes the unloaded beam cross itself: the points at s = 0 m and s = 78.54 m"):
        flexsim.load_aircraft(ROOT / "tests" / "data" / "curved_cantilever.toml",
                              {"component.bend.n_elements": 40, **{f"component.bend.station.{j}.curvature_chord":
                                                                   1 / 12.5 for j in (1, 2)}})


def test_a_straight_exact_beam_is_checked_without_the_crossing_search():
    """The crossing check (scipy.spatial's k-d tree, 0.1-0.2 s to import) is for curved beams only: loading Goland's
    wing as a straight 20-element exact beam, in a fresh process, imports no scipy.spatial."""
    code = ("import sys, flexsim; flexsim.load_aircraft(sys.argv[1], {'component.wing.beam': 'exact', "
            "'component.wing.n_elements': 20}); print('scipy.spatial' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code, str(ROOT / "aircraft" / "goland_wing.toml")], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_the_states_limit_refuses_before_building():
    """50 exact components of 200 elements (61,612 states): refused from the file's counts in well under a second
    (each component takes seconds to build)."""
    t = time.perf_counter()
    with pytest.raises(SpecError, match="61612 states"):
        flexsim.load_aircraft(CORPUS / "aircraft" / "exact_components_beyond_states.toml")
    assert time.perf_counter() - t < 1.0
