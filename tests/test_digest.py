"""numerics.support.source_digest: a cache key that follows the code, not its documentation."""

from numerics.support.digest import source_digest

CODE = '''"""Module doc."""
def f(x):
    """Doc of f."""
    return 2 * x  # a comment
'''


def _digest(tmp_path, text, name="m.py"):
    (tmp_path / name).write_text(text)
    return source_digest(tmp_path, [name])


def test_docstrings_comments_and_blank_lines_keep_the_digest(tmp_path):
    base = _digest(tmp_path, CODE)
    edited = CODE.replace("Doc of f.", "Twice x.\n\n    Args:\n        x: a number.")
    edited = edited.replace("# a comment", "# another") + "\n\n"
    assert _digest(tmp_path, edited) == base
    assert _digest(tmp_path, CODE.replace('"""Module doc."""\n', "")) == base


def test_a_code_change_changes_the_digest(tmp_path):
    base = _digest(tmp_path, CODE)
    assert _digest(tmp_path, CODE.replace("2 * x", "3 * x")) != base
    assert _digest(tmp_path, CODE.replace("(x)", "(y)").replace("* x", "* y")) != base


def test_other_files_are_hashed_as_bytes(tmp_path):
    a = _digest(tmp_path, "a = 1\n", "c.cfg")
    assert _digest(tmp_path, "a = 1 \n", "c.cfg") != a
