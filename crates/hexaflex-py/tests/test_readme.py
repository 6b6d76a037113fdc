"""The README's Python block runs as written."""

from conftest import REPO


def test_the_readme_python_block_runs():
    text = (REPO / "README.md").read_text()
    start = text.index("```python\n", text.index("## Python: `import hexaflex`")) + len("```python\n")
    block = text[start : text.index("```", start)]
    namespace = {}
    exec(compile(block, "README.md", "exec"), namespace)
    assert namespace["mc"].frequencies_hz.shape == (100_000, 6)
    assert namespace["a"].to_dict()["name"] == "6-6 Gough-Stewart bench mount"
