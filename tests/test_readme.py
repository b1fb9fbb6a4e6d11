"""README stays true: its table of scenario step keys is the schema's, and its Python examples run."""

import os
import re

from flexsim.scenario.schema import step_keys_markdown


def _readme(root) -> str:
    return (root / "README.md").read_text()


def test_step_key_table_is_generated_from_the_schema(root):
    text = _readme(root)
    m = re.search(r"<!-- step-keys:[^\n]*-->\n(.*?)<!-- /step-keys -->", text, re.S)
    assert m, "README lacks the generated step-key table"
    assert m.group(1) == step_keys_markdown(), "README's step-key table differs from the schema: regenerate it"


def test_python_examples_run(root, capsys):
    """README's Python examples, run as written (their own models: a user's first run builds them). Over 60 s on a
    loaded machine (69 s in a suite run at load 9-15, 3778628): they build two models (Goland's wing, the business
    jet with quasi-steady strips), sweep the p-k method over 13 speeds, trim the jet, march its 2 s gust and
    linearize it three times; none of it is shared with another module's fixture, since the examples must run as
    a reader copies them."""
    blocks = re.findall(r"```python\n(.*?)```", _readme(root), re.S)
    assert blocks
    cwd = os.getcwd()
    os.chdir(root)
    try:
        for code in blocks:
            exec(compile(code, "README.md", "exec"), {"__name__": "readme"})
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    assert "p-k flutter 137.26 m/s" in out
