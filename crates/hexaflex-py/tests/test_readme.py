"""The README's Python block runs as written."""

from conftest import REPO


def test_the_readme_python_block_runs(tmp_path):
    text = (REPO / "README.md").read_text()
    start = text.index("```python\n", text.index("## Python: `import hexaflex`")) + len("```python\n")
    block = text[start : text.index("```", start)]
    # The report goes to a temporary directory, not into the checkout.
    assert '"gough66-report"' in block
    block = block.replace('"gough66-report"', repr(str(tmp_path / "gough66-report")))
    namespace = {}
    exec(compile(block, "README.md", "exec"), namespace)
    assert namespace["mc"].frequencies_hz.shape == (100_000, 6)
    assert namespace["a"].to_dict()["name"] == "6-6 Gough-Stewart bench mount"
    assert namespace["r"]["failed"] == 0
    assert (tmp_path / "gough66-report" / "index.html").is_file()
